"""Izhikevich numerics (docs/model.md §2) against independent references.

- Scalar re-implementations of each scheme (snnref.nemo_scalar / iz2003_scalar, written from
  docs/model.md §2): spike steps must be *identical* over ≥ 1 s, for many parameter sets and for constant
  and stepped currents.
- scipy `solve_ivp` (LSODA, rtol = atol = 1e-10, event at v = 30, manual reset) of the ODEs:
  both schemes converge only to O(dt), so spike times are compared with stated tolerances.
- Izhikevich (2003) Fig. 2 firing patterns, and the measured facts about the cerebellar
  parameters listed in docs/model.md §2.
"""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.snn import Network, RateMonitor, SimulationError, SpikeMonitor

from snndrive import BACKENDS
from snnref import CEREBELLUM, PATTERNS, RS, SCALAR, isis, nemo_scalar, ode_spike_times, pop, shadow_horizon, spec

T_MS = 1200


def _bank(params: dict, numerics: str, backend: str = "numpy"):
    """One single-neuron population per parameter set, each with its own tonic drive."""
    pops = {name: pop(p) for name, p in params.items()}
    inputs = {f"I_{name}": {"kind": "tonic", "target": name, "current": 0.0} for name in params}
    return Network(spec(pops, inputs=inputs, numerics=numerics), backend=backend)


def _simulate_bank(net, currents: dict[str, np.ndarray], block: int = 50) -> dict[str, np.ndarray]:
    """Run the bank with piecewise-constant per-population currents (changing only at
    multiples of `block`), via drives[...].set and run(block); spike steps per population."""
    T = len(next(iter(currents.values())))
    mon = SpikeMonitor(net)
    for t0 in range(0, T, block):
        for name, I in currents.items():
            assert np.all(I[t0:t0 + block] == I[t0])
            net.drives[f"I_{name}"].set(I[t0])
        net.run(min(block, T - t0), (mon,))
    out = {}
    for name in currents:
        steps, neurons = mon.spikes(name)
        out[name] = steps[neurons == 0]
    return out


def _stepped(rng, T, lo, hi, hold=100):
    levels = rng.uniform(lo, hi, size=T // hold + 1)
    return np.repeat(levels, hold)[:T]


def _seed(request):
    """Seed from the test name without the backend, so both backends get the same currents."""
    import hashlib
    name = request.node.name.replace("-numba", "").replace("-numpy", "")
    return int.from_bytes(hashlib.sha256(name.encode()).digest()[:4], "little")


STABLE_2003 = {k: v for k, v in {**PATTERNS, **CEREBELLUM}.items() if k != "PC"}


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("numerics", ["nemo", "izhikevich2003"])
@pytest.mark.parametrize("profile", ["zero", "constant_low", "constant_high", "stepped"])
def test_scheme_matches_scalar_reference(numerics, profile, backend, request):
    """Spike steps identical to the independent scalar scheme over 1.2 s for every Fig. 2 and
    cerebellar parameter set (PC excluded under izhikevich2003, where it diverges)."""
    params = {**PATTERNS, **CEREBELLUM} if numerics == "nemo" else STABLE_2003
    rng = np.random.default_rng(_seed(request))
    T = T_MS
    currents = {}
    for name in params:
        if profile == "zero":
            currents[name] = np.zeros(T)
        elif profile == "constant_low":
            currents[name] = np.full(T, rng.uniform(3.0, 6.0))
        elif profile == "constant_high":
            currents[name] = np.full(T, rng.uniform(10.0, 25.0))
        else:
            currents[name] = _stepped(rng, T, -5.0, 20.0)
    got = _simulate_bank(_bank(params, numerics, backend), currents)
    compared, full = 0, 0
    for name, p in params.items():
        ref, horizon = shadow_horizon(SCALAR[numerics], p, currents[name])
        # Identical spike steps up to the reference's floating-point shadowing horizon (the whole
        # run unless the regime is chaotic at the ulp level, e.g. GgC: see shadow_horizon).
        np.testing.assert_array_equal(got[name][got[name] < horizon], ref[ref < horizon],
                                      err_msg=f"{name} under {numerics}, {profile}, horizon {horizon}")
        compared += int(np.sum(ref < horizon))
        full += horizon == T and ref.size >= 10
    # the comparison is not vacuous (izhikevich2003 is fp-chaotic in most spiking regimes, so
    # there the horizons are mostly 100–600 ms; NeMo's are mostly the whole run)
    assert profile == "zero" or compared > 100
    assert profile == "zero" or numerics != "nemo" or full >= 5


@pytest.mark.parametrize("I", [5.0, 7.0, 10.0, 15.0])
def test_nemo_regular_spiking_vs_ode(I):
    """NeMo numerics vs solve_ivp, RS neuron, constant I over 2 s.

    Tolerances (O(dt) scheme, spikes reported per 1 ms step): first spike within 1.5 ms of the
    ODE's (step centre), second within 3.5 ms, spike count and mean steady ISI within 6 %.
    A scheme with u from the old v, or without the stop at v = 30, misses these."""
    T = 2000
    ode = ode_spike_times(*RS, I, T)
    sim = _simulate_bank(_bank({"RS": RS}, "nemo"), {"RS": np.full(T, I)})["RS"]
    assert ode.size >= 15
    assert abs(sim[0] + 0.5 - ode[0]) <= 1.5
    assert abs(sim[1] + 0.5 - ode[1]) <= 3.5
    assert abs(sim.size - ode.size) <= 0.06 * ode.size
    assert np.mean(isis(sim)[3:]) == pytest.approx(np.mean(np.diff(ode)[3:]), rel=0.06)


@pytest.mark.parametrize("I", [5.0, 7.0, 10.0, 15.0])
def test_izhikevich2003_regular_spiking_vs_ode(I):
    """Izhikevich-2003 numerics vs solve_ivp, RS neuron, 2 s.

    The 2003 scheme updates u once per ms from the overshooting v of a spiking step, so it is
    much coarser than NeMo's: first spike within 1.5 ms, spike count within 20 % (measured:
    −6 % … −15 %, always fewer spikes than the ODE)."""
    T = 2000
    ode = ode_spike_times(*RS, I, T)
    sim = _simulate_bank(_bank({"RS": RS}, "izhikevich2003"), {"RS": np.full(T, I)})["RS"]
    assert abs(sim[0] + 0.5 - ode[0]) <= 1.5
    assert 0.8 * ode.size <= sim.size <= ode.size


def test_nemo_is_closer_to_ode_than_2003():
    """At I = 10 the NeMo scheme's RS spike count is closer to the ODE's than the 2003 scheme's."""
    T, I = 2000, 10.0
    ode = ode_spike_times(*RS, I, T).size
    nemo = _simulate_bank(_bank({"RS": RS}, "nemo"), {"RS": np.full(T, I)})["RS"].size
    iz = _simulate_bank(_bank({"RS": RS}, "izhikevich2003"), {"RS": np.full(T, I)})["RS"].size
    assert abs(nemo - ode) < abs(iz - ode)


# -- Izhikevich (2003) Fig. 2 firing patterns under a step current I = 10 (NeMo numerics) ----

@pytest.fixture(scope="module")
def patterns():
    T = 1000
    net = _bank(PATTERNS, "nemo")
    got = _simulate_bank(net, {k: np.full(T, 10.0) for k in PATTERNS})
    return {k: v.astype(float) for k, v in got.items()}


def test_rs_tonic_with_adaptation(patterns):
    s = patterns["RS"]
    d = isis(s)
    assert 15 <= s.size <= 40
    assert np.all(np.diff(d) >= 0), "RS ISIs must not shrink (spike-frequency adaptation)"
    assert d[-1] / d[0] > 1.5
    assert np.ptp(d[-10:]) <= 1  # settles to regular tonic firing


def test_ib_initial_burst_then_tonic(patterns):
    d = isis(patterns["IB"])
    assert np.all(d[:2] < 10), "IB starts with a burst"
    assert np.all(d[2:] > 25), "then fires single spikes"
    assert np.ptp(d[-10:]) <= 1


def test_ch_repeated_bursts(patterns):
    d = isis(patterns["CH"])
    short, long_ = d < 10, d > 30
    assert short.sum() >= 30 and long_.sum() >= 10, "bimodal ISIs: within- and between-burst"
    assert np.all(short | long_)
    # every burst (run between long ISIs) has at least 2 spikes, over the whole second
    starts = np.flatnonzero(long_)
    assert np.all(np.diff(starts) >= 2)
    assert patterns["CH"][-1] > 800


def test_fs_fast_without_adaptation(patterns):
    s, d = patterns["FS"], isis(patterns["FS"])
    rs = patterns["RS"]
    assert s.size >= 80, "fast spiking"
    assert s.size > 3 * rs.size
    assert np.ptp(d[5:]) <= 2, "no adaptation after the first few spikes"
    assert d[-1] / d[0] < 2.0
    first_half = np.sum(s < 500)
    assert first_half - np.sum(s >= 500) <= 0.1 * s.size


def test_lts_faster_than_rs_with_adaptation(patterns):
    lts, rs = patterns["LTS"], patterns["RS"]
    d = isis(lts)
    assert lts.size > 2 * rs.size
    assert d[0] < 6 and d[-1] > 2 * d[0]
    assert np.all(np.diff(d[:6]) > 0)


# -- docs/model.md §2 measured facts ----------------------------------------------------------------

def _steady_rate_hz(spikes, skip_ms=200):
    s = spikes[spikes >= skip_ms]
    return 1000.0 / np.mean(np.diff(s))


@pytest.fixture(scope="module", params=BACKENDS)
def cerebellar_zero_input(request):
    T = 2000
    net = Network(spec({k: pop(p, N=3) for k, p in CEREBELLUM.items()}), backend=request.param)
    mon = SpikeMonitor(net)
    rates = RateMonitor(net)
    net.run(T, (mon, rates))
    return net, mon, rates, T


@pytest.mark.parametrize("name, rate", [("GgC", 227.0), ("PC", 334.0), ("BC", 167.0)])
def test_tonic_populations_fire_without_input(cerebellar_zero_input, name, rate):
    net, mon, rates, T = cerebellar_zero_input
    steps, neurons = mon.spikes(name)
    s = steps[neurons == 0]
    assert _steady_rate_hz(s) == pytest.approx(rate, abs=3.0)
    assert rates.neuron_rates_hz(name) == pytest.approx(np.full(3, rate), abs=4.0)
    ref, horizon = shadow_horizon(nemo_scalar, CEREBELLUM[name], np.zeros(T))
    np.testing.assert_array_equal(s[s < horizon], ref[ref < horizon])
    assert abs(s.size - ref.size) <= 0.02 * ref.size


@pytest.mark.parametrize("name", ["MF", "GC", "IO", "DCN"])
def test_resting_populations_stay_silent(cerebellar_zero_input, name):
    net, mon, rates, T = cerebellar_zero_input
    assert mon.spikes(name)[0].size == 0


@pytest.mark.parametrize("use_run, backend", [(False, "numpy")] + [(True, b) for b in BACKENDS])
def test_pc_under_izhikevich2003_raises_naming_pc(use_run, backend):
    pops = {"GC": pop(CEREBELLUM["GC"], N=5), "PC": pop(CEREBELLUM["PC"], N=2), "BC": pop(CEREBELLUM["BC"], N=2)}
    net = Network(spec(pops, numerics="izhikevich2003"), backend=backend)
    with pytest.raises(SimulationError, match="PC") as err, np.errstate(all="ignore"):  # noqa: PT012
        if use_run:
            net.run(20)
        else:
            for _ in range(20):
                net.step()
    msg = str(err.value)
    assert "GC" not in msg.replace("PC", "") and "BC" not in msg
    assert "step" in msg
    step = net.t
    assert step <= 20
    assert str(step) in msg


@pytest.mark.parametrize("backend", BACKENDS)
def test_pc_under_nemo_stays_finite(backend):
    net = Network(spec({"PC": pop(CEREBELLUM["PC"], N=2)}), backend=backend)
    net.run(3000)  # raises SimulationError if the state ever became non-finite
    assert net.t == 3000


def test_pc_rate_under_constant_current_is_off_or_fast():
    """docs/model.md §2: a PC has a resting state exactly where 0.04v² + (5 − b)v + 140 + I = 0
    has real roots (u = bv at a fixed point), I < (5 − b)²/0.16 − 140 ≈ −51.6; just above it,
    under NeMo numerics at 1 ms steps, it already fires at ≈ 90 Hz: no rate between 0 and ≈ 90 Hz
    for a steady input, and 12 units of current take it from silence to 250 Hz."""
    a, b, c, d = CEREBELLUM["PC"]
    onset = (5.0 - b) ** 2 / 0.16 - 140.0
    currents = np.array([onset - 0.5, onset + 0.5, onset + 1.5, onset + 11.5])
    net = _bank({f"I{k}": (a, b, c, d) for k in range(currents.size)}, "nemo")
    for k, current in enumerate(currents):
        net.drives[f"I_I{k}"].set(current)
    mon = SpikeMonitor(net)
    net.run(3000, (mon,))
    rates = []
    for k in range(currents.size):
        steps = mon.spikes(f"I{k}")[0]
        rates.append(0.0 if steps[steps >= 1000].size < 2 else _steady_rate_hz(steps, skip_ms=1000))
    assert rates[0] == 0.0
    assert 80.0 <= rates[1] <= 100.0
    assert rates[1] <= rates[2] <= rates[3]
    assert all(r == 0.0 or r >= 80.0 for r in rates)
    assert rates[3] >= 250.0
