"""External drives (docs/model.md §5, §7): Gaussian codes, IO error current, tonic, noise.

References: snnref.gaussian_currents (the docs/model.md §5 formula by hand) and the docs/model.md §7 threshold
rule, checked on the currents the network's public `drives` deliver at every step and on the
spikes they cause (scalar NeMo reference).
"""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.snn import Network, SpikeMonitor

from snndrive import BACKENDS, record
from snnref import CEREBELLUM, RS, gaussian_currents, nemo_scalar, pop, shadow_horizon, spacing, spec

MF = CEREBELLUM["MF"]


def _gauss_net(values, hold, backend="numpy", saturate=False):
    pops = {"MF": pop(MF, N=12, assemblies={"q": 5, "v": 7}), "other": pop(RS, N=2)}
    inputs = {"mossy": {"kind": "gaussian", "target": "MF", "i_max": 12.0, "saturate": saturate, "variables": {
        "q": {"range": [-170.0, -135.0]},
        "v": {"range": [-1.0, 1.0], "centres": [-1.0, -0.6, -0.3, 0.0, 0.2, 0.5, 1.0], "sigma": 0.25}},
        "schedule": {"kind": "list", "hold_ms": hold, "values": values}}}
    return Network(spec(pops, inputs=inputs), backend=backend)


def _expected_gauss(row):
    cq = np.linspace(-170.0, -135.0, 5)
    cv = np.array([-1.0, -0.6, -0.3, 0.0, 0.2, 0.5, 1.0])
    return np.concatenate((gaussian_currents(row[0], cq, spacing(cq), 12.0),
                           gaussian_currents(row[1], cv, np.full(7, 0.25), 12.0)))


def test_gaussian_list_schedule_currents_and_spikes(rng):
    values = [[-170.0, 0.1], [-150.3, -0.9], [-135.0, 0.55], [-160.0, 1.0]]
    hold, T = 60, 420
    net = _gauss_net(values, hold)
    drive = net.drives["mossy"]
    I = np.zeros((T, 12))
    mon = SpikeMonitor(net)
    for t in range(T):
        record(mon, t, net.step())
        row = values[(t // hold) % len(values)]  # held for hold steps, cycled
        np.testing.assert_allclose(drive.current, _expected_gauss(row), rtol=1e-13, atol=0, err_msg=f"step {t}")
        I[t] = drive.current
    assert mon.spikes("other")[0].size == 0, "drive confined to its target"
    steps, neurons = mon.spikes("MF")
    assert steps.size > 50
    for i in range(12):
        ref, horizon = shadow_horizon(nemo_scalar, MF, _expected_gauss_seq(values, hold, T)[:, i])
        got = steps[neurons == i]
        np.testing.assert_array_equal(got[got < horizon], ref[ref < horizon], err_msg=f"MF {i}")


def test_a_value_beyond_the_outermost_centre_saturates_the_code():
    """Past either end the end neuron gets i_max and the code is that of the end value, so the two
    ends stay distinguishable (they would otherwise both be near silence)."""
    net = _gauss_net([[-170.0, 0.0]], 10, saturate=True)
    drive = net.drives["mossy"]
    drive.set_coding("v", np.array([-0.6, -0.3, 0.0, 0.2, 0.4, 0.6, 0.7]), np.full(7, 0.05))
    currents = {}
    for v in (-1.0, -0.6, 0.7, 1.0):
        drive.set([-200.0, v])
        currents[v] = drive.current.copy()
    np.testing.assert_array_equal(currents[-1.0], currents[-0.6])
    np.testing.assert_array_equal(currents[1.0], currents[0.7])
    assert currents[1.0][11] == 12.0 and currents[-1.0][5] == 12.0 and currents[1.0][0] == 12.0
    assert not np.allclose(currents[1.0][5:], currents[-1.0][5:])


def test_without_saturation_the_code_follows_the_formula_past_its_ends():
    net = _gauss_net([[-170.0, 0.0]], 10)
    drive = net.drives["mossy"]
    drive.set([-200.0, 1.5])
    np.testing.assert_allclose(drive.current, _expected_gauss([-200.0, 1.5]), rtol=1e-13, atol=0)
    assert drive.current[11] < 12.0


def _expected_gauss_seq(values, hold, T):
    return np.array([_expected_gauss(values[(t // hold) % len(values)]) for t in range(T)])


@pytest.mark.parametrize("backend", BACKENDS)
def test_gaussian_list_schedule_spikes_under_run(backend):
    """Same schedule through run() (chunked at schedule changes under numba): reference spikes."""
    values = [[-170.0, 0.1], [-150.3, -0.9], [-135.0, 0.55], [-160.0, 1.0]]
    hold, T = 60, 420
    net = _gauss_net(values, hold, backend)
    mon = SpikeMonitor(net)
    net.run(100, (mon,))
    net.run(T - 100, (mon,))
    steps, neurons = mon.spikes("MF")
    for i in range(12):
        ref, horizon = shadow_horizon(nemo_scalar, MF, _expected_gauss_seq(values, hold, T)[:, i])
        got = steps[neurons == i]
        np.testing.assert_array_equal(got[got < horizon], ref[ref < horizon], err_msg=f"MF {i}")


@pytest.mark.parametrize("backend", BACKENDS)
def test_gaussian_peak_neuron_fires_most(backend):
    """The neuron whose centre is nearest ψ gets i_max·exp(0) and fires most (1 s at ψ = c_2)."""
    net = _gauss_net([[-161.25, 0.2]], 1000, backend)
    mon = SpikeMonitor(net)
    net.run(1000, (mon,))
    _, neurons = mon.spikes("MF")
    counts = np.bincount(neurons, minlength=12)
    assert np.argmax(counts[:5]) == 1 and np.argmax(counts[5:]) == 4
    assert net.drives["mossy"].current[1] == 12.0 and net.drives["mossy"].current[5 + 4] == 12.0


def _olive(threshold=0.3, values=None, hold=10, backend="numpy"):
    pops = {"IO": pop(CEREBELLUM["IO"], N=12, assemblies={"x+": 3, "x-": 3, "y+": 3, "y-": 3})}
    inputs = {"olive": {"kind": "error", "target": "IO", "threshold": threshold, "i_max": 8.0,
                        "dofs": [{"positive": "x+", "negative": "x-"}, {"positive": "y+", "negative": "y-"}],
                        "schedule": {"kind": "list", "hold_ms": hold, "values": values}}}
    return Network(spec(pops, inputs=inputs), backend=backend)


def _olive_expected(e, threshold):
    out = np.zeros(12)
    for j, ej in enumerate(e):
        if ej > threshold:
            out[6 * j: 6 * j + 3] = 8.0
        elif ej < -threshold:
            out[6 * j + 3: 6 * j + 6] = 8.0
    return out


def test_error_drive_threshold():
    thr = 0.3
    values = [[0.5, -0.5], [0.3, -0.3], [0.30001, -0.30001], [-0.31, 0.0], [0.0, 0.29], [-1.0, 1.0], [0.1, -0.1]]
    net = _olive(thr, values, hold=10)
    for t in range(len(values) * 10):
        net.step()
        e = values[t // 10]
        np.testing.assert_array_equal(net.drives["olive"].current, _olive_expected(e, thr), err_msg=f"e = {e}")
    # a direct set() follows the same rule
    net.drives["olive"].set([0.31, -0.31])
    np.testing.assert_array_equal(net.drives["olive"].current, _olive_expected([0.31, -0.31], thr))


@pytest.mark.parametrize("backend", BACKENDS)
def test_error_drive_spikes_only_in_driven_assemblies(backend):
    """IO± fire only while their side of the threshold is exceeded (plus ≤ 2 steps to finish a
    spike already under way), and at the scalar reference's steps."""
    values = [[0.8, 0.0], [0.0, -0.8], [0.1, -0.2], [-0.8, 0.8]]
    hold = 150
    net = _olive(0.3, values, hold, backend)
    mon = SpikeMonitor(net)
    T = hold * len(values)
    net.run(T, (mon,))
    steps, neurons = mon.spikes("IO")
    assert steps.size > 20
    I = np.array([_olive_expected(values[t // hold], 0.3) for t in range(T)])
    for i in range(12):
        ref = nemo_scalar(*CEREBELLUM["IO"], I[:, i])
        np.testing.assert_array_equal(steps[neurons == i], ref, err_msg=f"IO {i}")
        driven = I[:, i] > 0
        for t in steps[neurons == i]:
            assert driven[max(0, t - 2): t + 1].any(), f"IO {i} fired undriven at {t}"
    assert not np.any((steps >= 2 * hold + 3) & (steps < 3 * hold)), "sub-threshold error drives nothing"


@pytest.mark.parametrize("backend", BACKENDS)
def test_tonic_assembly_only(backend):
    pops = {"P": pop(RS, N=6, assemblies={"a": 2, "b": 4})}
    net = Network(spec(pops, inputs={"t": {"kind": "tonic", "target": "P", "assembly": "b", "current": 10.0}}),
                  backend=backend)
    mon = SpikeMonitor(net)
    net.run(500, (mon,))
    steps, neurons = mon.spikes("P")
    ref = nemo_scalar(*RS, np.full(500, 10.0))
    assert set(neurons.tolist()) == {2, 3, 4, 5}
    for i in (2, 3, 4, 5):
        np.testing.assert_array_equal(steps[neurons == i], ref)


def test_random_schedule_in_range_and_held(seed):
    pops = {"MF": pop(MF, N=10, assemblies={"q": 5, "v": 5})}
    inputs = {"m": {"kind": "gaussian", "target": "MF", "i_max": 10.0,
                    "variables": {"q": {"range": [-170.0, -135.0]}, "v": {"range": [-1.0, 1.0]}},
                    "schedule": {"kind": "random", "hold_ms": 25}}}
    cfg = spec(pops, inputs=inputs, seed=seed)
    seen = []
    for _ in range(2):
        net = Network(cfg)
        vals = []
        for t in range(200):
            net.step()
            vals.append(np.array(net.drives["m"].value))
        seen.append(np.array(vals))
    a = seen[0]
    np.testing.assert_array_equal(a, seen[1])
    blocks = a.reshape(8, 25, 2)
    assert np.all(blocks == blocks[:, :1])  # held for 25 steps
    assert len({tuple(b[0]) for b in blocks}) == 8  # redrawn
    assert np.all((a[:, 0] >= -170) & (a[:, 0] <= -135) & (a[:, 1] >= -1) & (a[:, 1] <= 1))


def _noisy_net(sigma, seed, backend="numpy"):
    pops = {"P": pop(RS, N=4, noise_sigma=sigma)}
    return Network(spec(pops, inputs={"t": {"kind": "tonic", "target": "P", "current": 4.0}}, seed=seed),
                   backend=backend)


def _spikes(net, T=600):
    mon = SpikeMonitor(net)
    net.run(T, (mon,))
    return mon.spikes("P")


@pytest.mark.parametrize("backend", BACKENDS)
def test_noise_changes_spikes_and_seed_reproduces(seed, backend):
    quiet = _spikes(_noisy_net(0.0, seed, backend))
    noisy = _spikes(_noisy_net(3.0, seed, backend))
    again = _spikes(_noisy_net(3.0, seed, backend))
    other = _spikes(_noisy_net(3.0, seed + 1, backend))
    assert all(np.array_equal(x, y) for x, y in zip(noisy, again))
    assert not np.array_equal(noisy[0], quiet[0])
    assert not (np.array_equal(noisy[0], other[0]) and np.array_equal(noisy[1], other[1]))
    # per-neuron noise differs between neurons (independent draws)
    st, nr = noisy
    trains = [tuple(st[nr == i]) for i in range(4)]
    assert len(set(trains)) == 4
    ref = nemo_scalar(*RS, np.full(600, 4.0))
    assert all(np.array_equal(quiet[0][quiet[1] == i], ref) for i in range(4))


@pytest.mark.parametrize("backend", BACKENDS)
def test_per_neuron_noise_zero_entries_are_noiseless(seed, backend):
    st, nr = _spikes(_noisy_net([0.0, 4.0, 0.0, 4.0], seed, backend), 800)
    ref = nemo_scalar(*RS, np.full(800, 4.0))
    for i in (0, 2):
        np.testing.assert_array_equal(st[nr == i], ref)
    for i in (1, 3):
        assert not np.array_equal(st[nr == i], ref)


def test_noise_rate_rises_with_sigma():
    """A sub-threshold RS neuron (I = 4) fires more the larger σ of the σ·N(0, 1) current noise."""
    rates = []
    for sigma in (0.0, 2.0, 6.0):
        st, _ = _spikes(_noisy_net(sigma, 123), 2000)
        rates.append(st.size)
    assert rates[0] < rates[1] < rates[2]


def _graded_olive(rest=0.05, gain=0.2, cap=0.3, seed=0):
    pops = {"IO": pop(CEREBELLUM["IO"], N=400, assemblies={"x+": 100, "x-": 100, "y+": 100, "y-": 100})}
    inputs = {"olive": {"kind": "error", "target": "IO", "i_max": 8.0, "graded": {"rest": rest, "gain": gain, "max": cap},
                        "dofs": [{"positive": "x+", "negative": "x-"}, {"positive": "y+", "negative": "y-"}]}}
    return Network(spec(pops, inputs=inputs, seed=seed), backend="numpy")


@pytest.mark.parametrize("e", [(0.0, 0.0), (0.5, -0.5), (2.0, -0.1), (-1.0, float("nan"))])
def test_graded_olive_probabilities(e):
    """Each IO neuron gets i_max or nothing, with the probability clip(rest ± gain·e, 0, max) of
    `GradedOlive`, written out here: over 200 settings of 100 neurons per assembly the share lies
    within 5 binomial standard deviations of it (a NaN error drives neither assembly)."""
    rest, gain, cap, settings = 0.05, 0.2, 0.3, 200
    drive = _graded_olive(rest, gain, cap).drives["olive"]
    share = np.zeros(4)
    for _ in range(settings):
        drive.set(e)
        assert set(np.unique(drive.current)) <= {0.0, 8.0}
        share += (drive.current.reshape(4, 100) == 8.0).mean(axis=1) / settings
    for k, (j, sign) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
        p = 0.0 if np.isnan(e[j]) else min(max(rest + sign * gain * e[j], 0.0), cap)
        sd = np.sqrt(p * (1 - p) / (100 * settings))
        assert abs(share[k] - p) <= 5 * sd + 1e-12, f"assembly {k}: share {share[k]:.4f}, expected {p:.4f}"


def test_graded_olive_is_seeded():
    """The same network seed draws the same olive, another seed another one."""
    runs = []
    for seed in (3, 3, 4):
        drive = _graded_olive(seed=seed).drives["olive"]
        draws = []
        for e in ((0.2, -0.3), (0.0, 0.0), (1.0, 1.0)):
            drive.set(e)
            draws.append(drive.current.copy())
        runs.append(np.concatenate(draws))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])
