"""Per-layer evaluation harness: build the cerebellum of a candidate, drive it, score one layer.

MF, GC and PC (f1–f3) are scored here on the bare network; DCN (f4) on simulated reaches of the
robot, by `reach_layer`.

A stage's N_test test inputs are drawn once from the stage's seed, so that between trials only
the hyperparameters change; the network is built with the cerebellum's own seed (same
connectivity and noise for every candidate), restricted to the populations that can reach the
scored ones (`scored_network`: the MF stage simulates the mossy fibres alone) where that leaves
their spikes exactly as in the whole network. For each test input the mossy fibres carry the
Gaussian code of one (q1, q2, v*) (docs/model.md §5, §7) for `settle_ms`, unscored, then for `window_ms`,
in which every neuron's spikes are counted. PC (f3) scores each input twice: IO silent (simple
spikes), then IO driven by a signed per-DOF error (complex spikes). The network runs on through
all inputs without reset, as it would in the loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.experiment import ExperimentConfig
from ..config.schema import ErrorInput, GaussianInput, NetworkConfig
from ..snn import Network, SpikeCounter
from . import objectives
from .objectives import Objective

__all__ = ["LAYER_INDEX", "TestInputs", "draw_tests", "evaluate_layer"]

LAYER_INDEX = {"mf": 0, "gc": 1, "pc": 2, "dcn": 3}


@dataclass(frozen=True)
class TestInputs:
    """The N_test inputs of a stage: MF variable values and, for PC, per-DOF errors; for DCN
    the radial-star direction (index) of each test reach, and no MF values (shape (N_test, 0))."""

    mossy: np.ndarray
    errors: np.ndarray | None = None
    directions: np.ndarray | None = None


def _input(net: NetworkConfig, kind: type, target: str) -> str:
    names = [n for n, i in net.inputs.items() if isinstance(i, kind) and i.target == target]
    if not names:
        raise ValueError(f"the cerebellum has no {kind.__name__} input into {target}")
    return names[0]


def draw_tests(experiment: ExperimentConfig, layer: str, seed: int | None = None) -> TestInputs:
    """Draw a stage's test inputs from `seed` (default: the experiment's) and the layer.

    Each MF variable is uniform in its range, except the `velocity` pair, which is a unit
    vector at a uniform angle (v* is a unit desired velocity, docs/model.md §1). For PC each DOF gets an
    error of random sign and magnitude uniform in `error_magnitude`. For DCN each test is one
    direction of the radial star, distinct ones while there are enough (`reach_layer`).
    """
    stage = getattr(experiment.optimise, layer)
    net = experiment.cerebellum
    rng = np.random.default_rng(np.random.SeedSequence([experiment.seed if seed is None else seed,
                                                        LAYER_INDEX[layer]]))
    if layer == "dcn":
        from .reach_layer import draw_directions

        return TestInputs(np.zeros((stage.n_test, 0)), directions=draw_directions(experiment, stage.n_test, rng))
    mossy = net.inputs[_input(net, GaussianInput, "MF")]
    names = list(mossy.variables)
    values = np.stack([rng.uniform(*mossy.variables[v].range, size=stage.n_test) for v in names], axis=1)
    if stage.velocity is not None and all(v in names for v in stage.velocity):
        angle = rng.uniform(0.0, 2.0 * np.pi, size=stage.n_test)
        values[:, names.index(stage.velocity[0])] = np.cos(angle)
        values[:, names.index(stage.velocity[1])] = np.sin(angle)
    errors = None
    if layer == "pc":
        olive = net.inputs[_input(net, ErrorInput, "IO")]
        shape = (stage.n_test, len(olive.dofs))
        errors = rng.choice([-1.0, 1.0], size=shape) * rng.uniform(*stage.error_magnitude, size=shape)
    return TestInputs(values, errors)


def _run_windows(net: Network, blocks: list[dict[str, np.ndarray]], settle_ms: int, window_ms: int) -> np.ndarray:
    """Set each block's drive values, settle, count a window: (n_blocks, N) global counts."""
    counter = SpikeCounter(net)
    out = np.zeros((len(blocks), net.N), dtype=np.int64)
    for b, values in enumerate(blocks):
        for name, value in values.items():
            net.drives[name].set(value)
        if settle_ms:
            net.run(settle_ms)
        counter.reset()
        net.run(window_ms, (counter,))
        out[b] = counter.counts
    return out


SCORED = {"mf": ("MF",), "gc": ("GC", "GgC"), "pc": ("PC", "IO")}
"""The populations whose spikes each layer's objective reads."""


def upstream(net_cfg: NetworkConfig, pops) -> set[str]:
    """`pops` and every population with a path of projections into one of them."""
    keep, todo = set(pops), list(pops)
    while todo:
        post = todo.pop()
        for proj in net_cfg.projections.values():
            if proj.post == post and proj.pre not in keep:
                keep.add(proj.pre)
                todo.append(proj.pre)
    return keep


def _draws(proj) -> bool:
    return proj.lateral_sigma_neurons is None and proj.kind in ("rnd", "prob")


def scored_network(net_cfg: NetworkConfig, layer: str) -> NetworkConfig:
    """The part of `net_cfg` that can affect the spikes `layer` is scored on; else `net_cfg`.

    A population no projection path leads from into the scored ones cannot change their
    spikes, so simulating it is wasted time: in the MF stage, all but the 40 mossy fibres. The
    restricted network is used only when its scored populations then spike exactly as they do
    in the whole one: not both a kept and a dropped population have noise (they share one
    noise stream, drawn for every noisy neuron each step), and no
    dropped projection or scheduled input draws from the connectivity or input generator
    before a kept one (their streams are shared and drawn in order). One thing differs: a
    dropped population whose state becomes non-finite no longer fails the trial.
    """
    keep = upstream(net_cfg, SCORED[layer])
    if keep == set(net_cfg.populations):
        return net_cfg
    noisy = {name for name, pop in net_cfg.populations.items()
             if any(x > 0 for x in (pop.noise_sigma if isinstance(pop.noise_sigma, list) else [pop.noise_sigma]))}
    if noisy & keep and noisy - keep:
        return net_cfg
    for entries, kept, draws in (
            (net_cfg.projections, lambda p: p.pre in keep and p.post in keep, _draws),
            (net_cfg.inputs, lambda i: i.target in keep, lambda i: getattr(i, "schedule", None) is not None)):
        flags = [kept(e) for e in entries.values()]
        last = max((k for k, f in enumerate(flags) if f), default=0)
        if any(not f and draws(e) for e, f in list(zip(entries.values(), flags))[:last]):
            return net_cfg
    spikes = net_cfg.monitor.spikes
    return net_cfg.model_copy(update={
        "populations": {n: p for n, p in net_cfg.populations.items() if n in keep},
        "projections": {n: p for n, p in net_cfg.projections.items() if p.pre in keep and p.post in keep},
        "inputs": {n: i for n, i in net_cfg.inputs.items() if i.target in keep},
        "monitor": net_cfg.monitor if spikes is None else net_cfg.monitor.model_copy(
            update={"spikes": [p for p in spikes if p in keep]})})


def _build(net_cfg: NetworkConfig, backend: str, layer: str | None = None) -> Network:
    spec = net_cfg.without_schedules()
    return Network(spec if layer is None else scored_network(spec, layer), backend=backend)


def _groups(net_cfg: NetworkConfig, pop: str, olive: ErrorInput) -> list[tuple[slice, slice]]:
    sl = net_cfg.populations[pop].assembly_slices()
    return [(sl[d.positive], sl[d.negative]) for d in olive.dofs]


def evaluate_layer(experiment: ExperimentConfig, layer: str, tests: TestInputs, backend: str = "auto",
                   runs_dir=None) -> Objective:
    """Score one candidate experiment on `layer` (f1, f2, f3 or f4 of docs/model.md §8).

    `runs_dir` (DCN only) is the runs root holding the cached babbling and DM stages; DCN runs
    the cerebellum on its own (the reach loop's) backend, `backend` is not used.

    Raises
    ------
    neurocb.snn.SimulationError
        When the candidate network's state becomes non-finite.
    """
    if layer == "dcn":
        from .reach_layer import evaluate_dcn

        return evaluate_dcn(experiment, tests.directions, runs_dir=runs_dir)
    stage = getattr(experiment.optimise, layer)
    net_cfg = experiment.cerebellum
    net = _build(net_cfg, backend, layer)
    mossy_name = _input(net_cfg, GaussianInput, "MF")
    mossy = net.drives[mossy_name]
    view = net.pops
    if layer == "pc":
        olive_name = _input(net_cfg, ErrorInput, "IO")
        olive_spec = net_cfg.inputs[olive_name]
        zero = np.zeros(len(olive_spec.dofs))
        blocks = []
        for m, e in zip(tests.mossy, tests.errors):
            blocks += [{mossy_name: m, olive_name: zero}, {olive_name: e}]
        counts = _run_windows(net, blocks, stage.settle_ms, stage.window_ms)
        pc = counts[:, view["PC"].slice]
        driven = _driven(net_cfg, olive_spec, tests.errors)
        return objectives.f3_pc(pc[0::2], pc[1::2], driven, _groups(net_cfg, "PC", olive_spec), stage.window_ms,
                                stage.ss_desired_hz, stage.cs_desired_hz, stage.threshold_hz, stage.weights,
                                io_counts=counts[1::2, view["IO"].slice])
    counts = _run_windows(net, [{mossy_name: m} for m in tests.mossy], stage.settle_ms, stage.window_ms)
    if layer == "mf":
        assemblies = dict(zip(mossy.names, mossy.local))
        nearest = np.stack([np.abs(tests.mossy[:, [k]] - c[None, :]).argmin(axis=1)
                            for k, c in enumerate(mossy.centres)], axis=1)
        return objectives.f1_mf(counts[:, view["MF"].slice], assemblies, nearest, stage.window_ms,
                                stage.desired_max_hz, stage.weights)
    return objectives.f2_gc(counts[:, view["GC"].slice], counts[:, view["GgC"].slice], stage.window_ms,
                            stage.gc_desired_hz, stage.ggc_desired_hz, stage.phi, stage.active_fraction,
                            stage.weights)


def _driven(net_cfg: NetworkConfig, olive: ErrorInput, errors: np.ndarray) -> np.ndarray:
    """(N_test, N_PC) mask of the PCs whose IO assembly (same name) receives the error current."""
    sl = net_cfg.populations["PC"].assembly_slices()
    mask = np.zeros((errors.shape[0], net_cfg.populations["PC"].N), dtype=bool)
    for n, row in enumerate(errors):
        for e, dof in zip(row, olive.dofs):
            if e > olive.threshold:
                mask[n, sl[dof.positive]] = True
            elif e < -olive.threshold:
                mask[n, sl[dof.negative]] = True
    return mask
