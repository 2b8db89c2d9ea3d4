"""Spike and rate monitors against the spikes that were forced or counted by hand."""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.snn import Network, RateMonitor, SpikeMonitor

from snndrive import BACKENDS, run_forced
from snnref import PATTERNS, RS, nemo_scalar, pop, shadow_horizon, spec


def _quiet(N=(5, 3)):
    return Network(spec({"A": pop(RS, N=N[0]), "B": pop(RS, N=N[1])}))


def _random_force(net, rng, T, p=0.05):
    force = {}
    for t in range(T):
        sel = np.flatnonzero(rng.random(net.N) < p)
        if sel.size:
            force[t] = sel.tolist()
    return force


def test_spike_monitor_returns_exactly_forced(rng):
    net = _quiet()
    T = 300
    force = _random_force(net, rng, T)
    mon, only_b = SpikeMonitor(net), SpikeMonitor(net, ["B"])
    run_forced(net, T, force, monitors=(mon, only_b))
    for name in ("A", "B"):
        p = net.pops[name]
        exp = [(t, g - p.start) for t in sorted(force) for g in sorted(force[t]) if p.start <= g < p.start + p.N]
        steps, neurons = mon.spikes(name)
        assert list(zip(steps.tolist(), neurons.tolist())) == exp
        assert np.all(np.diff(steps) >= 0)
    for x, y in zip(only_b.spikes("B"), mon.spikes("B")):
        np.testing.assert_array_equal(x, y)
    mon.clear()
    assert mon.spikes("A")[0].size == 0


def _counts(force, net, T):
    c = np.zeros(net.N, dtype=int)
    for t, gs in force.items():
        if t < T:
            c[gs] += 1
    return c


@pytest.mark.parametrize("window", [1, 7, 10])
def test_rate_monitor_matches_counts(rng, window):
    net = _quiet()
    T = 253  # not a multiple of the window: the last partial window counts in totals only
    force = _random_force(net, rng, T, p=0.1)
    rates = RateMonitor(net, window)
    run_forced(net, T, force, monitors=(rates,))
    counts = _counts(force, net, T)
    for name in ("A", "B"):
        sl = net.pops[name].slice
        np.testing.assert_allclose(rates.neuron_rates_hz(name), counts[sl] * 1000.0 / T, rtol=1e-12)
        assert rates.mean_rate_hz(name) == pytest.approx(counts[sl].mean() * 1000.0 / T, rel=1e-12)
        assert rates.summary()[name]["max_hz"] == pytest.approx(counts[sl].max() * 1000.0 / T, rel=1e-12)
        assert rates.summary()[name]["active_frac"] == pytest.approx(np.mean(counts[sl] > 0))
        w = rates.window_rates_hz(name)
        assert w.shape == (T // window, net.pops[name].N)
        for k in range(T // window):
            exp = _counts({t: g for t, g in force.items() if k * window <= t < (k + 1) * window}, net, T)[sl]
            np.testing.assert_allclose(w[k], exp * 1000.0 / window, rtol=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_run_with_monitors_matches_reference(backend):
    """run() in uneven pieces hands every spike to the monitors: tonic RS/FS neurons at I = 10
    against the scalar reference, and RateMonitor totals against those counts."""
    pops = {"RS": pop(RS, N=2), "FS": pop(PATTERNS["FS"])}
    inputs = {"a": {"kind": "tonic", "target": "RS", "current": 10.0},
              "b": {"kind": "tonic", "target": "FS", "current": 10.0}}
    net = Network(spec(pops, inputs=inputs), backend=backend)
    mon, rates = SpikeMonitor(net), RateMonitor(net, 10)
    for n in (1, 99, 250, 13, 637):
        net.run(n, (mon, rates))
    T = 1000
    assert net.t == T
    for name, p, N in (("RS", RS, 2), ("FS", PATTERNS["FS"], 1)):
        ref, horizon = shadow_horizon(nemo_scalar, p, np.full(T, 10.0))
        steps, neurons = mon.spikes(name)
        for i in range(N):
            got = steps[neurons == i]
            np.testing.assert_array_equal(got[got < horizon], ref[ref < horizon])
            assert got.size == ref.size or horizon < T
        ref = got  # FS is fp-chaotic at I = 10 after ~300 ms: count what the network did
        np.testing.assert_allclose(rates.neuron_rates_hz(name), np.full(N, ref.size * 1000.0 / T))
        per_window = np.bincount(ref // 10, minlength=100) * 100.0
        np.testing.assert_allclose(rates.window_rates_hz(name)[:, 0], per_window)


@pytest.mark.parametrize("window", [1, 7, 10])
def test_group_windows_match_forced_counts(rng, window):
    """``per_window="groups"``: each population's and assembly's mean rate per window equals the
    forced spikes counted by hand, fed in uneven chunks; the same from ``"neurons"``; totals
    are kept under every option, and memory per window does not depend on N."""
    net = Network(spec({"A": pop(RS, N=6, assemblies={"x": 2, "y": 4}), "B": pop(RS, N=3)}))
    T = 253
    force = _random_force(net, rng, T, p=0.1)
    steps = np.array([t for t in sorted(force) for _ in force[t]], dtype=np.int64)
    neurons = np.array([g for t in sorted(force) for g in sorted(force[t])], dtype=np.int64)
    mons = {k: RateMonitor(net, window, per_window=k) for k in ("neurons", "groups", None)}
    t0 = 0
    for n in (1, 13, 100, 2, 137):
        sel = (steps >= t0) & (steps < t0 + n)
        for m in mons.values():
            m.record_chunk(t0, n, steps[sel], neurons[sel])
        t0 += n
    counts = _counts(force, net, T)
    for group, sl in (("A", slice(0, 6)), ("B", slice(6, 9)), ("A.x", slice(0, 2)), ("A.y", slice(2, 6))):
        exp = [counts_in.sum() * 1000.0 / (window * (sl.stop - sl.start))
               for counts_in in (_counts({t: g for t, g in force.items() if k * window <= t < (k + 1) * window},
                                         net, T)[sl] for k in range(T // window))]
        for kind in ("neurons", "groups"):
            np.testing.assert_allclose(mons[kind].group_rates_hz(group), exp, rtol=1e-12, err_msg=f"{kind} {group}")
    for m in mons.values():
        np.testing.assert_array_equal(m.total, counts)
    assert all(w.size == 4 for w in mons["groups"].group_windows) and not mons["groups"].windows
    with pytest.raises(ValueError, match="per_window='neurons'"):
        mons["groups"].window_rates_hz("A")
    with pytest.raises(KeyError, match="A.x"):
        mons["groups"].group_rates_hz("C")
