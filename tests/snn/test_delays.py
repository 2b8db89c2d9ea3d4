"""Axonal delays and instantaneous synaptic current (docs/model.md §2–§3).

References: (1) the arithmetic of delays — a pre spike forced at step t must make a post
neuron with a huge weight fire at exactly t + delay, and nowhere else; (2) the scalar NeMo
reference fed I(t) = Σ w over spikes arriving at t, for weights near threshold, which fails
if current persists, decays, or arrives a step early or late.
"""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.snn import Network

from snndrive import gidx, run_forced
from snnref import RS, nemo_scalar, pop, spec

DELAYS = [1, 2, 3, 4, 5, 7, 12]


def _fan_out(delays, w=1000.0, default=False):
    pops = {"pre": pop(RS, N=2), **{f"d{d}": pop(RS) for d in delays}}
    projs = {}
    for d in delays:
        p = {"pre": "pre", "post": f"d{d}", "kind": "a2a", "w_init": w}
        if not (default and d == 1):
            p["delay_ms"] = d
        projs[f"to{d}"] = p
    return Network(spec(pops, projections=projs))


@pytest.mark.parametrize("default", [False, True])
def test_forced_spike_arrives_exactly_delay_steps_later(rng, default):
    """A random train of forced pre spikes (including consecutive steps and gaps longer than
    the ring of any delay) is reproduced by every post neuron shifted by exactly its delay."""
    net = _fan_out(DELAYS, default=default)
    T = 300
    times = np.sort(rng.choice(np.arange(5, T - 20), size=40, replace=False))
    times = np.union1d(times, [100, 101, 102, 150, 150 + 12, 150 + 13])  # bursts and ring wrap
    force = {int(t): gidx(net, "pre", [0]).tolist() for t in times}
    fired = run_forced(net, T, force)
    for d in DELAYS:
        got = [t for t, f in enumerate(fired) if net.local(f"d{d}", f).size]
        assert got == [int(t) + d for t in times if t + d < T], f"delay {d}"


def test_default_delay_is_one():
    net = Network(spec({"A": pop(RS), "B": pop(RS)},
                       projections={"AB": {"pre": "A", "post": "B", "kind": "o2o", "w_init": 1000.0}}))
    fired = run_forced(net, 10, {3: [0]})
    assert [t for t, f in enumerate(fired) if net.local("B", f).size] == [4]


@pytest.mark.parametrize("numerics", ["nemo"])
@pytest.mark.parametrize("w", [4.0, 9.0, 14.0, 22.0, 35.0])
@pytest.mark.parametrize("delay", [1, 3])
def test_postsynaptic_current_is_one_step_sum_of_weights(rng, w, delay, numerics):
    """Three pre neurons with weights w, 2w, 3w onto one RS post: the post's spikes equal the
    scalar reference's under I(t) = Σ w_k·[pre k fired at t − delay] (one step, no decay)."""
    # one o2o-like synapse per pre neuron: three single-neuron sources with weights w, 2w, 3w
    pops = {**{f"s{k}": pop(RS) for k in range(3)}, "post": pop(RS)}
    projs = {f"p{k}": {"pre": f"s{k}", "post": "post", "kind": "a2a", "w_init": w * (k + 1), "delay_ms": delay}
             for k in range(3)}
    net = Network(spec(pops, projections=projs, numerics=numerics))
    T = 600
    force, I = {}, np.zeros(T)
    for t in range(2, T - 5):
        sub = np.flatnonzero(rng.random(3) < 0.08)
        if sub.size:
            force[t] = [int(gidx(net, f"s{k}", [0])[0]) for k in sub]
            if t + delay < T:
                I[t + delay] += sum(w * (k + 1) for k in sub)
    fired = run_forced(net, T, force)
    got = [t for t, f in enumerate(fired) if net.local("post", f).size]
    ref = nemo_scalar(*RS, I).tolist()
    assert got == ref
    if w >= 9.0:
        assert len(ref) > 5  # some kicks do fire the post
    if w <= 4.0:
        assert len(ref) < 30  # … and this comparison includes sub-threshold kicks


def test_negative_weights_inhibit():
    """An inhibitory kick (−w) is subtracted from I on the arrival step only."""
    pops = {"inh": pop(RS), "post": pop(RS)}
    inputs = {"drive": {"kind": "tonic", "target": "post", "current": 6.0}}
    projs = {"ip": {"pre": "inh", "post": "post", "kind": "o2o", "w_init": -40.0, "delay_ms": 2}}
    net = Network(spec(pops, projections=projs, inputs=inputs))
    T = 800
    kicks = list(range(50, T, 37))
    fired = run_forced(net, T, {t: [0] for t in kicks})
    I = np.full(T, 6.0)
    for t in kicks:
        if t + 2 < T:
            I[t + 2] -= 40.0
    got = [t for t, f in enumerate(fired) if net.local("post", f).size]
    assert got == nemo_scalar(*RS, I).tolist()
    assert got != nemo_scalar(*RS, np.full(T, 6.0)).tolist()
