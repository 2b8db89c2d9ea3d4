"""Driving the simulator through its public API (Network, step(force=...), run, weights(), ...)."""

from __future__ import annotations

import numpy as np

from neurocb.snn import Network
from neurocb.snn import compiled

BACKENDS = ["numpy"] + (["numba"] if compiled.AVAILABLE else [])


def gidx(net: Network, pop: str, local) -> np.ndarray:
    """Global indices of local neurons of a population."""
    return net.pops[pop].start + np.asarray(local, dtype=np.int64)


def spike_steps(net: Network, steps: int, pop: str, neuron: int = 0) -> np.ndarray:
    """Run `steps` steps and return the steps at which one neuron fired."""
    out = []
    for _ in range(steps):
        t = net.t
        if neuron in net.local(pop, net.step()):
            out.append(t)
    return np.array(out, dtype=np.int64)


def run_forced(net: Network, steps: int, force: dict[int, list[int]] | None = None, monitors=()):
    """Step `steps` times, forcing the global indices force[t] at step t; returns fired per step."""
    force = force or {}
    fired_all = []
    for _ in range(steps):
        t = net.t
        f = force.get(t)
        fired = net.step(force=np.asarray(f, dtype=np.int64) if f else None)
        for m in monitors:
            m.record_chunk(t, 1, np.full(fired.size, t, dtype=np.int64), fired)
        fired_all.append(fired)
    return fired_all


def edges(net: Network, proj: str) -> tuple[np.ndarray, np.ndarray]:
    """(pre, post) local indices of a projection's synapses, in the order of `weights(proj)`.

    Read from the built projection; `test_connect.test_edges_are_what_delivers` checks
    behaviourally that these are exactly the synapses that carry spikes, in weight order.
    """
    p = net.projections[proj]
    return np.asarray(p.pre_local), np.asarray(p.post_local)


def probe_adjacency(net: Network, proj: str, pre: str, post: str, weight: float = 1000.0) -> np.ndarray:
    """Boolean (n_pre, n_post) adjacency found behaviourally: with every weight of `proj` set
    huge, force each pre neuron alone (delay 1 assumed) and see which post neurons fire on
    arrival. Other projections into `post` should be absent or silent."""
    w = net.weights(proj)
    saved = w.copy()
    w[:] = weight
    n_pre, n_post = net.pops[pre].N, net.pops[post].N
    adj = np.zeros((n_pre, n_post), dtype=bool)
    for i in range(n_pre):
        net.step(force=gidx(net, pre, [i]))
        adj[i, net.local(post, net.step())] = True
    w[:] = saved
    return adj


def record(monitors, t: int, fired: np.ndarray) -> None:
    """Hand one step's spikes to monitors, as `Network.run` does (record_chunk of one step)."""
    for m in monitors if isinstance(monitors, (list, tuple)) else (monitors,):
        m.record_chunk(t, 1, np.full(fired.size, t, dtype=np.int64), np.asarray(fired, dtype=np.int64))


def inputs_per_step(net, rng, steps):
    """Random values for every drive of `net`, one row per step: Gaussian values spread 20 %
    past their range (saturation), signed errors across the olive's threshold, tonic currents
    in [0, 8]."""
    out = {}
    for name, inp in net.spec.inputs.items():
        if inp.kind == "gaussian":
            lo, hi = np.array([v.range for v in inp.variables.values()]).T
            out[name] = rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo), size=(steps, lo.size))
        elif inp.kind == "tonic":
            out[name] = rng.uniform(0, 8, size=(steps, 1))
        else:
            out[name] = rng.uniform(-1, 1, size=(steps, len(inp.dofs)))
    return out
