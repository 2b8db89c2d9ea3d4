"""STDP exact values (docs/model.md §3–§4), in the manner of NeMo's own STDP test.

Pre and post neurons are forced to fire at chosen steps (weights far too small for any other
spike); after `apply_plasticity()` each synapse must have changed by exactly the rule summed
over its spike pairs, computed independently by `snnref.pair_sum` from the closed-form rule
with Δt = t_post − (t_pre_fire + delay):
antisymmetric  +S_b·exp(−Δt/τ_b) for Δt ≥ 0 (Δt = 0 potentiates), −S_a·exp(−|Δt|/τ_a) for Δt < 0;
symmetric      S·(1 − (Δt/τ1)²)·exp(−|Δt|/τ2).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from neurocb.snn import Network, SpikeMonitor

from snndrive import BACKENDS, edges, gidx, run_forced
from snnref import RS, antisym, mexican_hat, pair_sum, pop, spec

ANTI = {"rule": "antisymmetric", "S_a": 0.03, "S_b": 0.05, "tau_a_ms": 12.0, "tau_b_ms": 7.0}
HAT = {"rule": "symmetric", "S": 0.04, "tau1_ms": 6.0, "tau2_ms": 9.0}


def kernel(rule):
    if rule["rule"] == "antisymmetric":
        return functools.partial(antisym, S_a=rule["S_a"], S_b=rule["S_b"], tau_a=rule["tau_a_ms"], tau_b=rule["tau_b_ms"])
    return functools.partial(mexican_hat, S=rule["S"], tau1=rule["tau1_ms"], tau2=rule["tau2_ms"])


def stdp_net(rule, delay=1, n_pre=1, n_post=1, w_init=0.01, w_max=5.0, **rule_extra):
    proj = {"pre": "pre", "post": "post", "kind": "a2a", "w_init": w_init, "w_max": w_max,
            "delay_ms": delay, "plasticity": "r"}
    return Network(spec({"pre": pop(RS, N=n_pre), "post": pop(RS, N=n_post)},
                        projections={"syn": proj}, plasticity={"r": {**rule, **rule_extra}}))


def drive(net, T, pre_times: dict[int, list[int]], post_times: dict[int, list[int]]):
    """Force pre neuron i at pre_times[i] and post neuron j at post_times[j]; check that the
    forced spikes are the only spikes."""
    force: dict[int, list[int]] = {}
    for pop_name, times in (("pre", pre_times), ("post", post_times)):
        for i, ts in times.items():
            for t in ts:
                force.setdefault(t, []).append(int(gidx(net, pop_name, [i])[0]))
    fired = run_forced(net, T, force)
    got = sorted((t, int(g)) for t, f in enumerate(fired) for g in f)
    assert got == sorted((t, g) for t, gs in force.items() for g in gs), "only forced spikes"


def expected_weights(net, rule, pre_times, post_times, delay, w0, sign=1.0, reward=1.0,
                     bounds=(0.0, 5.0), nearest=False, until=None):
    pre, post = edges(net, "syn")
    k = kernel(rule)
    dw = np.array([pair_sum(k, pre_times.get(int(i), []), post_times.get(int(j), []), delay, nearest, until)
                   for i, j in zip(pre, post)])
    return np.clip(w0 + sign * reward * dw, *bounds), dw


@pytest.mark.parametrize("delay", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("order", ["pre_then_post", "post_then_pre", "pre_arrives_after_post"])
@pytest.mark.parametrize("rule", [ANTI, HAT], ids=["anti", "hat"])
def test_single_pair_exact(delay, order, rule):
    t_pre, t_post = {"pre_then_post": (10, 20), "post_then_pre": (20, 10), "pre_arrives_after_post": (18, 20)}[order]
    if order == "pre_arrives_after_post" and delay <= 2:
        t_pre = 20 - delay + 1  # still fires before the post, arrives one step after it
    net = stdp_net(rule, delay)
    drive(net, 40, {0: [t_pre]}, {0: [t_post]})
    assert net.weights("syn")[0] == 0.01, "accumulated, not applied"
    net.apply_plasticity()
    dt = t_post - (t_pre + delay)
    expected = 0.01 + kernel(rule)(dt)
    assert net.weights("syn")[0] == pytest.approx(max(expected, 0.0), rel=1e-12, abs=1e-15)
    if rule is ANTI:
        assert (expected > 0.01) == (dt >= 0)


def test_antisymmetric_values_by_hand():
    """Hand-computed: S_b = 0.05, τ_b = 7: pre at 10, delay 3, post at 20 → Δt = 7, Δw = 0.05/e;
    post at 10, pre at 20, delay 3 → Δt = −13, Δw = −0.03·e^(−13/12)."""
    net = stdp_net(ANTI, 3, w_init=0.5)
    drive(net, 30, {0: [10]}, {0: [20]})
    net.apply_plasticity()
    assert net.weights("syn")[0] == pytest.approx(0.5 + 0.05 / np.e, rel=1e-12)
    net = stdp_net(ANTI, 3, w_init=0.5)
    drive(net, 30, {0: [20]}, {0: [10]})
    net.apply_plasticity()
    assert net.weights("syn")[0] == pytest.approx(0.5 - 0.03 * np.exp(-13 / 12), rel=1e-12)


@pytest.mark.parametrize("delay", [1, 4])
def test_zero_lag_potentiates(delay):
    """A spike arriving in the step its target fires is causal: Δt = 0 gives +S_b (and the hat's S)."""
    for rule, value in ((ANTI, ANTI["S_b"]), (HAT, HAT["S"])):
        net = stdp_net(rule, delay, w_init=0.5)
        drive(net, 30, {0: [15 - delay]}, {0: [15]})
        net.apply_plasticity()
        assert net.weights("syn")[0] == pytest.approx(0.5 + value, rel=1e-12)


@pytest.mark.parametrize("dt", [-14, -8, -6, -3, 0, 3, 5, 6, 7, 11, 20])
def test_mexican_hat_shape(dt):
    """Symmetric rule at Δt of both signs, |Δt| < τ1 (potentiation), = τ1 (zero), > τ1 (depression)."""
    delay, t_post = 2, 40
    net = stdp_net(HAT, delay, w_init=1.0)
    drive(net, 70, {0: [t_post - dt - delay]}, {0: [t_post]})
    net.apply_plasticity()
    dw = HAT["S"] * (1 - (dt / 6.0) ** 2) * np.exp(-abs(dt) / 9.0)
    assert net.weights("syn")[0] == pytest.approx(1.0 + dw, rel=1e-12, abs=1e-14)
    assert (dw < 0) == (abs(dt) > 6)


def _random_trains(rng, n, T, k, lo=5):
    return {i: sorted(rng.choice(np.arange(lo, T - 15), size=k, replace=False).tolist()) for i in range(n)}


@pytest.mark.parametrize("rule", [ANTI, HAT], ids=["anti", "hat"])
@pytest.mark.parametrize("pairing", ["all", "nearest"])
@pytest.mark.parametrize("delay", [1, 3])
def test_many_pairs_sum(rule, pairing, delay, rng):
    """4 pre × 3 post, ~6 spikes each within 120 ms: every synapse's change is the pair sum
    (all pairs) or the nearest-neighbour sum, to 1e-10."""
    n_pre, n_post, T = 4, 3, 140
    net = stdp_net(rule, delay, n_pre, n_post, w_init=1.0, pairing=pairing)
    pre_t, post_t = _random_trains(rng, n_pre, T, 6), _random_trains(rng, n_post, T, 6)
    drive(net, T, pre_t, post_t)
    net.apply_plasticity()
    exp, dw = expected_weights(net, rule, pre_t, post_t, delay, 1.0, nearest=pairing == "nearest", bounds=(0, 5))
    np.testing.assert_allclose(net.weights("syn"), exp, rtol=0, atol=1e-10)
    assert np.all(np.abs(dw) > 1e-4) or pairing == "nearest"
    if pairing == "nearest":  # differs from all-pairs where it should
        _, dw_all = expected_weights(net, rule, pre_t, post_t, delay, 1.0)
        assert np.max(np.abs(dw_all - dw)) > 1e-3


def test_nearest_by_hand():
    """Pre at 10 and 14 (delay 1), post at 20: nearest pairs only 15→20; all pairs add 11→20."""
    for pairing, expected in (("nearest", 0.05 * np.exp(-5 / 7)), ("all", 0.05 * (np.exp(-5 / 7) + np.exp(-9 / 7)))):
        net = stdp_net(ANTI, 1, w_init=1.0, pairing=pairing)
        drive(net, 30, {0: [10, 14]}, {0: [20]})
        net.apply_plasticity()
        assert net.weights("syn")[0] == pytest.approx(1.0 + expected, rel=1e-12), pairing


def test_accumulate_then_apply_with_reward(rng):
    n_pre, n_post, T = 3, 2, 100
    net = stdp_net(ANTI, 2, n_pre, n_post, w_init=1.0)
    pre_t, post_t = _random_trains(rng, n_pre, T, 5), _random_trains(rng, n_post, T, 5)
    drive(net, T, pre_t, post_t)
    assert np.all(net.weights("syn") == 1.0), "no change before apply"
    net.apply_plasticity(reward=0.5)
    exp, dw = expected_weights(net, ANTI, pre_t, post_t, 2, 1.0, reward=0.5)
    np.testing.assert_allclose(net.weights("syn"), exp, atol=1e-12)
    assert np.max(np.abs(dw)) > 1e-3
    before = net.weights("syn").copy()
    net.apply_plasticity(reward=1.0)
    np.testing.assert_array_equal(net.weights("syn"), before)  # accumulator was cleared
    net.apply_plasticity(reward=0.0)
    np.testing.assert_array_equal(net.weights("syn"), before)


def test_negative_reward_reverses(rng):
    net = stdp_net(ANTI, 1, w_init=1.0)
    drive(net, 40, {0: [10]}, {0: [20]})
    net.apply_plasticity(reward=-2.0)
    assert net.weights("syn")[0] == pytest.approx(1.0 - 2.0 * 0.05 * np.exp(-9 / 7), rel=1e-12)


@pytest.mark.parametrize("case", ["exc_up", "exc_down", "inh_up", "inh_down"])
def test_bounds_and_sign(case):
    """Excitatory weights stay in [0, w_max], inhibitory in [w_max, 0]; potentiation makes an
    inhibitory weight more negative; nothing changes sign."""
    strong = {"rule": "antisymmetric", "S_a": 3.0, "S_b": 3.0, "tau_a_ms": 20.0, "tau_b_ms": 20.0}
    inh = case.startswith("inh")
    w0, wmax = (-1.0, -3.0) if inh else (1.0, 3.0)
    net = stdp_net(strong, 1, w_init=w0, w_max=wmax)
    causal = case.endswith("up")
    # each causal pair adds ≈ 3·e^(−1/20); a few pairs overshoot the bound
    pre = [10, 30, 50] if causal else [12, 32, 52]
    post = [12, 32, 52] if causal else [10, 30, 50]
    drive(net, 70, {0: pre}, {0: post})
    net.apply_plasticity()
    w = net.weights("syn")[0]
    expected = {"exc_up": 3.0, "exc_down": 0.0, "inh_up": -3.0, "inh_down": 0.0}[case]
    assert w == expected
    # one small step moves the right way without reaching a bound
    gentle = {**strong, "S_a": 0.1, "S_b": 0.1}
    net = stdp_net(gentle, 1, w_init=w0, w_max=wmax)
    drive(net, 40, {0: pre[:1]}, {0: post[:1]})
    net.apply_plasticity()
    step = 0.1 * np.exp(-abs(post[0] - (pre[0] + 1)) / 20)
    magnitude = abs(w0) + (step if causal else -step)
    assert net.weights("syn")[0] == pytest.approx(np.sign(w0) * magnitude, rel=1e-12)


def test_excitatory_without_w_max_unbounded_above():
    proj = {"pre": "pre", "post": "post", "kind": "a2a", "w_init": 0.01, "plasticity": "r"}
    net = Network(spec({"pre": pop(RS), "post": pop(RS)}, projections={"syn": proj},
                       plasticity={"r": {**ANTI, "S_b": 2.0}}))
    drive(net, 60, {0: [10, 20, 30]}, {0: [11, 21, 31]})
    net.apply_plasticity()
    assert net.weights("syn")[0] == pytest.approx(0.01 + 2.0 * pair_sum(lambda d: np.exp(-d / 7.0) if d >= 0 else
                                                                        -0.015 * np.exp(d / 12.0), [10, 20, 30], [11, 21, 31], 1), rel=1e-12)


@pytest.mark.parametrize("every", [1, 7, 25])
def test_apply_every_ms_schedule(every, rng):
    """With apply_every_ms = k the weights change only after steps t with (t + 1) % k == 0, each
    time by the pairs completed so far (clipping applied at each application)."""
    n_pre, n_post, T, delay = 2, 2, 120, 2
    net = stdp_net(ANTI, delay, n_pre, n_post, w_init=1.0, w_max=5.0, apply_every_ms=every)
    pre_t, post_t = _random_trains(rng, n_pre, T, 6), _random_trains(rng, n_post, T, 6)
    force: dict[int, list[int]] = {}
    for name, times in (("pre", pre_t), ("post", post_t)):
        for i, ts in times.items():
            for t in ts:
                force.setdefault(t, []).append(int(gidx(net, name, [i])[0]))
    w_prev = net.weights("syn").copy()
    applied = 0
    for t in range(T):
        net.step(force=np.array(force.get(t, []), dtype=np.int64))
        w = net.weights("syn").copy()
        if (t + 1) % every == 0:
            exp, _ = expected_weights(net, ANTI, pre_t, post_t, delay, 1.0, until=t)
            np.testing.assert_allclose(w, exp, atol=1e-12, err_msg=f"after step {t}")
            applied += not np.array_equal(w, w_prev)
        else:
            np.testing.assert_array_equal(w, w_prev, err_msg=f"changed off schedule at step {t}")
        w_prev = w
    assert applied >= 3


def test_two_plastic_projections_from_one_pre():
    """Two plastic projections from one pre population, different delays and rules, onto two
    posts: each follows its own delay and rule; apply_plasticity(projections=...) is selective."""
    pops = {"pre": pop(RS, N=2), "p1": pop(RS, N=2), "p2": pop(RS)}
    projs = {"a": {"pre": "pre", "post": "p1", "kind": "a2a", "w_init": 1.0, "w_max": 5.0, "delay_ms": 2, "plasticity": "anti"},
             "b": {"pre": "pre", "post": "p2", "kind": "a2a", "w_init": 1.0, "w_max": 5.0, "delay_ms": 5, "plasticity": "hat"}}
    net = Network(spec(pops, projections=projs, plasticity={"anti": ANTI, "hat": HAT}))
    pre_t = {0: [10, 40], 1: [25]}
    post_t = {"p1": {0: [15, 44], 1: [20]}, "p2": {0: [18, 30, 47]}}
    force: dict[int, list[int]] = {}
    for name, times in (("pre", pre_t), ("p1", post_t["p1"]), ("p2", post_t["p2"])):
        for i, ts in times.items():
            for t in ts:
                force.setdefault(t, []).append(int(gidx(net, name, [i])[0]))
    run_forced(net, 70, force)
    net.apply_plasticity(projections=["b"])
    assert np.all(net.weights("a") == 1.0)
    for name, rule, delay, post in (("b", HAT, 5, "p2"), ("a", ANTI, 2, "p1")):
        if name == "a":
            net.apply_plasticity(projections=["a"])
        pre, postl = edges(net, name)
        exp = [1.0 + pair_sum(kernel(rule), pre_t.get(int(i), []), post_t[post].get(int(j), []), delay)
               for i, j in zip(pre, postl)]
        np.testing.assert_allclose(net.weights(name), exp, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("rule, pairing, delay", [(ANTI, "all", 1), (ANTI, "nearest", 3), (HAT, "all", 2), (HAT, "nearest", 4)])
def test_stdp_under_run_matches_pair_sum_of_observed_spikes(backend, rule, pairing, delay):
    """Spikes produced by tonic drives (not forced) through run(), on each backend: after apply,
    every synapse changed by the pair sum over the spikes the SpikeMonitor saw (weights too
    small to change any spike), inhibitory sign included."""
    pops = {"pre": pop(RS, N=3, assemblies={"p0": 1, "p1": 1, "p2": 1}),
            "post": pop(RS, N=2, assemblies={"q0": 1, "q1": 1})}
    inputs = {f"i{a}": {"kind": "tonic", "target": p, "assembly": a, "current": I}
              for p, a, I in (("pre", "p0", 14.0), ("pre", "p1", 11.0), ("pre", "p2", 20.0),
                              ("post", "q0", 9.0), ("post", "q1", 6.0))}
    projs = {"syn": {"pre": "pre", "post": "post", "kind": "a2a", "w_init": -0.001, "w_max": -50.0,
                     "delay_ms": delay, "plasticity": "r"}}
    net = Network(spec(pops, projections=projs, plasticity={"r": {**rule, "pairing": pairing}}, inputs=inputs),
                  backend=backend)
    mon = SpikeMonitor(net)
    T = 400
    net.run(150, (mon,))
    net.run(T - 150, (mon,))
    trains = {}
    for name in ("pre", "post"):
        steps, neurons = mon.spikes(name)
        trains[name] = {i: steps[neurons == i].tolist() for i in range(net.pops[name].N)}
    assert all(len(v) > 5 for v in trains["pre"].values())
    net.apply_plasticity()
    pre, post = edges(net, "syn")
    k = kernel(rule)
    dw = np.array([pair_sum(k, trains["pre"][int(i)], trains["post"][int(j)], delay, pairing == "nearest", until=T - 1)
                   for i, j in zip(pre, post)])
    exp = np.clip(-0.001 - dw, -50.0, 0.0)
    np.testing.assert_allclose(net.weights("syn"), exp, rtol=0, atol=1e-12)
    assert np.max(np.abs(dw)) > 1e-3
