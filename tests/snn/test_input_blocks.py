"""A run given its inputs as a block (`Network.run(..., inputs=...)`) against the per-step loop.

`inputs={"mossy": values}` promises exactly what `drives["mossy"].set(values[k])` before each
`run(1)` does: the same spikes, state (v, u, weights, STDP traces and accumulators, synaptic and
input currents) and, afterwards, the same drive `value` and `current`, bit for bit, on both
backends, with noise and with plasticity on or off, across the compiled backend's chunk
boundaries; monitors see the same spikes and windows. Misused, it fails before running.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.snn import Network, RateMonitor, SimulationError, SpikeMonitor
from neurocb.snn import compiled

from snndrive import BACKENDS, inputs_per_step

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "network"
RUNS = [1, 1150, 49]
"""Lengths of the block runs compared with 1200 one-step runs: the middle one crosses the
compiled backend's longest chunk (1,000 steps at the cerebellum's size)."""


def _per_step(spec, backend, plastic, values, steps):
    net = Network(spec, backend=backend)
    net.plastic = plastic
    monitors = (SpikeMonitor(net), RateMonitor(net, 7))
    for k in range(steps):
        for name, drive in net.drives.items():
            if name in values:
                drive.set(values[name][k])
        net.run(1, monitors)
    return net, monitors


def _as_blocks(spec, backend, plastic, values, runs):
    net = Network(spec, backend=backend)
    net.plastic = plastic
    monitors = (SpikeMonitor(net), RateMonitor(net, 7))
    k = 0
    for n in runs:
        net.run(n, monitors, inputs={name: v[k:k + n] for name, v in values.items()})
        k += n
    return net, monitors


def _assert_identical(a, b, what):
    (na, (sa, ra)), (nb, (sb, rb)) = a, b
    assert na.t == nb.t
    for pop in na.pops:
        for x, y in zip(sa.spikes(pop), sb.spikes(pop)):
            np.testing.assert_array_equal(x, y, err_msg=f"{what}: {pop}")
    np.testing.assert_array_equal(np.stack(ra.windows), np.stack(rb.windows), err_msg=what)
    arrays = [(na.neurons.v, nb.neurons.v), (na.neurons.u, nb.neurons.u), (na.w, nb.w), (na._syn, nb._syn),
              (na.input_current, nb.input_current)]
    for pa, pb in zip(na._plastic, nb._plastic):
        arrays += [(pa.stdp.acc, pb.stdp.acc)]
        arrays += [(x.m, y.m) for x, y in ((pa.stdp.pre_trace, pb.stdp.pre_trace),
                                           (pa.stdp.post_trace, pb.stdp.post_trace))]
        arrays += [(x.t, y.t) for x, y in ((pa.stdp.pre_trace, pb.stdp.pre_trace),
                                           (pa.stdp.post_trace, pb.stdp.post_trace))]
    for name in na.drives:
        arrays += [(na.drives[name].current, nb.drives[name].current),
                   (np.asarray(na.drives[name].value), np.asarray(nb.drives[name].value))]
    for x, y in arrays:
        assert x.dtype == y.dtype and x.shape == y.shape, what
        np.testing.assert_array_equal(x.view(np.int64) if x.dtype == float else x,
                                      y.view(np.int64) if y.dtype == float else y, err_msg=what)


@pytest.mark.skipif(not compiled.AVAILABLE, reason="numba not installed")
@pytest.mark.parametrize("config", ["cerebellum.yaml", "cerebellum_efference.yaml"])
@pytest.mark.parametrize("plastic", [False, True])
def test_a_block_of_inputs_is_the_per_step_loop(config, plastic):
    """Every drive given new values every step, with GC noise: blocks on either backend against
    the one-step loop on either backend (the NumPy one-step loop is the reference)."""
    spec = load_config(CONFIGS / config).without_schedules()
    spec.populations["GC"].noise_sigma = 1.0
    steps = sum(RUNS)
    values = inputs_per_step(Network(spec, backend="numpy"), np.random.default_rng(5), steps)
    ref = _per_step(spec, "numpy", plastic, values, steps)
    assert sum(ref[1][0].spikes(p)[0].size for p in ref[0].pops) > 3000
    blocks = _as_blocks(spec, "numba", plastic, values, RUNS)
    assert blocks[0]._runner.max_steps < max(RUNS), "the test must cross a chunk boundary"
    _assert_identical(ref, blocks, "numba blocks vs numpy per step")
    _assert_identical(ref, _per_step(spec, "numba", plastic, values, steps), "numba per step")
    _assert_identical(ref, _as_blocks(spec, "numpy", plastic, values, RUNS), "numpy blocks")


def _one_scheduled():
    """The cerebellum with the mossy fibres on their own schedule and the olive free."""
    spec = load_config(CONFIGS / "cerebellum.yaml")
    spec.inputs["olive"].schedule = None
    assert spec.inputs["mossy"].schedule is not None
    return spec


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_block_for_one_drive_while_another_follows_its_schedule(backend):
    """Chunks end where the schedule changes; the block's rows go on across those ends."""
    spec = _one_scheduled()
    values = {"olive": np.random.default_rng(9).uniform(-1, 1, size=(sum(RUNS), 2))}
    ref = _per_step(spec, "numpy", True, values, sum(RUNS))
    _assert_identical(ref, _as_blocks(spec, backend, True, values, RUNS), f"{backend} blocks")


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_block_that_cannot_be_applied_fails_before_running(backend):
    net = Network(_one_scheduled(), backend=backend)
    good = np.zeros((10, 2))
    with pytest.raises(KeyError, match=r"unknown drive 'oliv'.*drives: mossy, olive"):
        net.run(10, inputs={"olive": good, "oliv": good})
    with pytest.raises(ValueError, match=r"inputs\['olive'\] has shape \(9, 2\); expected \(10, 2\)"):
        net.run(10, inputs={"olive": good[:9]})
    with pytest.raises(ValueError, match=r"shape \(2, 10\); expected \(10, 2\)"):
        net.run(10, inputs={"olive": good.T})
    with pytest.raises(ValueError, match=r"shape \(10,\); expected \(10, 2\)"):
        net.run(10, inputs={"olive": good[:, 0]})
    with pytest.raises(ValueError, match=r"drive 'mossy' has a schedule of its own"):
        net.run(10, inputs={"mossy": np.zeros((10, 4))})
    assert net.t == 0 and net.drives["olive"].value is None


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_one_value_drive_takes_a_1d_block(backend):
    """A tonic drive's value is one number: (steps,) and (steps, 1) blocks are the same."""
    spec = load_config(CONFIGS / "cerebellum.yaml").without_schedules()
    spec = type(spec).model_validate({**spec.model_dump(), "inputs": {
        **spec.model_dump()["inputs"], "tonic": {"kind": "tonic", "target": "GC", "current": 1.0}}})
    currents = np.random.default_rng(2).uniform(0, 8, size=300)
    ref = _per_step(spec, "numpy", False, {"tonic": currents[:, None]}, 300)
    _assert_identical(ref, _as_blocks(spec, backend, False, {"tonic": currents}, [120, 180]), backend)


def test_a_run_that_goes_non_finite_leaves_the_drives_at_the_failing_step():
    """izhikevich2003 makes PC blow up within ~11 steps: the block run stops where the per-step
    loop does, with the same message and each drive set to the failing step's row."""
    spec = load_config(CONFIGS / "cerebellum.yaml", ["numerics=izhikevich2003"]).without_schedules()
    values = inputs_per_step(Network(spec, backend="numpy"), np.random.default_rng(4), 200)
    seen = []
    for backend in BACKENDS:
        for blocked in (False, True):
            net = Network(spec, backend=backend)
            with pytest.raises(SimulationError) as info:
                if blocked:
                    net.run(200, inputs=values)
                else:
                    for k in range(200):
                        for name, drive in net.drives.items():
                            drive.set(values[name][k])
                        net.run(1)
            seen.append((str(info.value), net.t, *(net.drives[n].current.tobytes() for n in values)))
    assert 0 < seen[0][1] < 30
    assert all(s == seen[0] for s in seen)
