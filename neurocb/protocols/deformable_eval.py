"""`neurocb eval deformable`: the deformable-object experiment from one command (docs/model.md §10).

Stages as the radial experiment's (babbling → DM → CB training → the test), the CB trained on
the deformable task (`pipeline.training_plan`), then the test: the cord's centroid servoed to
`deformable.targets` targets drawn from its reachable set, one after another, by each condition
of the radial test (DM alone, DM + CB, the cerebellum lesioned, the ideal model; the same
`conditions` and in-process runner). Every condition meets the same camera noise target by
target. Artefacts: `deformable.npz` (every reach's path, joint angles and commands, and the
camera image of the start pose with every path in its pixels); metrics.json holds per target
and condition the final error, success, time and path length, the paper's figures beside them,
and the cerebellum's rates; `analysis.deformable_report` draws the paper's figure.
"""

from __future__ import annotations

import json

import numpy as np

from . import pipeline as pl
from .conditions import run_in_process
from .deformable import run_sequence, summarise, widest_spacing
from .evaluate import prediction_lead
from .reach import reach_arrays
from .stages import Pipeline, rng_for, stage_key

DEFORMABLE_FILE = "deformable.npz"
PAPER = {"DM": {"reached": 3, "targets": 10, "mean_final_error_mm": 7.0, "reading": "≈ 7 mm"},
         "DM+CB": {"reached": 10, "targets": 10, "mean_final_error_mm": 4.0, "reading": "< 4 mm"}}
"""The paper's deformable-object result (docs/model.md §10)."""


def target_noise(seed: int, k: int) -> np.random.Generator:
    """The camera-noise stream of test target `k`: the same in every condition."""
    return rng_for(seed, "world", "deformable", "target", str(k))


def deformable_key(p: Pipeline) -> str:
    """The test's key: its config, the trained networks it runs (config and content), and the
    babbling its targets are drawn from."""
    exp = p.experiment
    trained = [p.digest(run) for run in pl.tested_cerebella(p)]
    return stage_key("deformable", pl.cb_key(p), *trained, p.digest(pl.babble_stage(p)), exp.seed, exp.deformable,
                     exp.reach, exp.cb.learn_in_test)


def _save(path, results: dict, picture: dict) -> None:
    arrays = dict(picture)
    for label, reaches in results.items():
        for k, rec in enumerate(reaches):
            arrays.update(reach_arrays(f"{label}/{k}", rec))
    np.savez_compressed(path, **arrays)


def camera_picture(p: Pipeline, targets: np.ndarray, results: dict, reachable: np.ndarray) -> dict:
    """What the camera sees at the start pose (the whole scene), with the targets, every
    condition's centroid paths (as the camera saw them) and the reachable set's points the
    targets were drawn from, in its pixels, for the paper's figure."""
    world = pl.make_world(p, "picture")
    try:
        world.reset(pl.start_pose(p, world))
        cam = world.camera
        z = world.data.cam_xpos[cam.cam_id][2] - cam.depth_m

        def px(points: np.ndarray) -> np.ndarray:
            return np.array([cam.project(np.array([x, y, z]), world.data) for x, y in np.asarray(points)]).reshape(-1, 2)

        out = {"picture/rgb": world.render(scenery=True), "picture/targets_px": px(targets),
               "picture/reachable_px": px(reachable[::max(1, len(reachable) // 1500)])}
        for label, reaches in results.items():
            for k, rec in enumerate(reaches):
                out[f"picture/{label}/{k}/px"] = px(rec.x_seen)
        return out
    finally:
        world.close()


def deformable_stage(p: Pipeline):
    """Run (or reuse) the deformable test of every condition, in this process (each condition's
    targets follow one another, so its reaches are one sequence)."""
    exp = p.experiment
    cb_dir = pl.prepare_test(p)
    targets = pl.deformable_targets(p, "test")

    def compute(run) -> dict:
        if p.jobs > 1:
            p.log("deformable: each condition's targets follow one another: running in this process")

        def task(world, ctl, **kw):
            return run_sequence(world, ctl, pl.start_pose(p, world), targets, tolerance_m=exp.reach.tolerance_m,
                                timeout_s=exp.reach.timeout_s, logger=run.log,
                                noise=lambda k: target_noise(exp.seed, k), **kw)

        results, rates, correlation = run_in_process(p, run.log, "deformable", task, len(targets),
                                                              "deformable test")
        summaries = {label: summarise(reaches) for label, reaches in results.items()}
        points = pl.reachable_set(pl.babble_stage(p) / pl.BABBLE_FILE, exp.deformable.margin_m)
        _save(run.artefact(DEFORMABLE_FILE), results, camera_picture(p, targets, results, points))
        training = json.loads((cb_dir / "metrics.json").read_text())
        metrics = {
            "targets_m": targets.tolist(), "cb_key": pl.cb_key(p), "conditions": summaries,
            "success_tolerance_m": exp.reach.tolerance_m, "timeout_s": exp.reach.timeout_s,
            "reachable_set": {"interior_points": len(points),
                              "span_m": (points.max(axis=0) - points.min(axis=0)).tolist(),
                              "widest_spacing_m": widest_spacing(points, exp.deformable.targets,
                                                                 rng_for(exp.seed, "deformable", "widest")),
                              "min_spacing_m": exp.deformable.min_spacing_m},
            "paper": PAPER,
            "control_law": pl.law_gains(exp), "prediction_delay_cycles": pl.prediction_delay(exp),
            "e_pred_by_training_repetition_deg": training["e_pred_by_repetition_deg"],
            "prediction_lead": {label: prediction_lead([[r] for r in results[label]]) for label in results if label != "DM"},
            "pc_dcn_correlation": {"test": correlation, "training": training.get("pc_dcn_correlation")},
            "rates": {"cerebellum_test": rates, "cerebellum_training": training["rates"]},
            "rates_over": {"cerebellum_test": pl.rates_over("every DM+CB test reach", rates),
                           "cerebellum_training": training.get("rates_over")},
        }
        return metrics

    return p.stage("deformable", deformable_key(p), compute)
