"""The radial test's conditions run in worker processes, with the same results and the same log
as the in-process test (`evaluate.radial_stage` at `jobs` = 1).

Work units: one per condition and direction, since every reach meets its own camera noise
(`conditions.reach_noise`) and DM keeps nothing from one reach to the next; a condition that
runs a cerebellar network is one unit, all its reaches in order, only where its reaches are tied
together (learning during the test, or current noise: `conditions.history_free_cerebellum`). The
intact network's activity over the test (rates, PC–DCN correlation) is the sum of its units'
tallies in direction order (`models.cerebellum.Activity`). Units are handed out longest first. A worker rebuilds what
it needs from the completed stages (the experiment and the runs root are all it gets) and logs
into a `parallel.CallBuffer`, in each reach's own time; the parent replays the buffers into the
run's log in the in-process order, each reach shifted to the log time it has there: the sum of
the durations (+ 0.5 s) of the reaches before it, known once the units before it are back.
"""

from __future__ import annotations

import functools
import operator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..models.cerebellum import Activity
from . import conditions as cond
from . import pipeline as pl
from .parallel import CallBuffer, run_pool
from .radial import star, star_reach
from .reach import Reach, Shifted
from .stages import Pipeline

GAP_S = 0.5
"""Log time between consecutive reaches (as `radial.run_star`)."""


@dataclass(frozen=True)
class Unit:
    """Reaches of one condition to the targets `directions`, each `repetitions` times, in order."""

    experiment: object
    root: Path | None
    condition: cond.Condition
    directions: tuple[int, ...]
    log: bool

    @property
    def cost(self) -> float:
        """Relative run time, to hand the longest out first: a cerebellum's reaches cost more."""
        return len(self.directions) * (4.0 if self.condition.spiking else 1.0)


@dataclass
class UnitResult:
    """A unit's reaches, [direction][repetition], its calls to the log and, if it ran the intact
    cerebellum, the network's layout (for the spike recorder) and its activity over the unit."""

    reaches: list[list[Reach]]
    calls: CallBuffer
    pops: dict | None = None
    activity: Activity | None = None


def units(p: Pipeline, log: bool) -> list[Unit]:
    """The test's units in the in-process (and log) order."""
    exp = p.experiment
    every = tuple(range(exp.radial.directions))
    tied = not cond.history_free_cerebellum(exp)
    out = []
    for c in cond.conditions(exp):
        chunks = [every] if c.spiking and tied else [(k,) for k in every]
        out += [Unit(exp, p.root, c, ks, log) for ks in chunks]
    return out


_built: dict = {}


def _built_once(key, make: Callable):
    """What a worker builds once and reuses across its units (DM, the world, the ideal model)."""
    if key not in _built:
        _built[key] = make()
    return _built[key]


def run_unit(unit: Unit, report: Callable[[int], None]) -> UnitResult:
    """Run one unit in a worker; `report(1)` after every reach."""
    exp, c = unit.experiment, unit.condition
    p = _built_once(("pipeline", unit.root), lambda: Pipeline(exp, root=unit.root))
    dm = _built_once(("dm", unit.root), lambda: pl.trained_dm(p))
    world = _built_once(("world", unit.root), lambda: pl.make_world(p, "radial"))
    network = _built_once((c.label, unit.root, "network"), lambda: pl.trained_cerebellum(p, c.lesion)) if c.spiking else None
    controller = _built_once((c.label, unit.root), lambda: cond.controller(p, dm, c, network))
    if network is not None:
        network.clear_rates()
    calls = CallBuffer()
    recording = unit.log and c.intact
    if recording:
        network.record_with(calls.proxy("monitor"))
    centre = np.asarray(exp.robot.workspace.centre_m, float)
    targets = star(centre, exp.radial.radius_m, exp.radial.directions)
    start_q = world.ik(centre)
    log = calls.proxy("log") if unit.log else None

    def noise(k: int, r: int):
        return cond.reach_noise(exp.seed, k, r)

    out = []
    for k in unit.directions:
        reaches = []
        for r in range(exp.radial.test_repetitions):
            if unit.log:
                calls.proxy("reach").start(k, r)
            if recording:
                calls.proxy("reach").align(network.net.t)
            with cond.named(c.label):
                reaches.append(star_reach(world, controller, start_q, targets[k], k, r, tolerance_m=exp.reach.tolerance_m,
                                          timeout_s=exp.reach.timeout_s, logger=log, noise=noise))
            report(1)
        out.append(reaches)
    if c.intact:
        return UnitResult(out, calls, dict(network.net.pops), network.activity)
    return UnitResult(out, calls)


@dataclass
class _NetworkClock:
    """What `recording.McapRecorder` reads of a network: its layout and its present step."""

    pops: dict
    t: int = 0


@dataclass
class _Replay:
    """Replays the units' calls into the run's log, unit by unit in the in-process order, each
    reach shifted to its log time there (and the intact cerebellum's spikes aligned with it)."""

    logger: object
    ordered: list[Unit]
    clock: float = 0.0
    next: int = 0
    done: dict = field(default_factory=dict)
    recorder: object = None
    _network: _NetworkClock | None = None
    _unit: UnitResult | None = None

    def __post_init__(self):
        self.log = Shifted(self.logger, 0.0)

    def add(self, index: int, result: UnitResult) -> None:
        """Unit `index` (in `ordered`) is back: replay it and every later one already back."""
        self.done[index] = result
        while self.next in self.done:
            self._replay(self.ordered[self.next], self.done.pop(self.next))
            self.next += 1

    def _replay(self, unit: Unit, result: UnitResult) -> None:
        if self.logger is None:
            return
        if result.pops is not None and self.recorder is None:
            from .recording import McapRecorder

            self._network = _NetworkClock(result.pops)
            self.recorder = McapRecorder(self._network, self.logger)
        self._unit, self._first = result, unit.directions[0]
        result.calls.replay({"reach": self, "log": self.log, "monitor": self.recorder})

    def start(self, k: int, r: int) -> None:
        """A reach begins: its log time is the clock; the clock moves on past it."""
        self.log.offset_s = self.clock
        done = self._unit.reaches[k - self._first][r]
        self.clock += float(done.t_s[-1]) + GAP_S

    def align(self, step: int) -> None:
        """The cerebellum's step `step` is the reach's start."""
        self._network.t = step
        self.recorder.align(self.log.offset_s)

    def close(self) -> None:
        if self.recorder is not None:
            self.recorder.close()


def run(p: Pipeline, logger, jobs: int) -> tuple[dict, dict | None, dict | None]:
    """The test in `jobs` worker processes: every condition's reaches by label, [direction][repetition],
    and the intact cerebellum's mean rates and PC–DCN correlation over the test; logged to `logger`."""
    exp = p.experiment
    ordered = units(p, logger is not None)
    n = exp.radial.test_repetitions
    bars = {}
    for c in cond.conditions(exp):
        bars[c.label] = p.progress(f"radial test, {c.label}", exp.radial.directions * n)
    by_cost = sorted(range(len(ordered)), key=lambda i: -ordered[i].cost)
    reported = [0] * len(ordered)
    finished = set()
    replay = _Replay(logger, ordered)
    results: dict[str, list] = {c.label: [None] * exp.radial.directions for c in cond.conditions(exp)}
    intact: dict[int, UnitResult] = {}

    def on_report(j: int, count: int) -> None:
        i = by_cost[j]
        if i not in finished:
            reported[i] += count
            bars[ordered[i].condition.label](count)

    def on_result(j: int, result: UnitResult) -> None:
        i = by_cost[j]
        unit = ordered[i]
        finished.add(i)
        bars[unit.condition.label](len(unit.directions) * n - reported[i])
        for k, reaches in zip(unit.directions, result.reaches):
            results[unit.condition.label][k] = reaches
        if unit.condition.intact:
            intact[unit.directions[0]] = result
        replay.add(i, result)

    run_pool(run_unit, [ordered[i] for i in by_cost], jobs, on_report=on_report, on_result=on_result)
    replay.close()
    if not intact:
        return results, None, None
    done = [intact[k] for k in sorted(intact)]
    activity = functools.reduce(operator.add, (r.activity for r in done))
    return results, activity.mean_rates(done[0].pops), activity.pc_dcn_correlation()
