"""The compiled (Numba) backend against the NumPy engine: the same spikes and weights, bit for bit.

The NumPy engine is the readable reference (and is itself tested against independent
integrations elsewhere); the compiled kernel must reproduce it exactly, including noise,
scheduled inputs, delays, both STDP rules with their apply schedules, mixed `step`/`run` use, and
drives set before every one-step run (the compiled backend's encoders against NumPy's).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.config.schema import NetworkConfig
from neurocb.snn import Network, RateMonitor, SimulationError, SpikeMonitor
from neurocb.snn import compiled

from snndrive import inputs_per_step

pytestmark = pytest.mark.skipif(not compiled.AVAILABLE, reason="numba not installed")

CEREBELLUM = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum.yaml"


def _run_both(spec: NetworkConfig, steps: list[int]):
    out = {}
    for backend in ("numpy", "numba"):
        net = Network(spec, backend=backend)
        spikes, rates = SpikeMonitor(net), RateMonitor(net, 7)
        for n in steps:
            net.run(n, (spikes, rates))
        out[backend] = (net, spikes, rates)
    return out


def _assert_same(out):
    (a, sa, ra), (b, sb, rb) = out["numpy"], out["numba"]
    for pop in a.pops:
        for x, y in zip(sa.spikes(pop), sb.spikes(pop)):
            np.testing.assert_array_equal(x, y, err_msg=pop)
    np.testing.assert_array_equal(a.w, b.w)
    np.testing.assert_array_equal(a.neurons.v, b.neurons.v)
    np.testing.assert_array_equal(a.neurons.u, b.neurons.u)
    np.testing.assert_array_equal(np.stack(ra.windows), np.stack(rb.windows))
    for pa, pb in zip(a._plastic, b._plastic):
        np.testing.assert_array_equal(pa.stdp.acc, pb.stdp.acc)


def test_cerebellum_with_noise_and_stdp_is_identical():
    spec = load_config(CEREBELLUM)
    for pop in spec.populations.values():
        pop.noise_sigma = 2.0
    out = _run_both(spec, [1, 333, 1000, 166])
    assert sum(out["numpy"][2].total) > 10_000
    assert not np.array_equal(out["numpy"][0].weights("IO_DCN"), np.full(144, 0.47)), "STDP changed nothing"
    _assert_same(out)


def _toy(numerics="nemo", rule=None):
    rules = {"hat": {"rule": "symmetric", "S": 0.05, "tau1_ms": 8, "tau2_ms": 12, "apply_every_ms": 50},
             "anti": {"rule": "antisymmetric", "S_a": 0.04, "S_b": 0.03, "tau_a_ms": 15, "tau_b_ms": 25,
                      "apply_every_ms": 20, "pairing": "nearest"}}
    rs = {"a": 0.02, "b": 0.2, "c": -65, "d": 8}
    return NetworkConfig.model_validate({
        "numerics": numerics, "seed": 12,
        "populations": {"A": {**rs, "N": 30, "noise_sigma": 6.0}, "B": {**rs, "N": 20, "noise_sigma": 3.0},
                        "C": {"a": 0.1, "b": 0.2, "c": -65, "d": 2, "N": 10}},
        "projections": {
            "AB": {"pre": "A", "post": "B", "kind": "prob", "value": 0.5, "w_init": 4.0, "w_max": 9.0,
                   "delay_ms": 3, "plasticity": rule},
            "BC": {"pre": "B", "post": "C", "kind": "rnd", "value": 5, "w_init": 5.0, "delay_ms": 1},
            "CB": {"pre": "C", "post": "B", "kind": "a2a", "w_init": -2.0, "w_max": -6.0, "delay_ms": 5,
                   "plasticity": rule},
        },
        "plasticity": {rule: rules[rule]} if rule else {},
        "inputs": {"drive": {"kind": "tonic", "target": "A", "current": 4.0}},
    })


@pytest.mark.parametrize("rule", ["hat", "anti"])
@pytest.mark.parametrize("numerics", ["nemo", "izhikevich2003"])
def test_delays_rules_and_numerics_are_identical(numerics, rule):
    out = _run_both(_toy(numerics, rule), [250, 1, 749])
    assert out["numpy"][1].spikes("C")[0].size > 0
    _assert_same(out)


@pytest.mark.parametrize("numerics", ["nemo", "izhikevich2003"])
def test_decaying_synaptic_currents_are_identical(numerics):
    """τ > 0: AB and CB share one decaying current but arrive with different delays (two groups
    of one channel), BC has its own; B also gets nothing instantaneous, C nothing else."""
    spec = _toy(numerics, "anti")
    for name, tau in (("AB", 3.0), ("CB", 3.0), ("BC", 6.0)):
        spec.projections[name].tau_syn_ms = tau
    spec.projections["BC"].w_init = 1.5
    out = _run_both(spec, [250, 1, 749])
    assert out["numpy"][0].syn_taus == (3.0, 6.0)
    assert out["numpy"][1].spikes("C")[0].size > 0
    _assert_same(out)
    np.testing.assert_array_equal(out["numpy"][0]._syn, out["numba"][0]._syn)


def test_step_and_run_interleave_on_shared_state():
    spec = _toy("nemo", "anti")
    ref = Network(spec, backend="numpy")
    mixed = Network(spec, backend="numba")
    ref.run(300)
    mixed.run(100)
    for _ in range(100):
        mixed.step()
    mixed.run(100)
    np.testing.assert_array_equal(ref.neurons.v, mixed.neurons.v)
    np.testing.assert_array_equal(ref.w, mixed.w)


def test_non_finite_state_is_reported_by_both_backends():
    spec = load_config(CEREBELLUM, ["numerics=izhikevich2003"])
    messages = []
    for backend in ("numpy", "numba"):
        net = Network(spec, backend=backend)
        with pytest.raises(SimulationError, match=r"in PC \(12 neurons\).*izhikevich2003") as info:
            net.run(200)
        assert net.t < 30
        messages.append(str(info.value))
    assert messages[0] == messages[1]


def test_reset_state_returns_to_rest_and_keeps_weights():
    """After reset_state a network behaves as a fresh one with the same weights (noise aside)."""
    spec = _toy("nemo", "anti")
    for pop in spec.populations.values():
        pop.noise_sigma = 0.0
    trained = Network(spec, backend="numba")
    trained.run(400)
    trained.reset_state()
    fresh = Network(spec, backend="numba")
    fresh.w[:] = trained.w
    for net in (trained, fresh):
        net.drives["drive"].set(4.0)
    a, b = SpikeMonitor(trained), SpikeMonitor(fresh)
    trained.run(200, (a,))
    fresh.run(200, (b,))
    for pop in trained.pops:
        np.testing.assert_array_equal(a.spikes(pop)[1], b.spikes(pop)[1])
        np.testing.assert_array_equal(a.spikes(pop)[0] - 400, b.spikes(pop)[0])


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_plasticity_off_pairs_nothing_and_spikes_the_same(backend):
    spec = _toy("nemo", "anti")
    on, off = Network(spec, backend=backend), Network(spec, backend=backend)
    off.plastic = False
    a, b = SpikeMonitor(on), SpikeMonitor(off)
    on.run(15, (a,))
    off.run(15, (b,))          # before the first apply (every 20 ms) weights are equal, so spikes are
    for pop in on.pops:
        for x, y in zip(a.spikes(pop), b.spikes(pop)):
            np.testing.assert_array_equal(x, y)
    assert any(p.stdp.acc.any() for p in on._plastic)
    off.run(500)
    assert not any(p.stdp.acc.any() for p in off._plastic)
    np.testing.assert_array_equal(off.w, Network(spec, backend=backend).w)


@pytest.mark.parametrize("config", ["cerebellum.yaml", "cerebellum_efference.yaml"])
@pytest.mark.parametrize("plastic", [False, True])
def test_inputs_set_every_step_are_identical(config, plastic):
    """A protocol that sets every drive before each one-step run: the compiled backend's bound
    drives encode with compiled code and the kernel takes one call per step; spikes, state,
    weights and the drives' currents must be the NumPy engine's, bit for bit."""
    spec = load_config(CEREBELLUM.parent / config).without_schedules()
    spec.populations["GC"].noise_sigma = 1.0
    values = inputs_per_step(Network(spec, backend="numpy"), np.random.default_rng(3), 400)
    nets = {}
    for backend in ("numpy", "numba"):
        net = Network(spec, backend=backend)
        net.plastic = plastic
        spikes = SpikeMonitor(net)
        for k in range(400):
            for name, drive in net.drives.items():
                drive.set(values[name][k])
            net.run(1, (spikes,))
        nets[backend] = (net, spikes)
    (a, sa), (b, sb) = nets["numpy"], nets["numba"]
    assert b.drives["mossy"].bound and not a.drives["mossy"].bound
    assert sum(sa.spikes(p)[0].size for p in a.pops) > 1000
    for pop in a.pops:
        for x, y in zip(sa.spikes(pop), sb.spikes(pop)):
            np.testing.assert_array_equal(x, y, err_msg=pop)
    for x, y in [(a.neurons.v, b.neurons.v), (a.neurons.u, b.neurons.u), (a.w, b.w), (a._syn, b._syn),
                 (a.input_current, b.input_current)]:
        np.testing.assert_array_equal(x.view(np.int64), y.view(np.int64))
    for name in a.drives:
        np.testing.assert_array_equal(a.drives[name].current.view(np.int64), b.drives[name].current.view(np.int64))


def _drive_pair(kind):
    """The same drive twice, one left with the NumPy encoding and one bound (compiled encoding).
    The Gaussian one encodes its variables out of assembly order, one assembly not at all, so the
    compiled path writes through a scatter; the error one has overlapping DOFs."""
    if kind == "gaussian":
        pops = {"MF": {"a": 0.2, "b": 0.17, "c": -59, "d": 14, "N": 15, "assemblies": {"q": 5, "v": 7, "w": 3}}}
        inputs = {"mossy": {"kind": "gaussian", "target": "MF", "i_max": 12.0, "saturate": True, "variables": {
            "v": {"range": [-1.0, 1.0], "centres": [-1.0, -0.6, -0.3, 0.0, 0.2, 0.5, 1.0], "sigma": 0.25},
            "q": {"range": [-170.0, -135.0]}}}}
    else:
        pops = {"IO": {"a": 0.02, "b": 0.25, "c": -65, "d": 6, "N": 9, "assemblies": {"a": 3, "b": 3, "c": 3}}}
        inputs = {"olive": {"kind": "error", "target": "IO", "threshold": 0.3, "i_max": 8.0,
                            "dofs": [{"positive": "a", "negative": "b"}, {"positive": "b", "negative": "c"}]}}
    spec = NetworkConfig.model_validate({"populations": pops, "inputs": inputs})
    ref, fast = (next(iter(Network(spec, backend="numba").drives.values())) for _ in range(2))
    fast.bind(np.zeros_like(fast.current))
    return ref, fast


def _bits(x: np.ndarray) -> np.ndarray:
    """The bit patterns of x, every NaN as one: a NaN's sign is not arithmetic (LLVM may move a
    negation across a division), and a NaN current stops the run anyway (SimulationError)."""
    return np.where(np.isnan(x), np.nan, x).view(np.int64)


@pytest.mark.parametrize("kind", ["gaussian", "error"])
def test_compiled_encoding_is_the_reference_bit_for_bit(kind):
    ref, fast = _drive_pair(kind)
    n = len(ref.names) if kind == "gaussian" else len(ref.positive)
    rng = np.random.default_rng(7)
    rows = [rng.uniform(-200, 20, n) if kind == "gaussian" else rng.uniform(-1, 1, n) for _ in range(2000)]
    rows += [np.full(n, x) for x in (0.0, -0.0, 0.3, -0.3, 1e300, -1e300, np.inf, -np.inf, np.nan)]
    for saturate in ((True, False) if kind == "gaussian" else (None,)):
        if saturate is not None:
            ref.saturate = fast.saturate = saturate
        for row in rows:
            ref.set(row)
            fast.set(row)
            np.testing.assert_array_equal(_bits(ref.current), _bits(fast.current), err_msg=f"{row}")


def test_numba_cache_falls_back_to_a_temporary_folder_only_where_nothing_else_is_writable(tmp_path):
    from neurocb.snn.numba_cache import fallback_cache_dir

    package, home = tmp_path / "site-packages" / "neurocb" / "snn", tmp_path / "home"
    assert fallback_cache_dir(package, home, can_write=lambda p: True) is None
    assert fallback_cache_dir(package, home, can_write=lambda p: p == home / ".cache") is None
    assert fallback_cache_dir(package, home, can_write=lambda p: p == package) is None
    folder = fallback_cache_dir(package, home, can_write=lambda p: False)
    assert folder is not None and folder.name.startswith("neurocb-numba")


@pytest.mark.parametrize("kind", ["gaussian", "error"])
def test_encoding_a_block_is_setting_row_by_row_bit_for_bit(kind):
    """`Drive.encode` (a run's input block, one exp over all rows) against `set` one row at a
    time, NumPy and compiled encodings alike, over the same hard rows as above."""
    ref, fast = _drive_pair(kind)
    n = ref.n_values
    rng = np.random.default_rng(8)
    rows = [rng.uniform(-200, 20, n) if kind == "gaussian" else rng.uniform(-1, 1, n) for _ in range(500)]
    rows = np.array(rows + [np.full(n, x) for x in (0.0, -0.0, 0.3, -0.3, 1e300, -1e300, np.inf, -np.inf, np.nan)])
    for saturate in ((True, False) if kind == "gaussian" else (None,)):
        if saturate is not None:
            ref.saturate = fast.saturate = saturate
        with np.errstate(over="ignore", invalid="ignore"):
            block = ref.encode(rows)
        assert block.shape == (len(rows), ref.current.size)
        for k, row in enumerate(rows):
            for drive in (ref, fast):
                with np.errstate(over="ignore", invalid="ignore"):
                    drive.set(row)
                np.testing.assert_array_equal(_bits(drive.current), _bits(block[k]), err_msg=f"{row}")
