"""neurocb.analysis.layer_checks against what is known without it.

Each measurement runs on a tiny network written here whose answer follows from a plain Euler loop
of single Izhikevich neurons, written out below from the equations (NeMo's 4 × 0.25 ms sub-steps,
docs/model.md §2) rather than taken from the simulator: the granule cells driven by known currents,
the olive by a known error, Purkinje cells with no synaptic input, and deep nuclei whose only
input besides a bias is one Purkinje cell's inhibition of known weight. And the measuring copy
is checked to be the shipped network itself, bit for bit, while its injection hook holds 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from neurocb.analysis import layer_checks as lc
from neurocb.config import load_config
from neurocb.config.schema import NetworkConfig
from neurocb.models.cerebellum import Cerebellum

from lone_neuron import euler_spikes

ROOT = Path(__file__).resolve().parents[2]
WINDOW = 33
CYCLES, WARMUP = 32, 2
RS = dict(a=0.02, b=0.2, c=-65.0, d=8.0)          # regular spiking: a smooth f–I curve
IO = dict(a=0.02, b=0.25, c=-65.0, d=6.0)         # the table's olive
DCN = dict(a=0.45, b=0.08, c=-56.0, d=17.0)       # the table's deep nuclei
FOUR = {"x+": 3, "x-": 3, "y+": 3, "y-": 3}
CROSSED = {"x-": 3, "x+": 3, "y-": 3, "y+": 3}


def counted_rate_hz(spikes: np.ndarray) -> float:
    """A neuron's rate over the counted cycles (the warm-up ones left out), as layer_checks counts."""
    start, stop = WARMUP * WINDOW, CYCLES * WINDOW
    return float(((spikes >= start) & (spikes < stop)).sum() * 1000.0 / (stop - start))


def steps(value: float) -> np.ndarray:
    return np.full(CYCLES * WINDOW, float(value))


def tiny(gc: dict | None = None, pc: dict | None = None, *, w_pc_dcn: float = -1.0, dcn_bias: float | None = None,
         olive_i_max: float = 10.0) -> NetworkConfig:
    """A cerebellum with nothing but what `Cerebellum` needs: four MF, a GC layer with assemblies
    `gc` (name → (size, tonic current)), 12 PC (params `pc`), 12 IO, 12 DCN (bias optional), and
    only the projections IO→PC and PC→DCN (one to one)."""
    gc = gc or {"all": (10, 0.0)}
    populations = {
        "MF": {**RS, "N": 4, "assemblies": {"q1": 2, "q2": 2}},
        "GC": {**RS, "N": sum(n for n, _ in gc.values()), "assemblies": {k: n for k, (n, _) in gc.items()}},
        "PC": {**(pc or RS), "N": 12, "assemblies": FOUR},
        "IO": {**IO, "N": 12, "assemblies": FOUR},
        "DCN": {**DCN, "N": 12, "assemblies": CROSSED},
    }
    inputs = {
        "mossy": {"kind": "gaussian", "target": "MF", "i_max": 10.0,
                  "variables": {"q1": {"range": [0, 1]}, "q2": {"range": [0, 1]}}},
        "olive": {"kind": "error", "target": "IO", "threshold": 0.1, "i_max": olive_i_max,
                  "dofs": [{"positive": "x+", "negative": "x-"}, {"positive": "y+", "negative": "y-"}]},
    }
    for name, (_, current) in gc.items():
        inputs[f"gc_{name}"] = {"kind": "tonic", "target": "GC", "assembly": name, "current": current}
    if dcn_bias is not None:
        inputs["dcn_bias"] = {"kind": "tonic", "target": "DCN", "current": dcn_bias}
    projections = {"IO_PC": {"pre": "IO", "post": "PC", "kind": "o2o", "w_init": 43.0},
                   "PC_DCN": {"pre": "PC", "post": "DCN", "kind": "o2o", "w_init": w_pc_dcn}}
    return NetworkConfig.model_validate({"name": "tiny", "populations": populations, "projections": projections,
                                         "inputs": inputs})


RUN = dict(cycles=CYCLES, warmup_cycles=WARMUP)


def test_gc_active_fraction_is_the_driven_cells_share_of_cycles_with_a_spike():
    """30 of 100 GC driven (20 weakly: a spike in some cycles only; 10 strongly: every cycle), 70
    undriven: the expected fraction is Σ (cells × share of counted cycles with ≥ 1 spike) / 100,
    each share from the Euler loop."""
    cfg = tiny({"weak": (20, 6.0), "strong": (10, 20.0), "off": (70, 0.0)})

    def share(current):
        s = euler_spikes(RS, steps(current))
        active = np.zeros(CYCLES, bool)
        active[s // WINDOW] = True
        return active[WARMUP:].mean()

    assert 0.2 < share(6.0) < 0.9 and share(20.0) == 1.0 and share(0.0) == 0.0   # the cases are what they claim
    expected = (20 * share(6.0) + 10 * share(20.0)) / 100
    assert lc.gc_active_fraction(cfg, **RUN) == pytest.approx(expected, abs=1e-12)


def test_pc_gain_is_the_slope_of_the_single_neurons_f_i_curve():
    """12 PC with no synaptic input (the olive silent): their mean rate at each injected current is
    a single neuron's, so slope, residual and monotonicity are those of the Euler f–I curve."""
    cfg = tiny()
    levels = [4.0, 6.0, 8.0, 10.0, 12.0, 14.0]
    rates = np.array([counted_rate_hz(euler_spikes(RS, steps(x))) for x in levels])
    slope, intercept = np.polyfit(levels, rates, 1)
    residual = np.sqrt(np.mean((rates - (slope * np.asarray(levels) + intercept)) ** 2))
    assert slope > 1.0 and residual > 0.1                                          # a real, curved f–I
    sweep = lc.pc_sweep(cfg, levels, **RUN)
    np.testing.assert_allclose(sweep.pc_hz, rates, atol=1e-9)
    assert sweep.slope_hz_per_mv_ms == pytest.approx(slope, rel=1e-9)
    assert sweep.residual_hz == pytest.approx(residual, rel=1e-6)
    assert sweep.monotonic
    assert lc.pc_gain_hz_per_mv_ms(cfg, levels, **RUN) == pytest.approx(slope, rel=1e-9)
    assert lc.pc_gain_residual_hz(cfg, levels, **RUN) == pytest.approx(residual, rel=1e-6)


def test_io_rate_under_a_known_error():
    """Error +0.5 on x and −0.5 on y (threshold 0.1): IO x+ and y− (6 of 12) receive i_max, the
    rest nothing, so the mean rate is ½ of a single IO's at i_max. With the network's own error
    from a sensed velocity and a silent DCN (ṽ ≡ 0) it is the sensed velocity itself."""
    cfg = tiny(olive_i_max=10.0)
    driven = counted_rate_hz(euler_spikes(IO, steps(10.0)))
    assert counted_rate_hz(euler_spikes(IO, steps(0.0))) == 0.0 and driven > 10.0
    errors = np.tile([0.5, -0.5], (CYCLES, 1))
    assert lc.io_rate_hz(cfg, errors, **RUN) == pytest.approx(driven / 2, abs=1e-9)
    assert lc.io_rate_hz(cfg, sensed=errors, delay_cycles=3, **RUN) == pytest.approx(driven / 2, abs=1e-9)
    one_side = np.tile([0.5, 0.05], (CYCLES, 1))                                  # y below threshold
    assert lc.io_rate_hz(cfg, one_side, **RUN) == pytest.approx(driven / 4, abs=1e-9)


@pytest.mark.parametrize("w", [-4.0, -30.0])
def test_dcn_modulation_of_a_nucleus_whose_only_input_is_its_purkinje_cell(w):
    """DCN on a bias of 20 mV/ms, inhibited by one PC each (weight w, delivered 1 ms after the PC
    spike; −4 leaves the saturated DCN firing, −30 silences it): the Euler chain PC → DCN at each
    level, with the PC silent and with it firing every step, gives the expected
    (DCN(L) − DCN(H)) / (DCN silent − DCN saturated)."""
    bias = 20.0
    cfg = tiny(w_pc_dcn=w, dcn_bias=bias)
    levels = [4.0, 8.0, 14.0, 20.0]
    sweep = lc.pc_sweep(cfg, levels, extremes=True, **RUN)

    def dcn_rate(pc_spikes):
        kicks = np.zeros(CYCLES * WINDOW)
        arriving = pc_spikes + 1
        kicks[arriving[arriving < kicks.size]] = w
        return counted_rate_hz(euler_spikes(DCN, bias + kicks))

    pc = [euler_spikes(RS, steps(x)) for x in levels]
    pc_hz = np.array([counted_rate_hz(s) for s in pc])
    dcn_hz = np.array([dcn_rate(s) for s in pc])
    silent = dcn_rate(np.zeros(0, int))
    saturated_pc = euler_spikes(RS, steps(sweep.saturate_mv_ms))
    saturated = dcn_rate(saturated_pc)
    assert counted_rate_hz(saturated_pc) == 1000.0 and counted_rate_hz(euler_spikes(RS, steps(sweep.saturate_mv_ms / 2))) < 1000.0
    assert silent > saturated and dcn_hz[0] > dcn_hz[-1]                          # the PC do inhibit
    assert (saturated > 0) == (w == -4.0)
    np.testing.assert_allclose(sweep.pc_hz, pc_hz, atol=1e-9)
    np.testing.assert_allclose(sweep.dcn_hz, dcn_hz, atol=1e-9)
    assert (sweep.silent_dcn_hz, sweep.saturated_pc_hz, sweep.saturated_dcn_hz) == pytest.approx((silent, 1000.0, saturated))
    expected = (dcn_hz[np.argmin(pc_hz)] - dcn_hz[np.argmax(pc_hz)]) / (silent - saturated)
    assert lc.dcn_modulation_by_pc(cfg, levels, **RUN) == pytest.approx(expected, abs=1e-12)


def test_the_measuring_copy_is_the_network_itself_while_nothing_is_injected():
    """The shipped network, its weights and mossy coding changed, stepped by `Cerebellum.step`
    (learning off) and by the measuring copy with its PC injection at 0: the same spikes in every
    cycle and the same membrane state at the end, bit for bit."""
    cfg = load_config(ROOT / "configs" / "network" / "cerebellum_efference.yaml")
    cb = Cerebellum(cfg, WINDOW, dcn_max_hz=100.0, v_max=1.2, seed=7)
    rng = np.random.default_rng(1)
    gc_pc = cb.net.weights("GC_PC")
    gc_pc[:] = rng.uniform(0.0, 0.5, gc_pc.size)
    cb.mossy.set_coding("q1", np.linspace(-165, -140, 10), np.full(10, 3.0))
    signals = lc.random_signals(cb, 8, hold_cycles=2, seed=3)
    probe = lc._Probe(cb)
    copied = probe.run(signals, warmup_cycles=0)
    cb.reset_state()
    for k, s in enumerate(signals):
        cb.step(s, None, learn=False)
        np.testing.assert_array_equal(copied[k], cb.counter.counts, err_msg=f"cycle {k}")
    np.testing.assert_array_equal(probe.cb.net.neurons.v, cb.net.neurons.v)
    np.testing.assert_array_equal(probe.cb.net.neurons.u, cb.net.neurons.u)
    assert copied[:, cb.net.pops["PC"].slice].sum() > 0 and copied[:, cb.net.pops["GC"].slice].sum() > 0


def test_layer_checks_returns_the_five_and_leaves_its_source_alone():
    cfg = tiny({"weak": (20, 6.0), "off": (80, 0.0)}, w_pc_dcn=-8.0, dcn_bias=20.0)
    cb = lc.cerebellum(cfg, window_ms=WINDOW)
    w, v = cb.net.w.copy(), cb.net.neurons.v.copy()
    levels = [4.0, 8.0, 14.0]
    out = lc.layer_checks(cb, levels=levels, errors=np.tile([0.5, -0.5], (CYCLES, 1)), **RUN)
    assert set(out) == {"gc_active_fraction", "pc_gain_hz_per_mv_ms", "pc_gain_residual_hz", "io_rate_hz",
                        "dcn_modulation_by_pc", "pc_rate_monotonic"}
    weak = euler_spikes(RS, steps(6.0))
    active = np.zeros(CYCLES, bool)
    active[weak // WINDOW] = True
    assert out["gc_active_fraction"] == pytest.approx(20 * active[WARMUP:].mean() / 100, abs=1e-12)   # the Euler share
    assert out["io_rate_hz"] == pytest.approx(counted_rate_hz(euler_spikes(IO, steps(10.0))) / 2, abs=1e-9)
    assert out["pc_gain_hz_per_mv_ms"] == lc.pc_gain_hz_per_mv_ms(cfg, levels, **RUN)
    assert out["dcn_modulation_by_pc"] == lc.dcn_modulation_by_pc(cfg, levels, **RUN)
    assert out["pc_rate_monotonic"] is True
    np.testing.assert_array_equal(cb.net.w, w)
    np.testing.assert_array_equal(cb.net.neurons.v, v)


def test_dcn_modulation_takes_the_levels_where_the_pc_fire_least_and_most():
    """A non-monotonic sweep: L and H are where the PC rate is lowest and highest, not its ends."""
    sweep = lc.PCSweep(np.array([-1.0, 0.0, 1.0, 2.0]), np.array([50.0, 20.0, 90.0, 60.0]),
                       np.array([100.0, 110.0, 80.0, 95.0]), 0.0, 0.0, 0.0, False,
                       silent_dcn_hz=120.0, saturated_pc_hz=1000.0, saturated_dcn_hz=20.0)
    assert sweep.dcn_modulation == pytest.approx((110.0 - 80.0) / (120.0 - 20.0))


def test_random_signals_stay_on_the_mossy_code():
    cb = lc.cerebellum(tiny())
    signals = lc.random_signals(cb, 12, hold_cycles=4, seed=5)
    q = np.array([s["q"] for s in signals])
    assert q.shape == (12, 2) and q.min() >= 0.0 and q.max() <= 1.0
    assert len({tuple(row) for row in q}) == 3                                     # redrawn every 4 cycles


def test_a_runs_cerebellum_and_inputs(tiny_radial):
    """A real (tiny) run: its trained cerebellum is rebuilt on the pipeline's connectivity with the
    saved weights, its training inputs read back cycle by cycle, and the checks run on them."""
    cb_dir = max(tiny_radial.glob("radial/*-cb"))
    signals, sensed, tau = lc.run_inputs(cb_dir, reaches=2)
    assert len(signals) == len(sensed) > 0 and tau >= 1 and set(signals[0]) >= {"q", "v_hat"}
    trained, untrained = lc.run_cerebellum(cb_dir), lc.run_cerebellum(cb_dir, trained=False)
    with np.load(cb_dir / "cerebellum.npz") as data:
        np.testing.assert_array_equal(trained.net.w, data["w"])
        np.testing.assert_array_equal(untrained.mossy.centres[0], data[f"mossy/{untrained.mossy.names[0]}/centres"])
    assert not np.array_equal(untrained.net.w, trained.net.w)
    out = lc.layer_checks(trained, signals, sensed=sensed, delay_cycles=tau, levels=[-1.0, 0.0, 1.0])
    assert 0.0 < out["gc_active_fraction"] < 1.0 and out["io_rate_hz"] > 0.0
    assert all(np.isfinite(out[k]) for k in ("pc_gain_hz_per_mv_ms", "pc_gain_residual_hz", "dcn_modulation_by_pc"))
