"""The cerebellum learns a fixed, known mapping with no robot (issue 5): the decoded prediction
error falls over trials, and the correction has the right sign for both directions of both DOF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.models.cerebellum import Cerebellum

TUNED = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum_tuned.yaml"


def _cerebellum(rng, states=4):
    cfg = load_config(TUNED)
    cb = Cerebellum(cfg, 33, dcn_max_hz=100.0, v_max=2.0, smoothing_cycles=4)
    q = np.column_stack((rng.uniform(-2.9, -2.4, states), rng.uniform(-1.0, -0.1, states)))
    angle = rng.uniform(0, 2 * np.pi, states)
    v = np.column_stack((np.cos(angle), np.sin(angle)))
    cb.fit_mossy(q, v, rng)
    return cb, q, v


def _trial(cb, q, v, target, cycles=8):
    """One pass over the states, teaching with e = target − ṽ; mean prediction and |error|."""
    preds, errors = [], []
    for k in range(len(q)):
        pred = cb.step({"q": q[k], "v_star": v[k]}, None)
        for _ in range(cycles):
            error = target[k] - pred
            pred = cb.step({"q": q[k], "v_star": v[k]}, error)
            preds.append(pred)
            errors.append(np.abs(error).mean())
    return np.mean(preds, axis=0), float(np.mean(errors))


@pytest.mark.parametrize("signs", [(1, 1), (1, -1), (-1, 1), (-1, -1)])
def test_correction_has_the_errors_sign_on_both_dofs(signs):
    rng = np.random.default_rng([3 + signs[0], 3 + signs[1]])
    cb, q, v = _cerebellum(rng)
    target = np.tile(0.6 * np.array(signs, float), (len(q), 1))
    first, _ = _trial(cb, q, v, target)
    for _ in range(4):
        last, _ = _trial(cb, q, v, target)
    for j in range(2):
        assert np.sign(last[j]) == signs[j], (signs, last)
        assert abs(last[j]) > 0.2 and signs[j] * (last[j] - first[j]) > 0.1, (signs, first, last)


def test_prediction_error_falls_on_a_state_dependent_mapping():
    """v = 0.8·R(23°)·v*: each state's prediction must be learnt separately."""
    rng = np.random.default_rng(7)
    cb, q, v = _cerebellum(rng, states=6)
    c, s = np.cos(0.4), np.sin(0.4)
    target = 0.8 * v @ np.array([[c, -s], [s, c]]).T
    errors = [_trial(cb, q, v, target, cycles=10)[1] for _ in range(10)]
    assert np.mean(errors[-3:]) < 0.85 * np.mean(errors[:2]), errors


def test_inputs_hold_between_cycles_and_zero_error_leaves_io_silent():
    """The network file's standalone schedules must not drive MF or IO under the model."""
    rng = np.random.default_rng(11)
    cb, q, v = _cerebellum(rng)
    for _ in range(20):
        cb.step({"q": q[0], "v_star": v[0]}, np.zeros(2))
        assert cb.rates_hz("IO").sum() == 0
    np.testing.assert_array_equal(cb.mossy.value, np.concatenate((q[0], v[0])))


def test_a_wiring_that_breaks_the_sign_chain_is_refused():
    cfg = load_config(TUNED, ['populations.DCN.assemblies={"x+": 3, "x-": 3, "y-": 3, "y+": 3}'])
    with pytest.raises(ValueError, match="PC_DCN"):
        Cerebellum(cfg, 33, dcn_max_hz=100.0, v_max=2.0)


EFFERENCE = TUNED.parent / "cerebellum_efference.yaml"


def test_mossy_fibres_carry_the_signals_their_config_names():
    """The efference-copy layout encodes q and v̂ (not v*), evenly over v̂'s range; a control law that
    does not provide v̂ is told which signal is missing."""
    cfg = load_config(EFFERENCE)
    cb = Cerebellum(cfg, 33, dcn_max_hz=100.0, v_max=1.2)
    assert cb.signals == {"q", "v_hat"}
    cb.step({"q": np.array([-2.6, -0.6]), "v_star": np.array([1.0, 0.0]), "v_hat": np.array([0.3, -0.7])}, None)
    np.testing.assert_array_equal(cb.mossy.value, [-2.6, -0.6, 0.3, -0.7])
    lo, hi = cfg.inputs["mossy"].variables["v_hat_x"].range
    assert (lo, hi) == (-2.5, 2.5)
    np.testing.assert_allclose(cb.mossy.centres[2], np.linspace(lo, hi, 10))
    with pytest.raises(ValueError, match="v_hat"):
        cb.step({"q": np.zeros(2), "v_star": np.zeros(2)}, None)


def test_an_unknown_mossy_signal_is_refused():
    cfg = load_config(EFFERENCE, ["populations.MF.assemblies={q1: 10, q2: 10, v_hat_x: 10, speed: 10}",
                                  "inputs.mossy.variables={q1: {range: [-1, 1]}, q2: {range: [-1, 1]}, "
                                  "v_hat_x: {range: [-1, 1]}, speed: {range: [0, 1]}}"])
    with pytest.raises(ValueError, match="speed"):
        Cerebellum(cfg, 33, dcn_max_hz=100.0, v_max=1.2)


def test_an_eligibility_trace_credits_the_pairings_of_d_cycles_ago():
    """With eligibility d, each cycle's weight change is the present cycle's reward times the
    pairings accumulated d cycles earlier: replayed by hand on a d = 0 twin fed the same inputs."""
    rng = np.random.default_rng(5)
    d = 2
    delayed, twin = (Cerebellum(load_config(TUNED), 33, dcn_max_hz=100.0, v_max=1.2, eligibility_cycles=e)
                     for e in (d, 0))
    q = np.array([-2.6, -0.5])
    states = q[None] + rng.normal(0, 0.1, (20, 2))
    for cb in (delayed, twin):
        cb.fit_mossy(states, np.tile([1.0, 0.0], (20, 1)), np.random.default_rng(0))
    history = []
    for t in range(6):
        w = delayed.net.weights("GC_PC").copy()
        signals = {"q": q, "v_star": np.array([np.cos(t), np.sin(t)])}
        error = np.array([0.5, -0.5]) if t % 2 else np.array([-0.5, 0.5])
        twin.mossy.set(twin.encode(signals))
        twin.olive.set(error)
        twin.counter.reset()
        twin.net.run(33, (twin.counter,))
        acc = twin.net.plasticity_accumulator("GC_PC").copy()
        history.append(acc)
        twin.net.apply_plasticity(0.0)
        delayed.step(signals, error)
        cum = np.concatenate(([0], np.cumsum(twin.counter.counts)))
        lo, hi, olo, ohi = delayed._partner["PC"].T
        reward = (cum[hi] - cum[lo] > 0).astype(float) - (cum[ohi] - cum[olo] > 0).astype(float)
        if t >= d:
            stdp = next(p.stdp for p in twin.net._plastic if p.name == "GC_PC")
            w = np.clip(w + stdp.sign * reward[stdp.post] * history[t - d], *stdp.bounds)
        np.testing.assert_array_equal(delayed.net.weights("GC_PC"), w)
        twin.net.w[:] = delayed.net.w
    assert any(np.any(h) for h in history[: -d]) and np.any(w != load_config(TUNED).projections["GC_PC"].w_init)


def test_pc_dcn_pairs_are_each_pc_assembly_and_the_dcn_assembly_it_inhibits():
    """Summed by assembly name through the wiring (PC x+ → DCN x−, ...), and a DCN that mirrors its
    PC partner's counts gives a correlation of +1 for every pair."""
    cb = Cerebellum(load_config(EFFERENCE), 33, dcn_max_hz=100.0, v_max=1.2)
    pc, dcn = cb.net.pops["PC"], cb.net.pops["DCN"]
    partner = {"x+": "x-", "x-": "x+", "y+": "y-", "y-": "y+"}
    rng = np.random.default_rng(0)
    for _ in range(6):
        cb.counter.counts[:] = rng.integers(0, 6, cb.counter.counts.size)
        for name, other in partner.items():
            cb.counter.counts[dcn.assemblies[other]] = cb.counter.counts[pc.assemblies[name]]
        pairs = cb._partner_counts()
        for k, name in enumerate(partner):
            assert pairs[0, k] == cb.counter.counts[pc.assemblies[name]].sum()
            assert pairs[1, k] == cb.counter.counts[dcn.assemblies[partner[name]]].sum()
        cb.activity.pairs.append(pairs)
    corr = cb.pc_dcn_correlation()
    assert corr["mean"] == pytest.approx(1.0) and all(v == pytest.approx(1.0) for v in corr["pairs"].values())


def test_activity_tallies_add_up_to_the_whole_runs():
    """Two cycles tallied apart and added equal the same two cycles tallied together: rates and
    the PC–DCN correlation of a test do not depend on how its reaches were split."""
    from neurocb.models.cerebellum import Activity

    rng = np.random.default_rng(1)
    cycles = [(rng.integers(0, 5, 30), rng.integers(0, 9, (2, 4))) for _ in range(7)]

    def tally(part):
        a = Activity(np.zeros(30, dtype=np.int64))
        for counts, pairs in part:
            a.counts += counts
            a.steps += 33
            a.pairs.append(pairs)
        return a

    whole, split = tally(cycles), tally(cycles[:3]) + tally(cycles[3:])
    assert np.array_equal(whole.counts, split.counts) and whole.steps == split.steps
    assert whole.pc_dcn_correlation() == split.pc_dcn_correlation()
