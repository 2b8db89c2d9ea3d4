"""`neurocb eval radial`: the whole radial experiment from one command (docs/model.md §10).

Stages: babbling → DM → CB training → the test: `test_repetitions` reaches per direction with DM
alone, with DM + CB, and the controls that say what the cerebellum itself adds, each inside the
same Smith predictor: the cerebellum lesioned (ṽ ≡ 0: the predictor's error path alone), an ideal
forward model (the reference, `models.ideal`), and lesions by cell type (`models.lesions`).
Every condition meets the same camera noise reach by reach (a noise stream per reach, seeded from
its direction and repetition), so differences between conditions are the controllers'.
Trajectories are saved as an artefact (`radial.npz`), every reach is logged to the run's MCAP
file, metrics.json holds the per-direction figures, the paper's improvement figures, the
cerebellum's share of the ideal model's gain, how far the prediction leads the sensed velocity,
the PC–DCN partner correlation and the population rates; `analysis.radial_report` draws the
figures from these artefacts.
"""

from __future__ import annotations

import numpy as np

from . import pipeline as pl
from . import radial_parallel
from .conditions import IDEAL, LESIONED, history_free_dm, reach_noise, run_in_process
from .radial import run_star, summarise
from .reach import reach_arrays
from .stages import Pipeline, stage_key

RADIAL_FILE = "radial.npz"
PAPER = {"max_deviation_improvement_pct": 310.0, "execution_time_improvement_pct": 235.0}


def radial_key(p: Pipeline) -> str:
    """The test's key: its config, and the trained networks it runs (config and content)."""
    exp = p.experiment
    trained = [p.digest(run) for run in pl.tested_cerebella(p)]
    return stage_key("radial", pl.cb_key(p), *trained, exp.seed, exp.radial, exp.reach, exp.cb.learn_in_test)


def improvement(before: dict, after: dict, key: str, names: tuple[str, str] = ("dm", "dmcb")) -> dict:
    """The paper's "reduced by X %" (docs/model.md §10) read as (DM − DMCB)/DMCB × 100, and the plain ratio DM/DMCB, of the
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


def both_figures(before: dict, after: dict, names: tuple[str, str] = ("dm", "dmcb")) -> dict:
    """`improvement` of both of the paper's figures (docs/model.md §10)."""
    return {"max_deviation": improvement(before, after, "max_deviation_m", names),
            "execution_time": improvement(before, after, "execution_time_s", names)}


def _save(path, results: dict) -> None:
    arrays = {}
    for label, per_dir in results.items():
        for k, reaches in enumerate(per_dir):
            for r, rec in enumerate(reaches):
                arrays.update(reach_arrays(f"{label}/{k}/{r}", rec))
    np.savez_compressed(path, **arrays)


def share_of_ideal(lesioned: dict, intact: dict, ideal: dict) -> dict:
    """(lesioned − intact) / (lesioned − ideal) of each of the paper's two figures (means over
    directions): 1 when the cerebellum gets all an ideal forward model gets over the lesion, 0 when
    it gets nothing; None where the ideal model is no better than the lesion (nothing to share)."""
    out = {}
    for key, name in (("max_deviation_m", "max_deviation"), ("execution_time_s", "execution_time")):
        a, b, c = (_finite(s["mean"][key]) for s in (lesioned, intact, ideal))
        gap = None if a is None or c is None else a - c
        out[name] = None if gap is None or b is None or gap <= 0 else float((a - b) / gap)
    return out


def _finite(x):
    return float(x) if x is not None and np.isfinite(x) else None


def prediction_lead(reaches: list[list]) -> dict | None:
    """How many cycles the prediction ṽ made at t leads the velocity v sensed later: the lag
    (0–20 cycles) at which the correlation of their cycle-to-cycle changes peaks, pooled over both
    DOFs and every reach (changes, not values: within a reach the direction hardly changes, so the
    values' correlation is flat over lags; the start of each reach is what has a timing). None
    where there is no prediction to time (the lesion's ṽ ≡ 0, or reaches too short)."""
    pairs = [r.trace for per_dir in reaches for r in per_dir if r.trace and len(r.trace["v_pred"]) > 25]
    if not pairs or not any(np.any(np.diff(t["v_pred"], axis=0)) for t in pairs):
        return None
    lags = np.arange(0, 21)
    made = [np.diff(t["v_pred"], axis=0) for t in pairs]
    sensed = [np.diff(t["v_sensed"], axis=0) for t in pairs]
    corr = []
    for lag in lags:
        a = np.concatenate([d[: len(d) - lag].ravel() for d in made])
        b = np.concatenate([d[lag:].ravel() for d in sensed])
        corr.append(float(np.corrcoef(a, b)[0, 1]) if a.std() > 0 and b.std() > 0 else 0.0)
    k = int(np.argmax(corr))
    return {"peak_lag_cycles": int(lags[k]), "peak_correlation": corr[k], "correlation_by_lag": corr}


def radial_stage(p: Pipeline):
    """Run (or reuse) the radial test of every condition, each reach with its own noise stream
    (paired conditions): on one world in this process, or, with `p.jobs` > 1, in worker processes
    (`radial_parallel`) with the same results and log."""
    import json

    from ..models.lesions import LABELS

    exp = p.experiment
    cb_dir = pl.prepare_test(p)

    def compute(run) -> dict:
        centre = np.asarray(exp.robot.workspace.centre_m, float)
        targets = pl.task_targets(p, "test")
        if p.jobs > 1 and history_free_dm(exp):
            results, rates, correlation = radial_parallel.run(p, run.log, p.jobs)
        else:
            if p.jobs > 1:
                p.log("radial: DM has noise or scheduled inputs, which tie each reach to the ones before: "
                      "running in this process")
            results, rates, correlation = _run_in_process(p, run.log, centre, targets)
        summaries = {label: summarise(reaches) for label, reaches in results.items()}
        _save(run.artefact(RADIAL_FILE), results)
        training = json.loads((cb_dir / "metrics.json").read_text())
        intact = summaries["DM+CB"]
        metrics = {
            "centre_m": centre.tolist(), "targets_m": targets.tolist(), "cb_key": pl.cb_key(p), "conditions": summaries,
            "control_law": pl.law_gains(exp), "prediction_delay_cycles": pl.prediction_delay(exp),
            "improvement": both_figures(summaries["DM"], intact),
            "paper": PAPER,
            "e_pred_by_training_repetition_deg": training["e_pred_by_repetition_deg"],
            "prediction_lead": {label: prediction_lead(results[label]) for label in results if label != "DM"},
            "pc_dcn_correlation": {"test": correlation, "training": training.get("pc_dcn_correlation")},
            "rates": {"cerebellum_test": rates, "cerebellum_training": training["rates"]},
            "rates_over": {"cerebellum_test": pl.rates_over("every DM+CB test reach", rates),
                           "cerebellum_training": training.get("rates_over")},
        }
        if LESIONED in summaries:
            metrics["cerebellum_share"] = both_figures(summaries[LESIONED], intact, ("lesioned", "intact"))
        if IDEAL in summaries:
            metrics["ideal_vs_intact"] = both_figures(summaries[IDEAL], intact, ("ideal", "intact"))
            if LESIONED in summaries:
                metrics["share_of_ideal"] = share_of_ideal(summaries[LESIONED], intact, summaries[IDEAL])
        if exp.radial.cell_lesions:
            metrics["cell_lesions"] = {LABELS[name]: both_figures(summaries[LABELS[name]], intact, ("lesion", "intact"))
                                       for name in exp.radial.cell_lesions}
        return metrics

    return p.stage("radial", radial_key(p), compute)


def _run_in_process(p: Pipeline, logger, centre: np.ndarray, targets: np.ndarray) -> tuple[dict, dict, dict]:
    """Every condition on one world, one after another on one log clock (`conditions.run_in_process`):
    the reaches by label, [direction][repetition], and the intact cerebellum's mean rates and PC–DCN
    correlation."""
    exp = p.experiment

    def noise(k: int, r: int):
        return reach_noise(exp.seed, k, r)

    def task(world, ctl, **kw):
        return run_star(world, ctl, centre, targets, exp.radial.test_repetitions, tolerance_m=exp.reach.tolerance_m,
                        timeout_s=exp.reach.timeout_s, logger=logger, noise=noise, **kw)

    return run_in_process(p, logger, "radial", task, exp.radial.directions * exp.radial.test_repetitions, "radial test")
