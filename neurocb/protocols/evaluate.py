"""`neurocb eval radial`: the whole radial experiment from one command (SPEC §10).

Stages: babbling → DM → CB training → the test: `test_repetitions` reaches per direction with DM
alone, with DM + CB, and (`radial.lesion_control`) with the cerebellum lesioned inside the same
Smith predictor (ṽ ≡ 0), which separates what the cerebellum's prediction buys from what the
predictor's error path alone does. Trajectories are saved as an artefact (`radial.npz`), every reach is
logged to the run's MCAP file, metrics.json holds the per-direction figures and the paper's
improvement figures and the population rates; `analysis.radial_report` draws the figures
from these artefacts.
"""

from __future__ import annotations

import numpy as np

from ..models.cerebellum import LesionedCerebellum
from ..models.controller import Controller
from . import pipeline as pl
from .radial import run_star, star, summarise
from .stages import Pipeline, stage_key

RADIAL_FILE = "radial.npz"
LESIONED = "CB lesioned"
PAPER = {"max_deviation_improvement_pct": 310.0, "execution_time_improvement_pct": 235.0}


def radial_key(p: Pipeline) -> str:
    exp = p.experiment
    return stage_key("radial", pl.cb_key(p), exp.seed, exp.radial, exp.reach, exp.cb.learn_in_test)


def improvement(before: dict, after: dict, key: str, names: tuple[str, str] = ("dm", "dmcb")) -> dict:
    """SPEC §10's "reduced by X %" read as (DM − DMCB)/DMCB × 100, and the plain ratio DM/DMCB, of the
    mean over directions of `key`; `before` and `after` are stored under `names`.

    `directions_better` counts the directions where `after` is smaller; a direction never reached
    (execution time NaN) counts as worse than any that was, so reaching a target DM alone never
    reaches is counted for the cerebellum, not dropped.
    """
    a, b = before["mean"][key], after["mean"][key]
    better = sum(_or_inf(y[key]) < _or_inf(x[key]) for x, y in zip(before["per_direction"], after["per_direction"]))
    return {names[0]: a, names[1]: b, "reduction_pct": (a - b) / b * 100.0 if b else float("nan"),
            "ratio": a / b if b else float("nan"), "directions_better": int(better)}


def _or_inf(x) -> float:
    return float(x) if x is not None and np.isfinite(x) else float("inf")


def _compare(before: dict, after: dict, names: tuple[str, str] = ("dm", "dmcb")) -> dict:
    """`improvement` of both of SPEC §10's figures."""
    return {"max_deviation": improvement(before, after, "max_deviation_m", names),
            "execution_time": improvement(before, after, "execution_time_s", names)}


def _save(path, results: dict) -> None:
    arrays = {}
    for label, per_dir in results.items():
        for k, reaches in enumerate(per_dir):
            for r, rec in enumerate(reaches):
                for field in ("t_s", "x_seen", "x_true", "q", "u"):
                    arrays[f"{label}/{k}/{r}/{field}"] = getattr(rec, field)
    np.savez_compressed(path, **arrays)


def _runs(controller: Controller, cb) -> bool:
    """Whether `controller` runs the network `cb` (whose spikes the recorder logs)."""
    return controller.smith is not None and controller.smith.cb is cb


def radial_stage(p: Pipeline):
    """Run (or reuse) the radial test: DM alone, DM + CB and, with `radial.lesion_control`, the
    cerebellum lesioned; conditions run in that order on one world, so adding the lesion leaves
    the first two unchanged."""
    import json

    exp = p.experiment
    dm = pl.trained_dm(p)
    cb_dir = pl.cb_stage(p)
    cb = pl.trained_cerebellum(p)

    def compute(run) -> dict:
        world = pl.make_world(p, "radial")
        centre = np.asarray(exp.robot.workspace.centre_m, float)
        targets = star(centre, exp.radial.radius_m, exp.radial.directions)
        controllers = [Controller(dm), Controller(dm, pl.smith(p, cb, learn=exp.cb.learn_in_test))]
        if exp.radial.lesion_control:
            controllers.append(Controller(dm, pl.smith(p, LesionedCerebellum(), learn=False), label=LESIONED))
        results, summaries, clock = {}, {}, 0.0
        cb.clear_rates()
        recorder = pl.spike_recorder(cb, run.log)
        for controller in controllers:
            n = exp.radial.directions * exp.radial.test_repetitions
            results[controller.label], clock = run_star(
                world, controller, centre, targets, exp.radial.test_repetitions, tolerance_m=exp.reach.tolerance_m,
                timeout_s=exp.reach.timeout_s, logger=run.log, clock_s=clock,
                progress=p.progress(f"radial test, {controller.label}", n),
                on_reach=recorder.align if recorder is not None and _runs(controller, cb) else None)
            summaries[controller.label] = summarise(results[controller.label])
        if recorder is not None:
            recorder.close()
        world.close()
        _save(run.artefact(RADIAL_FILE), results)
        training = json.loads((cb_dir / "metrics.json").read_text())
        return {
            "centre_m": centre.tolist(), "targets_m": targets.tolist(), "cb_run": str(cb_dir), "conditions": summaries,
            "improvement": _compare(summaries["DM"], summaries["DM+CB"]),
            **({"cerebellum_share": _compare(summaries[LESIONED], summaries["DM+CB"], ("lesioned", "intact"))}
               if LESIONED in summaries else {}),
            "paper": PAPER,
            "e_pred_by_training_repetition_deg": training["e_pred_by_repetition_deg"],
            "rates": {"cerebellum_test": cb.mean_rates(), "cerebellum_training": training["rates"]},
        }

    return p.stage("radial", radial_key(p), compute)
