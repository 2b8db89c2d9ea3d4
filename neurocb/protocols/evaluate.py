"""`neurocb eval radial`: the whole radial experiment from one command (SPEC §10).

Stages: babbling → DM → (cerebellum, when built) → the test: `test_repetitions` reaches per
direction for each controller. Trajectories are saved as an artefact (`radial.npz`), every
reach is logged to the run's MCAP file, and metrics.json holds the per-direction figures.
"""

from __future__ import annotations

import numpy as np

from ..models.controller import Controller
from . import pipeline as pl
from .radial import run_star, star, summarise
from .stages import Pipeline, stage_key

RADIAL_FILE = "radial.npz"


def radial_key(p: Pipeline) -> str:
    exp = p.experiment
    return stage_key("radial", pl.dm_key(p), exp.seed, exp.radial, exp.reach)


def _save(path, results: dict) -> None:
    arrays = {}
    for label, per_dir in results.items():
        for k, reaches in enumerate(per_dir):
            for r, rec in enumerate(reaches):
                for field in ("t_s", "x_seen", "x_true", "q", "u"):
                    arrays[f"{label}/{k}/{r}/{field}"] = getattr(rec, field)
                arrays[f"{label}/{k}/{r}/target"] = rec.target
    np.savez_compressed(path, **arrays)


def radial_stage(p: Pipeline):
    """Run (or reuse) the radial test of every available controller."""
    exp = p.experiment
    dm = pl.trained_dm(p)

    def compute(run) -> dict:
        world = pl.make_world(p, "radial")
        centre = np.asarray(exp.robot.workspace.centre_m, float)
        targets = star(centre, exp.radial.radius_m, exp.radial.directions)
        controllers = [Controller(dm)]
        results, summaries, clock = {}, {}, 0.0
        for controller in controllers:
            n = exp.radial.directions * exp.radial.test_repetitions
            results[controller.label], clock = run_star(
                world, controller, centre, targets, exp.radial.test_repetitions, tolerance_m=exp.reach.tolerance_m,
                timeout_s=exp.reach.timeout_s, logger=run.log, clock_s=clock,
                progress=p.progress(f"radial test, {controller.label}", n))
            summaries[controller.label] = summarise(results[controller.label])
        world.close()
        _save(run.artefact(RADIAL_FILE), results)
        return {"centre_m": centre.tolist(), "targets_m": targets.tolist(), "conditions": summaries}

    return p.stage("radial", radial_key(p), compute)
