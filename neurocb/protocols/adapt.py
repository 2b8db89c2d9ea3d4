"""`neurocb eval adapt`: adaptation to a perturbation of the radial star (docs/adaptation.md).

Stages as the radial experiment's (babbling → DM → CB training on the star), then the test: the
star in blocks (`AdaptProtocol.blocks`) — baseline, perturbation, washout, re-exposure — with the
camera's report perturbed (`robot.perturbation`) in the perturbation and re-exposure blocks, by
each condition in turn, learning on throughout:

- ``DM+CB``: the trained cerebellum, every site of plasticity learning;
- ``PF frozen at onset``, ``MF→DCN frozen at onset``: the same network, one site frozen
  (`Cerebellum.freeze`) from the perturbation's first reach to the end;
- ``all plasticity frozen at onset``: the same network with every site frozen then, which
  learns nothing from the perturbation: what learning itself adds, or (kind ``none``) how far
  learning on unperturbed reaches moves the network;
- ``CB lesioned``: ṽ ≡ 0, the Smith predictor's error path alone;
- ``ideal adaptive``: the ideal model (least squares on the same inputs, fitted to the same
  training cycles) refitted online by recursive least squares (`models.ideal.AdaptiveModel`);
- and a cerebellum per developmental lesion in `adapt.cell_lesions`, trained without it.

Every condition meets the same reaches in the same order (per pass a permutation of the
directions, drawn from the seed) and the same camera noise reach by reach, so their differences
are the controllers'. Deviation is measured on the point as the perturbed camera reports it
without its noise (what the controller is asked to steer straight), signed positive to the left
of the straight path. Artefact `adapt.npz` (every reach); metrics.json holds the blocks, every
reach of every condition and the figures of `analysis.adaptation`.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from . import pipeline as pl
from .conditions import LESIONED
from .reach import Reach, Shifted, reach_arrays, task_reach
from .stages import Pipeline, rng_for, stage_key

ADAPT_FILE = "adapt.npz"
INTACT = "DM+CB"
PF_FROZEN = "PF frozen at onset"
MF_FROZEN = "MF→DCN frozen at onset"
ALL_FROZEN = "all plasticity frozen at onset"
IDEAL_ADAPTIVE = "ideal adaptive"
FREEZES = {PF_FROZEN: "GC_PC", MF_FROZEN: "MF_DCN"}
"""The conditions that freeze one site of plasticity at the perturbation's onset, and the site."""


def reach_plan(exp) -> list[dict]:
    """Every test reach in order: its block, pass (within the block), direction and whether the
    perturbation is on. Each pass visits every direction once, in an order of its own drawn from
    the seed (the same in every condition)."""
    plan = []
    n = exp.radial.directions
    for block, passes, perturbed in exp.adapt.blocks:
        for k in range(passes):
            order = rng_for(exp.seed, "adapt", "order", block, str(k)).permutation(n)
            plan += [{"block": block, "pass": k, "direction": int(d), "perturbed": perturbed} for d in order]
    return plan


def blocks(plan: list[dict]) -> list[dict]:
    """Each block's name and the indices of its first and last reach in `plan`."""
    out: list[dict] = []
    for i, row in enumerate(plan):
        if not out or out[-1]["name"] != row["block"]:
            out.append({"name": row["block"], "first": i, "last": i})
        out[-1]["last"] = i
    return out


def elbow_range(world, centre: np.ndarray, radius_m: float, points: int = 72) -> tuple[float, float]:
    """The elbow's (second controlled joint's) range (rad) over the star's disc: its angle at the
    centre and at `points` points on the circle through the targets."""
    angles = np.arange(points) * (2 * np.pi / points)
    circle = centre + radius_m * np.stack((np.cos(angles), np.sin(angles)), axis=1)
    q = np.array([world.ik(x)[1] for x in (centre, *circle)])
    return float(q.min()), float(q.max())


def perturbation(exp, world):
    """The experiment's perturbation (`adapt.perturbation`) as a map for `World.perturbation`, or
    None for kind `none`."""
    from ..robot.perturbation import PoseRotation, Rotation

    spec = exp.adapt.perturbation
    if spec.kind == "none":
        return None
    if spec.kind == "rotation":
        return Rotation(spec.degrees)
    centre = np.asarray(exp.robot.workspace.centre_m, float)
    return PoseRotation(spec.degrees, elbow_range(world, centre, exp.radial.radius_m))


def reach_noise(seed: int, i: int) -> np.random.Generator:
    """The camera-noise stream of test reach `i`: the same in every condition."""
    return rng_for(seed, "world", "adapt", "reach", str(i))


def perceived(rec: Reach, perturb) -> Reach:
    """The reach as the (perturbed, noise-free) camera reports it (`Rotation.path`)."""
    if perturb is None:
        return rec
    path = perturb.path(rec.x_true, rec.q)
    return dataclasses.replace(rec, x_true=path, start=path[0])


def adapt_key(p: Pipeline) -> str:
    """The test's key: its config, the trained networks it runs (config and content) and the
    conditions it sets them in (what each freezes at onset)."""
    exp = p.experiment
    trained = [p.digest(run) for run in pl.tested_cerebella(p)]
    return stage_key("adapt", pl.cb_key(p), *trained, exp.seed, exp.radial, exp.adapt, exp.reach,
                     [[label, list(sites)] for label, sites, _ in conditions(p)])


def adaptive_ideal(p: Pipeline):
    """The ideal adaptive reference: `AdaptiveModel` started from least squares on the intact CB
    stage's training cycles (each cycle's mossy inputs paired with the velocity sensed when its
    prediction matured), the data the ideal model is fitted to."""
    from ..analysis.replay import per_cycle
    from ..models.cerebellum import MossyReader
    from ..models.ideal import AdaptiveModel, matured_pairs

    exp = p.experiment
    reader = MossyReader(exp.cerebellum.inputs["mossy"].variables)
    tau = pl.prediction_delay(exp)
    xs, ys = [], []
    for reach in pl.training_reaches(pl.cb_stage(p) / pl.CB_TRAINING_FILE):
        x, y = matured_pairs([reader(s) for s in per_cycle(reach["signals"])], reach["sensed"], tau)
        xs.append(x)
        ys.append(y)
    model = AdaptiveModel(reader, reader.signals, tau, exp.adapt.ideal_forgetting)
    model.fit(np.concatenate(xs), np.concatenate(ys))
    return model


def conditions(p: Pipeline) -> list[tuple[str, tuple[str, ...], str | None]]:
    """(label, sites frozen at onset, developmental lesion) of every spiking condition, in order:
    intact, each site frozen that is plastic in this network, every plastic site frozen where
    there is more than one, each `adapt.cell_lesions`."""
    from ..models.lesions import LABELS

    exp = p.experiment
    plastic = {n for n, proj in exp.cerebellum.projections.items() if proj.plasticity is not None}
    out = [(INTACT, (), None)]
    out += [(label, (site,), None) for label, site in FREEZES.items() if site in plastic]
    if len(plastic) > 1:
        out.append((ALL_FROZEN, tuple(sorted(plastic)), None))
    out += [(LABELS[name], (), name) for name in exp.adapt.cell_lesions]
    return out


def _controllers(p: Pipeline, dm):
    """Each condition's label, controller and the sites it freezes at onset (the cerebellum to
    freeze them in), in the order they run."""
    from ..models.cerebellum import LesionedCerebellum
    from ..models.controller import Controller

    exp = p.experiment
    for label, sites, lesion in conditions(p):
        cb = pl.trained_cerebellum(p, lesion)
        yield label, Controller(dm, pl.smith(p, cb, learn=True), label=None if label == INTACT else label), sites, cb
    if exp.adapt.lesion_control:
        yield LESIONED, Controller(dm, pl.smith(p, LesionedCerebellum(), learn=False), label=LESIONED), (), None
    if exp.adapt.ideal_control:
        yield IDEAL_ADAPTIVE, Controller(dm, pl.smith(p, adaptive_ideal(p), learn=True), label=IDEAL_ADAPTIVE), (), None


def run_condition(world, controller, plan: list[dict], start_q: np.ndarray, target_of, perturb, *, seed: int,
                  tolerance_m: float, timeout_s: float, at_onset=None, logger=None, clock_s: float = 0.0,
                  advance=None, on_reach=None) -> tuple[list[Reach], list[Reach], float]:
    """One condition's reaches of `plan`, in order, each from rest at `start_q` on its own noise
    stream (`reach_noise`), the perturbation on where the plan says; `at_onset()` is called before
    the first perturbed reach. Returns the reaches as run (true points), as the camera reports
    them (`perceived`), and the log clock after them."""
    done, seen = [], []
    started = False
    try:
        for i, row in enumerate(plan):
            if row["perturbed"] and not started:
                started = True
                if at_onset is not None:
                    at_onset()
            world.perturbation = perturb if row["perturbed"] else None
            world.rng = reach_noise(seed, i)
            if on_reach is not None:
                on_reach(clock_s)
            rec = task_reach(world, controller, start_q, target_of(row["direction"]),
                             {"block": row["block"], "pass": row["pass"], "direction": row["direction"], "reach": i},
                             tolerance_m=tolerance_m, timeout_s=timeout_s,
                             logger=None if logger is None else Shifted(logger, clock_s))
            clock_s += float(rec.t_s[-1]) + 0.5
            done.append(rec)
            seen.append(perceived(rec, world.perturbation))
            if advance is not None:
                advance(1)
    finally:
        world.perturbation = None
    return done, seen, clock_s


def reach_rows(plan: list[dict], seen: list[Reach]) -> list[dict]:
    """metrics.json's record of one condition's reaches (`analysis.adaptation`'s input), each with
    its forward model's RMS prediction error (the error the olive is taught; for the lesion, whose
    ṽ ≡ 0, the sensed speed itself)."""
    return [{"block": row["block"], "pass": row["pass"], "direction": row["direction"],
             "max_deviation_m": rec.max_deviation_m(), "signed_deviation_m": rec.signed_max_deviation_m(),
             "execution_time_s": rec.duration_s, "reached": rec.reached,
             "prediction_error_rms": _rms(rec.trace.get("v_error"))} for row, rec in zip(plan, seen)]


def _rms(errors) -> float | None:
    """RMS of a reach's per-cycle prediction errors (norm over both DOFs, units of s_ref)."""
    if errors is None or not len(errors):
        return None
    return float(np.sqrt(np.mean(np.sum(np.asarray(errors) ** 2, axis=1))))


def adapt_stage(p: Pipeline):
    """Run (or reuse) the adaptation test of every condition (module docstring)."""
    from ..analysis import adaptation
    from .radial import star

    exp = p.experiment
    if exp.task != "adapt":
        raise ValueError(f"eval adapt runs an experiment with task: adapt; this one's task is {exp.task!r} "
                         "(experiments/adapt.yaml is one)")
    cb_dir = pl.prepare_test(p)

    def compute(run) -> dict:
        centre = np.asarray(exp.robot.workspace.centre_m, float)
        targets = star(centre, exp.radial.radius_m, exp.radial.directions)
        plan = reach_plan(exp)
        dm = pl.trained_dm(p)
        world = pl.make_world(p, "adapt")
        perturb = perturbation(exp, world)
        start_q = world.ik(centre)
        results, arrays, clock = {}, {}, 0.0
        rates = None
        for label, ctl, sites, cb in _controllers(p, dm):
            recorder = pl.spike_recorder(cb, run.log) if label == INTACT else None
            if label == INTACT:
                cb.clear_rates()
            done, seen, clock = run_condition(
                world, ctl, plan, start_q, lambda k: targets[k], perturb, seed=exp.seed,
                tolerance_m=exp.reach.tolerance_m, timeout_s=exp.reach.timeout_s,
                at_onset=(lambda cb=cb, sites=sites: cb.freeze(*sites)) if sites else None,
                logger=run.log, clock_s=clock, advance=p.progress(f"adaptation, {label}", len(plan)),
                on_reach=recorder.align if recorder is not None else None)
            if recorder is not None:
                recorder.close()
                rates = cb.mean_rates()
            results[label] = reach_rows(plan, seen)
            for i, (rec, view) in enumerate(zip(done, seen)):
                arrays.update(reach_arrays(f"{label}/{i}", rec))
                arrays[f"{label}/{i}/x_perceived"] = view.x_true
        world.close()
        np.savez_compressed(run.artefact(ADAPT_FILE), **arrays)
        n = exp.radial.directions
        summaries = {label: adaptation.summary(rows, n) for label, rows in results.items()}
        spec = exp.adapt.perturbation
        return {
            "perturbation": {"kind": spec.kind, "degrees": spec.degrees,
                             **({"elbow_range_rad": [perturb.lo, perturb.hi]} if spec.kind == "pose_rotation" else {})},
            "blocks": blocks(plan), "centre_m": centre.tolist(), "targets_m": targets.tolist(),
            "conditions": {label: {"reaches": results[label], "summary": summaries[label],
                                   "by_pass": adaptation.by_pass(results[label], n)} for label in results},
            "comparison": {**adaptation.compare(summaries, INTACT, PF_FROZEN, IDEAL_ADAPTIVE, all_frozen=ALL_FROZEN),
                           "gain_by_pass": {label: adaptation.gain_by_pass(results[INTACT], results[label], n)
                                            for label in (PF_FROZEN, ALL_FROZEN) if label in results}},
            "control_law": pl.law_gains(exp), "prediction_delay_cycles": pl.prediction_delay(exp),
            "layer_checks": json.loads((cb_dir / "metrics.json").read_text()).get("layer_checks"),
            "rates": {"cerebellum_test": rates},
            "rates_over": {"cerebellum_test": pl.rates_over("every DM+CB adaptation reach", rates)},
        }

    return p.stage("adapt", adapt_key(p), compute)
