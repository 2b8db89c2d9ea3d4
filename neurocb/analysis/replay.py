"""A recorded reach replayed through the trained cerebellum, for what the log does not hold.

The log holds every spike, but not the membrane state, nor the network without its Golgi cells.
This replays the mossy signals of one reach of the training (``cb_training.npz``: what the
cerebellum was fed, cycle by cycle) through the trained network (``cerebellum.npz``), learning off
and the olive silent (no teaching signal), one 1 ms step at a time, recording MF, GC and PC
spikes and the Purkinje cells' ``(v, u)`` (docs/model.md §2, §7): once as trained and once with
every Golgi→granule weight set to 0 (Golgi inhibition removed at test time, the paper's MF/GC
figure with and without Golgi cells). Deterministic: the same run gives the same replay.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

RECORDED = ("MF", "GC", "PC")


@dataclass
class Replay:
    """What one replay recorded.

    Attributes
    ----------
    spikes
        ``{pop: (times in the reach (s), neuron ids)}`` of :data:`RECORDED`.
    sizes
        ``{pop: N}``.
    assemblies
        ``{pop: {name: (start, stop)}}`` local index ranges.
    v, u
        ``(steps, N_PC)`` Purkinje membrane potential (mV) and recovery variable.
    pc_b
        The Purkinje cells' Izhikevich ``b`` (for the u-nullcline).
    seconds
        Length of the replay (s).
    """

    spikes: dict[str, tuple[np.ndarray, np.ndarray]]
    sizes: dict[str, int]
    assemblies: dict[str, dict[str, tuple[int, int]]]
    v: np.ndarray
    u: np.ndarray
    pc_b: float
    seconds: float


def reach_signals(training_file: Path, direction: int, repetition: int) -> list[dict[str, np.ndarray]]:
    """The signals the cerebellum was fed in one training reach, one mapping per control cycle."""
    with np.load(training_file) as data:
        prefix = f"{direction}/{repetition}/signal/"
        names = [f[len(prefix):] for f in data.files if f.startswith(prefix)]
        if not names:
            raise ValueError(f"{training_file}: no signals of the reach to direction {direction}, "
                             f"repetition {repetition}")
        series = {n: np.asarray(data[prefix + n], dtype=np.float64) for n in names}
    return per_cycle(series)


def per_cycle(series: dict[str, np.ndarray]) -> list[dict[str, np.ndarray]]:
    """{name: per-cycle array} as one mapping per control cycle, cut to the shortest series."""
    cycles = min(len(v) for v in series.values())
    return [{n: v[i] for n, v in series.items()} for i in range(cycles)]


def replay(experiment, cb_dir: Path, direction: int, repetition: int, *, golgi: bool = True) -> Replay:
    """Replay training reach (`direction`, `repetition`) of the cb stage in `cb_dir` through its
    trained cerebellum (`experiment`: the run's ExperimentConfig), with or without Golgi inhibition."""
    from ..protocols.pipeline import CB_FILE, CB_TRAINING_FILE, build_cerebellum
    from ..snn import SpikeMonitor

    cb = build_cerebellum(experiment)
    cb.load(Path(cb_dir) / CB_FILE)
    net = cb.net
    if not golgi:
        net.weights("GgC_GC")[:] = 0.0
    signals = reach_signals(Path(cb_dir) / CB_TRAINING_FILE, direction, repetition)
    monitor = SpikeMonitor(net, list(RECORDED))
    pc = net.pops["PC"]
    t_start = net.t
    v, u = [], []
    for cycle in signals:
        cb.mossy.set(cb.encode(cycle))
        cb.olive.set(np.zeros(2))
        for _ in range(cb.window):
            net.run(1, (monitor,))
            v.append(net.neurons.v[pc.slice].copy())
            u.append(net.neurons.u[pc.slice].copy())
        net.apply_plasticity(0.0)
    spikes = {}
    for pop in RECORDED:
        steps, ids = monitor.spikes(pop)
        spikes[pop] = ((steps - t_start) * 1e-3, ids)
    assemblies = {pop: {name: (sl.start - net.pops[pop].start, sl.stop - net.pops[pop].start)
                        for name, sl in net.pops[pop].assemblies.items()}
                  for pop in RECORDED if net.pops[pop].assemblies}
    return Replay(spikes, {pop: net.pops[pop].N for pop in RECORDED}, assemblies, np.asarray(v), np.asarray(u),
                  float(experiment.cerebellum.populations["PC"].b), len(signals) * cb.window * 1e-3)
