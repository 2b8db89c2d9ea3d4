"""The experiment's stages in order — babbling, DM training, … — each cached (see `stages`).

Each `*_stage` function returns the run directory holding that stage's artefacts, running it
(and whatever it needs) only if no completed run with the same key exists.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Iterator

import numpy as np

from ..models.dm import DM, samples_from_babbling
from ..robot import World
from .babble import BabbleData, babble, joint_targets
from .dm_map import map_error
from .stages import Pipeline, rng_for, stage_key

BABBLE_FILE = "babble.npz"
DM_FILE = "dm.npz"


def _seed(experiment_seed: int, network_seed: int) -> int:
    """One network seed from the experiment's and the network config's, without collisions."""
    return int(np.random.SeedSequence([experiment_seed, network_seed]).generate_state(1)[0])


def make_world(p: Pipeline, *names: str) -> World:
    """The experiment's robot world, its sensor noise seeded for one named use."""
    return World.from_config(p.experiment.robot, rng_for(p.experiment.seed, "world", *names))


def task_problems(exp) -> Iterator[tuple[tuple[str | int, ...], Exception]]:
    """Every check a task's run makes before any stage runs, each that fails as the experiment
    field to change and the error the run raises: both networks fit this machine's memory
    (`snn.size.check_size`), the control law has gains at the loop's latency (`law_gains`), and,
    for the radial task, the star lies in the robot's reach (`radial.star_problem`, on the
    kinematics alone: no renderer). The deformable task's targets are checked when they are
    drawn, from the babbling (`deformable_targets`). `neurocb validate` reports them all;
    `check_task` raises the first."""
    from ..models.smith import LoopDesignError
    from ..robot import UnreachableError
    from ..snn.size import size_problem
    from .radial import star_problem

    for section, net in ((("dm", "network"), exp.dm.network), (("cerebellum",), exp.cerebellum)):
        if (exc := size_problem(net)) is not None:
            yield section + exc.field, exc
    yield from reach_problems(exp)
    try:
        law_gains(exp)
    except LoopDesignError as exc:
        yield exc.field, exc
    if not exp.star:
        return
    robot = exp.robot.model_copy(update={"camera": exp.robot.camera.model_copy(update={"mode": "ideal"})})
    world = World.from_config(robot)
    try:
        problem = star_problem(world, np.asarray(exp.robot.workspace.centre_m, float), exp.radial.radius_m,
                               exp.radial.directions)
    finally:
        world.close()
    if problem is not None:
        yield problem[0], UnreachableError(problem[1])


class ReachError(ValueError):
    """A reach's tolerance or timeout with which no reach can be judged (`reach_problems`);
    `field` is the experiment field to change."""

    def __init__(self, message: str, field: tuple[str, ...]):
        super().__init__(message)
        self.field = field


def reach_problems(exp) -> Iterator[tuple[tuple[str, ...], Exception]]:
    """A reach must last long enough for a command's effect to be seen and corrected (its timeout
    at least two loop latencies), and its tolerance must not count a reach done before it moves:
    under the star's radius (a reach starts at the centre), or half the deformable targets'
    spacing (a reach starts within the tolerance of the last target, so the next may be the
    spacing less the tolerance away)."""
    latency, cycle_ms = loop_latency_cycles(exp.robot), exp.robot.cycle_ms
    if exp.reach.timeout_s * 1000.0 < 2 * latency * cycle_ms:
        field = ("reach", "timeout_s")
        yield field, ReachError(
            f"a reach of {exp.reach.timeout_s:g} s ends before a command's effect is seen and corrected: "
            f"expected at least two loop latencies, {2 * latency} cycles = {2 * latency * cycle_ms / 1000:g} s", field)
    if exp.star:
        bound, why = exp.radial.radius_m, f"the star's radius (radial.radius_m = {exp.radial.radius_m:g} m)"
    else:
        bound = exp.deformable.min_spacing_m / 2
        why = (f"half the targets' spacing (deformable.min_spacing_m = {exp.deformable.min_spacing_m:g} m: a reach "
               "starts within the tolerance of the last target)")
    if exp.reach.tolerance_m >= bound:
        field = ("reach", "tolerance_m")
        yield field, ReachError(
            f"a tolerance of {exp.reach.tolerance_m:g} m counts a reach as done before it moves: expected less "
            f"than {why}", field)


def check_task(p: Pipeline) -> None:
    """What must hold before any stage runs (`task_problems`): raises the first that does not."""
    for _, exc in task_problems(p.experiment):
        raise exc


def babble_key(p: Pipeline) -> str:
    exp = p.experiment
    return stage_key("babble", exp.seed, exp.robot, exp.babble)


def babble_stage(p: Pipeline) -> Path:
    """Motor babbling (docs/model.md §6); artefact `babble.npz` (see `BabbleData`)."""
    exp = p.experiment

    def compute(run) -> dict:
        world = make_world(p, "babble")
        cfg = exp.babble
        targets = joint_targets(world.ranges_rad, cfg.n_targets, rng_for(exp.seed, "babble", "targets"))
        data = babble(world, targets, joint_speed_rad_s=np.deg2rad(cfg.joint_speed_deg_s),
                      tolerance_rad=np.deg2rad(cfg.tolerance_deg), max_cycles=cfg.max_cycles_per_target,
                      logger=run.log, progress=p.progress("babbling", cfg.n_targets))
        world.close()
        data.save(run.artefact(BABBLE_FILE))
        speed = np.linalg.norm(data.v, axis=1)
        return {"targets": cfg.n_targets, "cycles": len(data), "simulated_s": float(data.t_s[-1]) if len(data) else 0.0,
                "seen_fraction": float(np.mean(data.seen)) if len(data) else 0.0,
                "camera_speed_m_s": {"median": float(np.median(speed)), "p95": float(np.percentile(speed, 95))}}

    return p.stage("babble", babble_key(p), compute)


def dm_key(p: Pipeline) -> str:
    """The DM stage's key: its config, and the babbling it learns from (config and content)."""
    exp = p.experiment
    return stage_key("dm", babble_key(p), p.digest(babble_stage(p)), exp.seed, exp.dm)


def new_dm(p: Pipeline) -> DM:
    """An untrained DM for the experiment's robot (joint ranges, control cycle)."""
    exp = p.experiment
    ranges = np.deg2rad(np.asarray(exp.robot.joints.range_deg, float))
    return DM(exp.dm, ranges, exp.robot.cycle_ms, seed=_seed(exp.seed, exp.dm.network.seed))


def dm_stage(p: Pipeline) -> Path:
    """DM trained on the babbling data (docs/model.md §6); artefact `dm.npz`; metrics include the
    independent map check (`dm_map.map_error`)."""
    exp = p.experiment
    babble_dir = babble_stage(p)

    def compute(run) -> dict:
        data = BabbleData.load(babble_dir / BABBLE_FILE)
        samples = samples_from_babbling(data.q, data.qdot, data.v,
                                        dead_time_cycles=exp.robot.sensors.dead_time_cycles,
                                        reference_speed_m_s=exp.dm.reference_speed_m_s,
                                        min_speed_m_s=exp.dm.training.min_speed_m_s)
        if len(samples) == 0:
            raise ValueError(f"{babble_dir / BABBLE_FILE}: no babbling sample faster than "
                             f"dm.training.min_speed_m_s = {exp.dm.training.min_speed_m_s}")
        dm = new_dm(p)
        rng = rng_for(exp.seed, "dm", "training")
        dm.fit_coding(samples, rng)
        dm.train(samples, rng, progress=p.progress("training DM", len(samples) * exp.dm.training.epochs))
        dm.save(run.artefact(DM_FILE))
        world = make_world(p, "dm-check")
        check = map_error(dm, world)
        world.close()
        check.pop("errors_deg")
        return {"babble_key": babble_key(p), "samples": len(samples), "map_check": check}

    return p.stage("dm", dm_key(p), compute)


def trained_dm(p: Pipeline) -> DM:
    """The DM of the experiment, trained (or reused from a cached stage)."""
    dm = new_dm(p)
    dm.load(dm_stage(p) / DM_FILE)
    return dm


CB_FILE = "cerebellum.npz"
CB_TRAINING_FILE = "cb_training.npz"
"""Per training reach ``<direction>/<repetition>/``: ``signal/<name>`` (what the forward model was
fed, one row per cycle), ``v_sensed``, ``t_s`` and ``x_true``; written in the order the reaches ran."""


def rates_over(what: str, rates: dict | None) -> dict:
    """metrics.json's statement of what a set of mean rates is over: `what` (in words) and the
    network time (s) every population's rate shares (`Activity.mean_rates`' ``duration_s``)."""
    seconds = next(iter(rates.values()))["duration_s"] if rates else 0.0
    return {"what": what, "network_time_s": seconds}


def training_reaches(path: Path, by_direction: bool = False) -> list[dict]:
    """The reaches of a CB stage's `CB_TRAINING_FILE`, in the order they ran (`by_direction`:
    every repetition of the first direction or target, then of the next, …, the radial training's
    own order): per reach its ``direction``, ``repetition``, ``signals`` ({name: per-cycle array})
    and ``sensed`` velocity."""
    with np.load(path) as data:
        order = list(dict.fromkeys(tuple(map(int, f.split("/")[:2])) for f in data.files if f.endswith("/v_sensed")))
        if by_direction:
            order.sort()
        return [{"direction": k, "repetition": r, "sensed": data[f"{k}/{r}/v_sensed"],
                 "signals": {f.rsplit("/", 1)[1]: np.asarray(data[f], np.float64)
                             for f in data.files if f.startswith(f"{k}/{r}/signal/")}}
                for k, r in order]


def task_parts(p: Pipeline) -> tuple:
    """What the CB training reaches depend on, besides the networks: the radial star's geometry
    and repetitions, or the deformable task's section and the babbling its targets come from."""
    exp = p.experiment
    if exp.star:
        return exp.radial.train_repetitions, exp.radial.radius_m, exp.radial.directions, exp.reach
    return "deformable", exp.deformable, exp.reach


def cb_key(p: Pipeline, lesion: str | None = None) -> str:
    """The CB stage's key: its config, and the trained DM it runs with (config and content; DM's
    key holds the babbling the mossy centres are fitted to, and the deformable task's targets
    are drawn from)."""
    exp = p.experiment
    return stage_key("cb", dm_key(p), p.digest(dm_stage(p)), exp.seed, exp.cerebellum, exp.cb.model_dump(mode="json", exclude={"learn_in_test"}),
                     *task_parts(p), *(() if lesion is None else (lesion,)))


def deformable_targets(p: Pipeline, use: str) -> np.ndarray:
    """A set of `deformable.targets` targets for one named use ("test", "training-0", …), drawn
    from the centroid's reachable set measured in this experiment's babbling
    (`protocols.deformable`): a new set per seed and use, the same for the same seed and use."""
    from .deformable import draw_targets

    exp = p.experiment
    cfg = exp.deformable
    points = reachable_set(babble_stage(p) / BABBLE_FILE, cfg.margin_m)
    return draw_targets(points, cfg.targets, cfg.min_spacing_m, rng_for(exp.seed, "deformable", "targets", use))


@functools.lru_cache(maxsize=4)
def reachable_set(babble_file: Path, margin_m: float) -> np.ndarray:
    """`deformable.reachable_points` of a babbling stage's samples (read-only), computed once per
    process: a finished stage's file never changes, and every use of the task's targets (each
    training pass, the test, its key, the optimiser's trials) draws from the same set."""
    from .deformable import reachable_points

    data = BabbleData.load(babble_file)
    points = reachable_points(data.x, data.seen, margin_m)
    points.flags.writeable = False
    return points


def training_plan(p: Pipeline) -> list[tuple[int, int, np.ndarray, bool]]:
    """The CB training reaches in order, each (target index, repetition, target, from rest):
    radial: `train_repetitions` reaches per direction, direction by direction, each from rest
    at the centre; deformable: `train_passes` sets of targets of their own, each visited one
    after another from rest at the config pose."""
    exp = p.experiment
    if exp.star:
        return [(k, r, target, True) for k, target in enumerate(task_targets(p, "training"))
                for r in range(exp.radial.train_repetitions)]
    return [(k, r, target, k == 0) for r in range(exp.deformable.train_passes)
            for k, target in enumerate(task_targets(p, f"training-{r}"))]


def task_targets(p: Pipeline, use: str) -> np.ndarray:
    """The task's targets (m) for one use: the radial star (the same for every use), or a set of
    deformable targets of that use's own (`deformable_targets`)."""
    exp = p.experiment
    if exp.star:
        from .radial import star

        return star(np.asarray(exp.robot.workspace.centre_m, float), exp.radial.radius_m, exp.radial.directions)
    return deformable_targets(p, use)


def start_pose(p: Pipeline, world: World) -> np.ndarray:
    """Where the task's reaches start from rest: the radial star's centre, or the deformable
    task's config pose."""
    exp = p.experiment
    if exp.star:
        return world.ik(np.asarray(exp.robot.workspace.centre_m, float))
    return world.planar.q_ref.copy()


def build_cerebellum(exp, lesion: str | None = None):
    """The experiment's cerebellum as built, before any coding or learning (with lesion `lesion`
    of `models.lesions`, if given): `Cerebellum.load` of a trained stage's `cerebellum.npz` makes
    it that stage's network (e.g. to replay a reach through it)."""
    from ..models.cerebellum import Cerebellum
    from ..models.lesions import lesion as lesioned

    cfg, gated = exp.cerebellum, tuple(exp.cb.gated)
    if lesion is not None:
        cfg, gated = lesioned(cfg, gated, lesion)
    return Cerebellum(cfg, exp.robot.cycle_ms, dcn_max_hz=exp.cb.dcn_max_hz, v_max=exp.cb.v_max,
                      smoothing_cycles=exp.cb.smoothing_cycles, gated=gated, eligibility_cycles=eligibility(exp),
                      seed=_seed(exp.seed, exp.cerebellum.seed))


def new_cerebellum(p: Pipeline, lesion: str | None = None):
    """An untrained cerebellum (with lesion `lesion` of `models.lesions`, if given) with MF centres
    from the SOA on the babbling data (docs/model.md §7)."""
    exp = p.experiment
    cb = build_cerebellum(exp, lesion)
    data = BabbleData.load(babble_stage(p) / BABBLE_FILE)
    speed = np.linalg.norm(data.v, axis=1)
    moving = speed > exp.dm.training.min_speed_m_s
    cb.fit_mossy(data.q[moving], data.v[moving] / speed[moving, None], rng_for(exp.seed, "cb", "soa"),
                 iterations=exp.cb.soa_iterations)
    return cb


def spike_recorder(cb, logger):
    """Log the cerebellum's spikes and rates to `logger` as it runs (None without a logger)."""
    if logger is None:
        return None
    from .recording import McapRecorder

    recorder = McapRecorder(cb.net, logger)
    cb.record_with(recorder)
    return recorder


def loop_latency_cycles(robot) -> int:
    """Cycles from a command to the sensed velocity it causes, to half rise: command delay, one
    cycle of servo integration, the camera's dead time and half its velocity smoothing."""
    s = robot.sensors
    return s.dead_time_cycles + s.command_delay_cycles + 1 + (s.velocity_frames - 1) // 2


def prediction_delay(exp) -> int:
    """The Smith predictor's τ (`CBConfig.prediction_delay_cycles`): by default the whole loop
    latency for the 'smith' law (its model predicts the velocity the command will cause), the
    camera's dead time for the paper's ṽ(t+τ) (at least 1: a prediction is compared with a later
    sensed velocity)."""
    if exp.cb.prediction_delay_cycles is not None:
        return exp.cb.prediction_delay_cycles
    if exp.cb.control_law == "smith":
        return loop_latency_cycles(exp.robot)
    return max(1, exp.robot.sensors.dead_time_cycles)


def eligibility(exp) -> int:
    """How long the cerebellum's pairings wait for their error (`CBConfig.eligibility_cycles`)."""
    if exp.cb.eligibility_cycles is not None:
        return exp.cb.eligibility_cycles
    return prediction_delay(exp) if exp.cb.control_law == "smith" else 0


def law_gains(exp) -> dict:
    """The control law's gains: the config's where it sets them, else from the linearised loop at
    the experiment's latency (docs/cerebellum.md, "Control laws"), with the worst poles they give."""
    from ..models.smith import (DESIGN_GAINS, MAX_LATENCY_CYCLES, LatencyTooLong, choose_classical_gains,
                                choose_paper_filter, classical_worst_poles, error_loop_pole_radius)

    latency = loop_latency_cycles(exp.robot)
    if latency > MAX_LATENCY_CYCLES:
        s = exp.robot.sensors
        raise LatencyTooLong(f"the loop's latency is {latency} cycles (dead time {s.dead_time_cycles} + command "
                             f"delay {s.command_delay_cycles} + 1 + half the {s.velocity_frames}-frame velocity "
                             f"smoothing); the control laws are designed for at most {MAX_LATENCY_CYCLES}")
    cb = exp.cb
    if cb.control_law == "paper":
        n = cb.error_filter_cycles if cb.error_filter_cycles is not None else choose_paper_filter(latency)
        return {"law": "paper", "latency_cycles": latency, "error_filter_cycles": float(n),
                "worst_pole": max(error_loop_pole_radius(a, latency, n) for a in DESIGN_GAINS)}
    filters = (cb.error_filter_cycles,) if cb.error_filter_cycles is not None else (1.0, 2.0, 4.0, 8.0)
    if cb.integral_gain is None:
        extra = {} if cb.proportional_gain is None else {"proportional_gains": (cb.proportional_gain,)}
        chosen = choose_classical_gains(latency, filter_cycles=filters, **extra)
        k, kp, n = chosen["integral_gain"], chosen["proportional_gain"], chosen["error_filter_cycles"]
    else:
        k, kp = cb.integral_gain, cb.proportional_gain or 0.0
        n = min(filters, key=lambda m: max(classical_worst_poles(latency, k, m, proportional_gain=kp).values()))
    return {"law": "smith", "latency_cycles": latency, "integral_gain": float(k), "proportional_gain": float(kp),
            "error_filter_cycles": float(n), "position_lead_cycles": position_lead(exp),
            **classical_worst_poles(latency, k, n, proportional_gain=kp)}


def position_lead(exp) -> int:
    """How many cycles of motion the camera has not shown when a command takes effect: its dead
    time and the command's delay (`cb.predict_position`; 0 where the predictor does not predict
    the present point)."""
    s = exp.robot.sensors
    return s.dead_time_cycles + s.command_delay_cycles if exp.cb.predict_position else 0


def smith(p: Pipeline, model, learn: bool):
    """The experiment's Smith predictor (`cb.control_law`) around forward model `model`."""
    from ..models.smith import ClassicalLaw, PaperLaw

    exp = p.experiment
    gains = law_gains(exp)
    common = dict(learn=learn, error_filter_cycles=gains["error_filter_cycles"])
    if gains["law"] == "paper":
        return PaperLaw(model, prediction_delay(exp), exp.dm.reference_speed_m_s, **common)
    return ClassicalLaw(model, prediction_delay(exp), exp.dm.reference_speed_m_s,
                        integral_gain=gains["integral_gain"], proportional_gain=gains["proportional_gain"],
                        position_lead_cycles=gains["position_lead_cycles"], cycle_s=exp.robot.cycle_ms / 1000.0,
                        **common)


IDEAL_FILE = "ideal.npz"


def cb_stage_name(lesion: str | None = None) -> str:
    """The stage name of CB training, of the intact network or of a developmental lesion."""
    return "cb" if lesion is None else f"cb-{lesion.replace('_', '-')}"


def stage_names() -> tuple[str, ...]:
    """Every stage an experiment command may run (what `--force` accepts)."""
    from ..models.lesions import CELL_LESIONS

    return ("babble", "dm", cb_stage_name(), *(cb_stage_name(k) for k in CELL_LESIONS), "radial", "deformable", "adapt")


def cb_stage(p: Pipeline, lesion: str | None = None) -> Path:
    """CB training (docs/model.md §10): the task's training reaches (`training_plan`) with DM + CB
    learning; artefacts `cerebellum.npz`, the training reaches (with every cycle's signals and
    sensed velocity, what the forward model learnt from), and (intact network only) the ideal
    forward model fitted to the same cycles (`models.ideal`)."""
    from ..models.controller import Controller
    from ..models.ideal import fit_ideal, ill_posed_warning, matured_pairs
    from ..models.smith import SIGNALS
    from .reach import Shifted, task_reach

    exp = p.experiment
    dm = trained_dm(p)
    name = cb_stage_name(lesion)
    plan = training_plan(p)

    def compute(run) -> dict:
        cb = new_cerebellum(p, lesion)
        untrained = cb.net.w.copy()
        predictor = smith(p, cb, learn=True)
        controller = Controller(dm, predictor)
        world = make_world(p, "cb-training")
        start_q = start_pose(p, world)
        reps = 1 + max(r for _, r, _, _ in plan)
        advance = p.progress("training CB" if lesion is None else f"training CB, {lesion}", len(plan))
        trials, arrays, clock = [], {}, 0.0
        inputs, matured = [], []
        recorder = spike_recorder(cb, run.log)
        done = None
        probe_signals, probe_sensed = [], []
        for i, (k, r, target, from_rest) in enumerate(plan):
            log = Shifted(run.log, clock) if run.log is not None else None
            if recorder is not None:
                recorder.align(clock)
            done = task_reach(world, controller, start_q if from_rest else None, target,
                              {"direction": k, "repetition": r}, tolerance_m=exp.reach.tolerance_m,
                              timeout_s=exp.reach.timeout_s, logger=log, after=done)
            clock += float(done.t_s[-1]) + (0.5 if i + 1 == len(plan) or plan[i + 1][3] else 0.0)
            x, y = matured_pairs([cb.encode(s) for s in predictor.inputs], predictor.sensed, predictor.tau)
            inputs.append(x)
            matured.append(y)
            for signal in SIGNALS:
                if predictor.inputs and signal in predictor.inputs[0]:
                    arrays[f"{k}/{r}/signal/{signal}"] = np.array([s[signal] for s in predictor.inputs])
            arrays[f"{k}/{r}/v_sensed"] = np.asarray(predictor.sensed, float).reshape(-1, 2)
            if i < LAYER_CHECK_REACHES:
                probe_signals += predictor.inputs
                probe_sensed += predictor.sensed
            trials.append({"direction": k, "repetition": r, "reached": done.reached,
                           "e_pred_deg": float(np.nanmean(predictor.e_pred)) if predictor.e_pred else float("nan"),
                           "max_deviation_m": done.max_deviation_m(), "execution_time_s": done.duration_s})
            for field in ("t_s", "x_true"):
                arrays[f"{k}/{r}/{field}"] = getattr(done, field)
            advance(1)
        world.close()
        if recorder is not None:
            recorder.close()
        cb.save(run.artefact(CB_FILE))
        np.savez_compressed(run.artefact(CB_TRAINING_FILE), **arrays)
        e = np.array([[t["e_pred_deg"] for t in trials if t["repetition"] == r] for r in range(reps)])
        rates = cb.mean_rates()
        metrics = {"trials": trials, "e_pred_by_repetition_deg": np.nanmean(e, axis=1).tolist(),
                   "rates": rates, "pc_dcn_correlation": cb.pc_dcn_correlation(),
                   "rates_over": rates_over("every training reach", rates),
                   "control_law": law_gains(exp), "prediction_delay_cycles": predictor.tau,
                   "learning_speed": learning_speed(cb, untrained),
                   "layer_checks": trained_layer_checks(cb, probe_signals, probe_sensed, predictor.tau)}
        if lesion is None:
            kept = [k for k, x in enumerate(inputs) if len(x)]
            ideal, metrics["ideal_fit"] = fit_ideal(cb.encode, cb.signals, [inputs[k] for k in kept],
                                                    [matured[k] for k in kept])
            if (warning := ill_posed_warning(metrics["ideal_fit"])) is not None:
                p.log(warning)
            ideal.save(run.artefact(IDEAL_FILE))
        return metrics

    return p.stage(name, cb_key(p, lesion), compute)


LAYER_CHECK_REACHES = 8
"""How many of the first CB training reaches the trained network's layer checks are fed."""


def trained_layer_checks(cb, signals: list, sensed: list, tau: int) -> dict:
    """`analysis.layer_checks` of the trained network (on a copy, learning off), fed what it was
    fed in its first `LAYER_CHECK_REACHES` training reaches, the olive on the network's own error:
    the operating point of each layer (docs/cerebellum.md, "The climbing-fibre rule")."""
    from ..analysis.layer_checks import layer_checks

    if not signals:
        return {"over": "no training cycle to feed the network"}
    checks = layer_checks(cb, signals, sensed=np.asarray(sensed, float).reshape(-1, 2), delay_cycles=tau)
    return {**checks, "over": f"the trained network fed its first {LAYER_CHECK_REACHES} training reaches "
                              f"({len(signals)} cycles), learning off"}


def learning_speed(cb, before: np.ndarray) -> dict:
    """How far each plastic projection's weights moved in training: the mean |w − w_before| as a
    share of the weights' bound |w_max| (projections without a bound are left out). The ratio of
    two projections' figures compares their learning speeds (docs/adaptation.md)."""
    out = {}
    for name, proj in cb.cfg.projections.items():
        if proj.plasticity is None or proj.w_max is None or proj.w_max == 0:
            continue
        block = cb.net.projections[name].block
        out[name] = float(np.mean(np.abs(cb.net.w[block] - before[block])) / abs(proj.w_max))
    return out


def tested_cerebella(p: Pipeline) -> list[Path]:
    """The CB stages (run or reused) of every cerebellum the task's test runs: the intact one,
    then one per cell lesion the test lists (`exp.test.cell_lesions`)."""
    return [cb_stage(p, lesion) for lesion in (None, *p.experiment.test.cell_lesions)]


def prepare_test(p: Pipeline) -> Path:
    """Everything a task's test needs before it runs: the task checked (`check_task`), DM trained
    and every cerebellum it runs trained (`tested_cerebella`); returns the intact one's CB stage."""
    check_task(p)
    dm_stage(p)
    return tested_cerebella(p)[0]


def trained_cerebellum(p: Pipeline, lesion: str | None = None):
    """The trained cerebellum of the CB stage (with lesion `lesion`): built, then its weights and
    mossy codes loaded (so no SOA is fitted only to be overwritten)."""
    cb = build_cerebellum(p.experiment, lesion)
    cb.load(cb_stage(p, lesion) / CB_FILE)
    return cb


def ideal_model(p: Pipeline):
    """The ideal forward model fitted to the intact cerebellum's training cycles (`models.ideal`:
    least squares or a lookup, whichever predicted held-out training reaches better)."""
    from ..models.cerebellum import MossyReader
    from ..models.ideal import load_ideal

    reader = MossyReader(p.experiment.cerebellum.inputs["mossy"].variables)
    return load_ideal(cb_stage(p) / IDEAL_FILE, reader, reader.signals)
