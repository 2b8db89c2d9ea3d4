"""The radial test's conditions: their labels in the order they run (and are logged), what each
needs built, and the camera noise every one of them meets reach by reach.

One list serves the in-process test and its worker processes (`radial_parallel`), so both run
the same controllers in the same order.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from . import pipeline as pl
from .stages import Pipeline, rng_for

LESIONED = "CB lesioned"
IDEAL = "ideal model"


@dataclass(frozen=True)
class Condition:
    """One condition of the test.

    `kind` is "dm" (DM alone), "cb" (DM + a trained cerebellum: the intact one, or the one
    trained with cell lesion `lesion`), "lesioned" (ṽ ≡ 0) or "ideal" (the ideal forward model).
    """

    label: str
    kind: str
    lesion: str | None = None
    learns: bool = False

    @property
    def spiking(self) -> bool:
        """Whether it runs a cerebellar network, whose state (weights if it learns, rates and
        spikes in any case) carries from reach to reach, so its reaches must run in order."""
        return self.kind == "cb"

    @property
    def intact(self) -> bool:
        """Whether it runs the intact cerebellum (whose rates and spikes the test reports)."""
        return self.kind == "cb" and self.lesion is None


def conditions(exp) -> list[Condition]:
    """The conditions of experiment `exp`, in the order the test runs them."""
    from ..models.lesions import LABELS

    learn = exp.cb.learn_in_test
    out = [Condition("DM", "dm"), Condition("DM+CB", "cb", learns=learn)]
    if exp.test.lesion_control:
        out.append(Condition(LESIONED, "lesioned"))
    if exp.test.ideal_control:
        out.append(Condition(IDEAL, "ideal"))
    out += [Condition(LABELS[name], "cb", lesion=name, learns=learn) for name in exp.test.cell_lesions]
    return out


def controller(p: Pipeline, dm, condition: Condition, network=None):
    """The controller of `condition` around DM `dm`; `network` is its trained cerebellum (kind "cb")."""
    from ..models.cerebellum import LesionedCerebellum
    from ..models.controller import Controller

    if condition.kind == "dm":
        return Controller(dm)
    if condition.kind == "cb":
        label = None if condition.intact else condition.label
        return Controller(dm, pl.smith(p, network, learn=condition.learns), label=label)
    if condition.kind == "lesioned":
        return Controller(dm, pl.smith(p, LesionedCerebellum(), learn=False), label=LESIONED)
    if condition.kind == "ideal":
        return Controller(dm, pl.smith(p, pl.ideal_model(p), learn=False), label=IDEAL)
    raise ValueError(f"unknown condition kind {condition.kind!r}")


def reach_noise(seed: int, k: int, r: int) -> np.random.Generator:
    """The camera-noise stream of repetition `r` to target `k`: the same in every condition."""
    return rng_for(seed, "world", "radial", "reach", str(k), str(r))


def _quiet(net) -> bool:
    """No population of network config `net` draws current noise."""
    return all(not np.any(np.asarray(pop.noise_sigma, float) > 0) for pop in net.populations.values())


def history_free_dm(exp) -> bool:
    """Whether DM's commands depend on nothing but its inputs since the reach began: no current
    noise and no scheduled input, whose random streams run on from reach to reach (and condition
    to condition) and would tie every reach to the ones before it."""
    net = exp.dm.network
    return _quiet(net) and all(getattr(inp, "schedule", None) is None for inp in net.inputs.values())


def history_free_cerebellum(exp) -> bool:
    """Whether a trained cerebellum's predictions in a test reach depend on nothing before the
    reach: its weights frozen for the test (`cb.learn_in_test` false) and no current noise. Its
    state is reset at every reach from rest (`SmithPredictor.reset`: every radial reach; chained
    reaches carry it on) and its inputs are the protocol's (the model drops their schedules), so
    then each radial reach, or each direction's, may run anywhere."""
    return not exp.cb.learn_in_test and _quiet(exp.cerebellum)


@contextmanager
def named(label: str):
    """Inside: a simulation that fails (a diverging loop's non-finite command, a MuJoCo warning)
    is said with the condition whose controller it ran, so that the one line names it."""
    from ..robot import SimulationError

    try:
        yield
    except SimulationError as exc:
        raise SimulationError(f"{label}: {exc}") from None


def run_in_process(p: Pipeline, logger, world_name: str, task, reaches: int, what: str) -> tuple[dict, dict, dict]:
    """Every condition of the test on one world (`make_world(p, world_name)`), one after another
    on one log clock: `task(world, controller, clock_s=…, progress=…, on_reach=…)` runs one
    condition's reaches and returns them and the log clock after them. Returns the reaches by
    condition label, and the intact cerebellum's mean rates (each with the network time it is over,
    `duration_s`) and PC–DCN correlation over its reaches. Shared by the radial and the deformable
    test."""
    exp = p.experiment
    dm = pl.trained_dm(p)
    cb = pl.trained_cerebellum(p)
    networks = {c.lesion: cb if c.intact else pl.trained_cerebellum(p, c.lesion)
                for c in conditions(exp) if c.spiking}
    world = pl.make_world(p, world_name)
    results, clock = {}, 0.0
    cb.clear_rates()
    recorder = pl.spike_recorder(cb, logger)
    for c in conditions(exp):
        ctl = controller(p, dm, c, networks.get(c.lesion))
        with named(ctl.label):
            results[ctl.label], clock = task(world, ctl, clock_s=clock, progress=p.progress(f"{what}, {ctl.label}", reaches),
                                             on_reach=recorder.align if recorder is not None and c.intact else None)
    if recorder is not None:
        recorder.close()
    world.close()
    return results, cb.mean_rates(), cb.pc_dcn_correlation()
