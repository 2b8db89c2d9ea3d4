"""The DCN stage (f4, docs/model.md §8): score a candidate cerebellum on repeated simulated reaches.

For one candidate experiment (the frozen winners of MF, GC, PC with this trial's hyperparameters
set through the ordinary ``--set`` overrides):

1. the pipeline of the reach loop (`protocols.pipeline`) is built on the candidate with the
   study's runs root, so the babbling and DM stages — whose keys do not depend on ``cerebellum``
   or ``cb`` — are found in the cache (run once, by :func:`prepare`, before the first trial) and
   no run directory is made per trial. Each trial loads a fresh DM object from that cached
   ``dm.npz`` (≈ 4 ms), so that no network state carries over from one trial to the next and a
   trial's result depends on its hyperparameters alone (a resumed study reproduces);
2. a fresh cerebellum (`new_cerebellum`: MF centres from the SOA on the babbling data) is
   driven by a learning Smith predictor around the DM (`Controller(dm, smith(p, cb, True))`);
3. for each of the stage's `n_test` tests, one direction of the radial star (drawn once per
   study, see `layers.draw_tests`) is reached `repeats` times from rest at the centre, learning
   on (the deformable task: one of its own targets, drawn from the babbling as its training's
   are, from rest at its start pose); the tests follow one another on the same cerebellum, as in
   CB training (`cb_stage`);
4. after every control command the cycle's DCN and PC rates are read (`Cerebellum.rates_hz`)
   by a small `Controller` subclass; consecutive cycles of a reach are grouped into windows of
   about `window_ms` (cycles before `settle_ms` into a reach are not scored), and the per-window
   rates, the per-cycle e_pred (the angle between the prediction due and the sensed velocity,
   as the Smith predictor's `e_pred`, in radians) and each reach's execution time feed
   `objectives.f4_dcn` per test; the terms are averaged over tests.

Choices the paper leaves open (also in docs of the stage config):

- Execution time Δ of a reach is the time it ran: until the target was seen within tolerance,
  else the timeout. (`Reach.duration_s` is NaN for a reach that timed out, and a NaN never
  "falls", so a candidate that never arrives would look no worse on O4³ than one that speeds up.)
- A cycle in which the arm moves but the cerebellum predicts no motion at all (ṽ = 0, e.g. a
  silent DCN) has no angle; it scores e_pred = π/2, an uninformed guess
  (`RecordingController.e_pred_rad`). Cycles at rest are left out.
- A(PC±j) of O4⁶ uses the PC stage's threshold (`optimise.pc.threshold_hz`, the paper's simple
  spike maximum) when a PC stage is configured, else the PC stage's default, 70 Hz.
- Trials run with the camera in ``ideal`` mode (`TRIAL_CAMERA_MODE`): the simulator's tracked
  point replaces render → colour filter → moments, which is ≈ 3× faster per cycle; noise, dead
  time and hold still apply. The babbling and DM stages keep the experiment's own camera, so
  their cache is shared with `neurocb eval`. The mode is part of the stage's hash.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np

from ..config.experiment import ExperimentConfig
from ..config.optimise import PCStage
from ..models.controller import Controller
from ..protocols.pipeline import make_world, new_cerebellum, smith, start_pose, task_targets, trained_dm
from ..protocols.reach import reach
from ..protocols.stages import Pipeline
from . import objectives
from .objectives import Objective

__all__ = ["TRIAL_CAMERA_MODE", "RecordingController", "ReachRecord", "prepare", "evaluate_dcn", "score_tests",
           "pc_threshold_hz", "with_camera",
           "draw_directions"]

TRIAL_CAMERA_MODE = "ideal"
WORLD_NAME = "optimise-dcn"


def with_camera(experiment: ExperimentConfig, mode: str | None) -> ExperimentConfig:
    """The experiment with its robot camera in `mode` (None: unchanged)."""
    if mode is None or experiment.robot.camera.mode == mode:
        return experiment
    robot = experiment.robot
    camera = robot.camera.model_copy(update={"mode": mode})
    return experiment.model_copy(update={"robot": robot.model_copy(update={"camera": camera})})


def draw_directions(experiment: ExperimentConfig, n_test: int, rng: np.random.Generator) -> np.ndarray:
    """`n_test` of the task's targets (indices: the star's directions, or the deformable task's
    targets): distinct while there are enough, then with repeats."""
    n = experiment.n_targets
    if n_test <= n:
        return np.sort(rng.choice(n, size=n_test, replace=False))
    return np.concatenate([np.arange(n), rng.choice(n, size=n_test - n, replace=True)])


class RecordingController(Controller):
    """A `Controller` that keeps, after every command, the cycle's DCN and PC rates (Hz) and the
    two velocities e_pred compares: the sensed v and the prediction ṽ due for this cycle (both
    in units of s_ref; ṽ = v − e, e the Smith predictor's error of the cycle)."""

    def __init__(self, dm, predictor):
        super().__init__(dm, predictor)
        self.reset_records()

    def reset_records(self) -> None:
        self.dcn: list[np.ndarray] = []
        self.pc: list[np.ndarray] = []
        self.sensed: list[np.ndarray] = []
        self.due: list[np.ndarray] = []

    def reset(self) -> None:
        super().reset()
        self.reset_records()

    def command(self, obs, x_target: np.ndarray) -> np.ndarray:
        u = super().command(obs, x_target)
        cb = self.smith.cb
        self.dcn.append(cb.rates_hz("DCN").copy())
        self.pc.append(cb.rates_hz("PC").copy())
        sensed = np.asarray(obs.v, float) / self.smith.s_ref
        self.sensed.append(sensed)
        self.due.append(sensed - self.smith.errors[-1])
        return u

    def e_pred_rad(self) -> np.ndarray:
        """Per-cycle e_pred (radians, `objectives.e_pred`) of the current reach.

        A cycle in which the arm moves but the prediction is exactly zero (a silent or balanced
        DCN: no prediction at all) scores π/2, the mean angle of an uninformed guess, so that a
        silent nucleus is a bad candidate rather than a failed (NaN) one; cycles in which the
        arm is at rest have no e_pred (NaN, left out).
        """
        sensed, due = np.asarray(self.sensed, float), np.asarray(self.due, float)
        e = objectives.e_pred(due, sensed)
        moving = np.linalg.norm(sensed, axis=1) > 0
        return np.where(np.isnan(e) & moving, np.pi / 2, e)


class ReachRecord:
    """What f4 needs from one reach: e_pred (rad) per cycle, execution time, window rates (Hz)."""

    def __init__(self, e_pred_rad: np.ndarray, execution_time_s: float, reached: bool,
                 dcn_hz: np.ndarray, pc_hz: np.ndarray):
        self.e_pred_rad, self.execution_time_s, self.reached = e_pred_rad, execution_time_s, reached
        self.dcn_hz, self.pc_hz = dcn_hz, pc_hz


def _windows(per_cycle: np.ndarray, cycles_per_window: int, skip: int) -> np.ndarray:
    """Mean rate over consecutive groups of about `cycles_per_window` cycles, after `skip`."""
    rows = per_cycle[skip:] if per_cycle.shape[0] > skip else per_cycle[-1:]
    n = max(1, int(round(rows.shape[0] / cycles_per_window)))
    return np.stack([chunk.mean(axis=0) for chunk in np.array_split(rows, n) if chunk.shape[0]])


def pc_threshold_hz(experiment: ExperimentConfig) -> float:
    pc = experiment.optimise.pc
    return pc.threshold_hz if pc is not None else PCStage.model_fields["ss_desired_hz"].default


def _groups(cb, pop: str) -> list[tuple[slice, slice]]:
    view = cb.net.pops[pop]
    local = {k: slice(s.start - view.start, s.stop - view.start) for k, s in view.assemblies.items()}
    return [(local[f"{d}+"], local[f"{d}-"]) for d in ("x", "y")]


def prepare(experiment: ExperimentConfig, runs_dir: str | Path | None = None) -> float:
    """Babble and train the DM (or find them cached) once, before any trial; seconds taken."""
    t0 = time.perf_counter()
    trained_dm(Pipeline(experiment, root=Path(runs_dir) if runs_dir is not None else None))
    return time.perf_counter() - t0


def evaluate_dcn(experiment: ExperimentConfig, directions: np.ndarray, runs_dir: str | Path | None = None,
                 camera_mode: str | None = TRIAL_CAMERA_MODE) -> Objective:
    """f4 of one candidate experiment (module docstring): terms averaged over the tests.

    Parameters
    ----------
    experiment : ExperimentConfig
        The candidate (its ``optimise.dcn`` stage gives repeats, windows, weights, targets).
    directions : int array
        Star direction of each test (`layers.draw_tests`).
    runs_dir : path, optional
        Runs root holding the cached babbling and DM stages (default: the default runs root).
    camera_mode : {"ideal", "render"} or None
        Camera mode of the trial's world (None: the experiment's own).
    """
    stage = experiment.optimise.dcn
    p = Pipeline(experiment, root=Path(runs_dir) if runs_dir is not None else None)
    dm = trained_dm(p)
    cb = new_cerebellum(p)
    predictor = smith(p, cb, learn=True)
    controller = RecordingController(dm, predictor)
    world = make_world(Pipeline(with_camera(experiment, camera_mode), root=p.root), WORLD_NAME)
    cycle_ms = float(experiment.robot.cycle_ms)
    per_window = max(1, int(round(stage.window_ms / cycle_ms)))
    skip = int(round(stage.settle_ms / cycle_ms))
    targets = task_targets(p, "optimise")
    tests: list[list[ReachRecord]] = []
    try:
        start_q = start_pose(p, world)
        for k in directions:
            records = []
            for _ in range(stage.repeats):
                done = reach(world, controller, start_q, targets[int(k)],
                             tolerance_m=experiment.reach.tolerance_m, timeout_s=experiment.reach.timeout_s)
                if not controller.dcn:
                    raise RuntimeError("a reach ended before its first control cycle")
                records.append(ReachRecord(controller.e_pred_rad(), float(done.t_s[-1]),
                                           done.reached, _windows(np.asarray(controller.dcn), per_window, skip),
                                           _windows(np.asarray(controller.pc), per_window, skip)))
            tests.append(records)
    finally:
        world.close()
    return score_tests(tests, _groups(cb, "DCN"), _groups(cb, "PC"), stage.desired_max_hz, pc_threshold_hz(experiment),
                       stage.decrement, stage.weights, stage.desired_max_hz if stage.relative_rate else 1.0)


def score_tests(tests: list[list[ReachRecord]], dcn_groups, pc_groups, desired_max_hz: float, pc_threshold: float,
                decrement: float, weights, rate_unit_hz: float = 1.0) -> Objective:
    """`objectives.f4_dcn` per test (its repeats), terms averaged over the tests, plus statistics:
    DCN maximum over everything, e_pred of the first and last repeat (degrees), success."""
    per_test = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)      # a reach with no e_pred sample: NaN
        for records in tests:
            per_test.append(objectives.f4_dcn(
                [r.e_pred_rad for r in records], [r.execution_time_s for r in records],
                np.concatenate([r.dcn_hz for r in records]), np.concatenate([r.pc_hz for r in records]),
                dcn_groups, pc_groups, 1000.0, desired_max_hz, pc_threshold, decrement, weights, rate_unit_hz))
        first = np.nanmean(np.concatenate([t[0].e_pred_rad for t in tests]))
        last = np.nanmean(np.concatenate([t[-1].e_pred_rad for t in tests]))
    terms = {k: float(np.mean([o.terms[k] for o in per_test])) for k in per_test[0].terms}
    every = [r for t in tests for r in t]
    dcn = np.concatenate([r.dcn_hz for r in every])
    pc = np.concatenate([r.pc_hz for r in every])
    stats = {"DCN_max_hz": float(dcn.max()), "DCN_mean_hz": float(dcn.mean()), "PC_mean_hz": float(pc.mean()),
             "e_pred_mean_deg": float(np.degrees(np.nanmean([o.stats["e_pred_mean_rad"] for o in per_test]))),
             "e_pred_first_repeat_deg": float(np.degrees(first)), "e_pred_last_repeat_deg": float(np.degrees(last)),
             "execution_time_mean_s": float(np.mean([r.execution_time_s for r in every])),
             "reached_fraction": float(np.mean([r.reached for r in every]))}
    return Objective(terms, dict(per_test[0].weights), stats)
