"""Decaying synaptic currents (`Projection.tau_syn_ms`): τ = 0 is the instantaneous kick of
before, bit for bit; τ > 0 decays as the analytic exponential w·exp(−k/τ), in both backends."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.config.schema import NetworkConfig
from neurocb.snn import Network, SpikeMonitor
from neurocb.snn import compiled
from snndrive import BACKENDS

TUNED = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum_tuned.yaml"

INSTANTANEOUS_FINGERPRINT = {
    "znver3": (13206, "6819fefb851a6278ec949bd85d0cc201c637b5f39e5f4ddd98e7011852314d7c"),
    "znver5": (13206, "f094042d248bbb42bd1a0537fe6e2c8b693652dbeacabe23070564d6476427c3"),
}
"""(spikes, SHA-256 of `_fingerprint`) of cerebellum_tuned.yaml with noise σ = 2, 400 steps, made
by the NumPy engine of commit 3dca2da, before synaptic currents could decay, under uv.lock's
package set (NumPy 2.4.6), per CPU as LLVM names it: NumPy picks SIMD kernels for the CPU it
runs on, so the last bits, and the hash, differ between an AMD Zen 3 and a Zen 5. A CPU or a
lock refresh not listed here is re-made by running that commit's engine on it (a `git
worktree` on PYTHONPATH, docs/reproducibility.md); today's engine must then give the same."""


class _Collect:
    def __init__(self):
        self.steps, self.neurons = [], []

    def record_chunk(self, t0, n, steps, neurons):
        self.steps.append(np.array(steps, np.int64))
        self.neurons.append(np.array(neurons, np.int64))


def _fingerprint(net: Network, steps: int = 400) -> tuple[int, str]:
    """(spike count, SHA-256 of every spike's step and neuron, then the weights, v and u)."""
    rec = _Collect()
    net.run(steps, (rec,))
    h = hashlib.sha256()
    for arr in (np.concatenate(rec.steps), np.concatenate(rec.neurons)):
        h.update(arr.tobytes())
    for arr in (net.w, net.neurons.v, net.neurons.u):
        h.update(np.ascontiguousarray(arr, dtype=np.float64).tobytes())
    return sum(map(len, rec.neurons)), h.hexdigest()


def _tuned_with_noise() -> NetworkConfig:
    spec = load_config(TUNED)
    for pop in spec.populations.values():
        pop.noise_sigma = 2.0
    return spec


@pytest.mark.parametrize("backend", BACKENDS)
def test_tau_zero_is_the_instantaneous_engine_bit_for_bit(backend):
    from neurocb.runs.provenance import cpu_info

    cpu = cpu_info()["llvm_name"]
    if cpu not in INSTANTANEOUS_FINGERPRINT:
        pytest.skip(f"no fingerprint of commit 3dca2da's engine on a {cpu} CPU (INSTANTANEOUS_FINGERPRINT says how "
                    "to make one)")
    net = Network(_tuned_with_noise(), backend=backend)
    assert net.syn_taus == () and not net._syn.size
    assert _fingerprint(net) == INSTANTANEOUS_FINGERPRINT[cpu]


def _pair(tau: float, delay: int = 2, w: float = 1.5, tonic: float | None = None) -> NetworkConfig:
    rs = {"a": 0.02, "b": 0.2, "c": -65, "d": 8}
    return NetworkConfig.model_validate({
        "populations": {"A": {**rs, "N": 1}, "B": {**rs, "N": 1}},
        "projections": {"AB": {"pre": "A", "post": "B", "kind": "o2o", "w_init": w, "delay_ms": delay,
                               "tau_syn_ms": tau}},
        "inputs": {"drive": {"kind": "tonic", "target": "A", "current": tonic}} if tonic else {},
    })


def test_one_kick_decays_as_the_analytic_exponential():
    """A spike of A at step 0 reaches B at step `delay` with current w, then w·exp(−k/τ) k steps
    later; nothing before. B's input is read from `input_current` (B gets nothing else)."""
    tau, delay, w = 5.0, 2, 1.5
    net = Network(_pair(tau, delay, w), backend="numpy")
    b = net.pops["B"].start
    seen = []
    for t in range(200):
        net.step(force=np.array([0]) if t == 0 else None)
        seen.append(net.input_current[b])
        assert net.synaptic_current(tau)[b] == net.input_current[b]
    k = np.arange(200) - delay
    expected = np.where(k >= 0, w * np.exp(-np.maximum(k, 0) / tau), 0.0)
    np.testing.assert_allclose(seen, expected, rtol=1e-12, atol=0)
    assert seen[delay] == w
    assert not net.neurons.v[b] >= 30
    assert sum(seen) == pytest.approx(w / (1 - math.exp(-1 / tau)), rel=1e-7)


@pytest.mark.parametrize("backend", BACKENDS)
def test_kicks_superpose_in_both_backends(backend):
    """A tonically driven A fires repeatedly; B's input is Σ over arrived spikes s of
    w·exp(−(t − s − delay)/τ), whatever backend runs it."""
    tau, delay, w = 7.5, 3, 0.8
    net = Network(_pair(tau, delay, w, tonic=30.0), backend=backend)
    spikes = SpikeMonitor(net)
    b = net.pops["B"].start
    seen = []
    for _ in range(150):
        net.run(1, (spikes,))
        seen.append(net.input_current[b])
    fired = spikes.spikes("A")[0]
    assert fired.size > 5
    t = np.arange(150)[:, None]
    lag = t - fired[None, :] - delay
    expected = np.where(lag >= 0, w * np.exp(-np.maximum(lag, 0) / tau), 0.0).sum(axis=1)
    np.testing.assert_allclose(seen, expected, rtol=1e-12, atol=1e-15)


def test_reset_state_clears_the_synaptic_current():
    net = Network(_pair(5.0, tonic=10.0), backend="numpy")
    net.run(50)
    assert net.synaptic_current(5.0).any()
    net.reset_state()
    assert not net.synaptic_current(5.0).any()
    with pytest.raises(ValueError):
        net.synaptic_current(5.0)[0] = 1.0
    with pytest.raises(KeyError, match="these do: 5"):
        net.synaptic_current(2.0)


def _mixed() -> NetworkConfig:
    spec = _tuned_with_noise()
    spec.projections["PC_DCN"].tau_syn_ms = 10.0
    spec.projections["MF_DCN"].tau_syn_ms = 4.0
    spec.projections["GC_PC"].tau_syn_ms = 4.0
    spec.projections["MF_DCN"].w_init = 8.0
    return spec


@pytest.mark.skipif(not compiled.AVAILABLE, reason="numba not installed")
def test_decaying_currents_are_identical_in_both_backends():
    """Two τ channels (one reaching PC and DCN, so its span covers BC between them), with
    instantaneous projections into the same populations, noise and STDP."""
    nets = {b: Network(_mixed(), backend=b) for b in BACKENDS}
    assert nets["numpy"].syn_taus == (4.0, 10.0)
    prints = {b: _fingerprint(net, 600) for b, net in nets.items()}
    assert prints["numpy"] == prints["numba"]
    assert prints["numpy"] != INSTANTANEOUS_FINGERPRINT
    np.testing.assert_array_equal(nets["numpy"]._syn, nets["numba"]._syn)
    np.testing.assert_array_equal(nets["numpy"].input_current, nets["numba"].input_current)
