"""The climbing-fibre rule (`models.climbing`) against hand-computed changes and its sign chain.

A tiny cerebellum is run through `Cerebellum.step`: granule cells driven by known tonic currents,
the olive by a known error. The weight change each cycle is then computed here from the spike
counts the network produced and the rule's formula written out again (Δw_ij = ltp·n_i −
ltd·c_j·Σ_k κ(kT)·n_i(t−k), c_j the share of the cells of PC j's teaching olive assembly that fired, κ(s) = (s/s_peak)·e^(1 − s/s_peak)), and compared with what the model
did. The sign chain is checked end to end: a positive x error depresses only the parallel fibres
of PC x−, and a PC x− that fires less raises the prediction ṽ_x.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from neurocb.config.schema import ClimbingFibreRule, NetworkConfig
from neurocb.models.cerebellum import Cerebellum
from neurocb.models.climbing import kernel

WINDOW = 33
RS = dict(a=0.02, b=0.2, c=-65.0, d=8.0)
IO = dict(a=0.02, b=0.25, c=-65.0, d=6.0)
DCN = dict(a=0.45, b=0.08, c=-56.0, d=17.0)
FOUR = {"x+": 3, "x-": 3, "y+": 3, "y-": 3}
CROSSED = {"x-": 3, "x+": 3, "y-": 3, "y+": 3}
TEACHER = {"x+": "x-", "x-": "x+", "y+": "y-", "y-": "y+"}
"""The olive assembly that teaches each PC assembly, by the sign chain in the module docstring."""
RULE = {"rule": "climbing", "ltp": 0.001, "ltd": 0.01, "kernel_peak_ms": 99.0, "kernel_cycles": 6}


def tiny(*, rule: dict | None = None, w_pf: float = 0.5, dcn_bias: float = 0.0, pc_bias: float = 0.0) -> NetworkConfig:
    """12 GC (6 driven hard, 6 weakly), a2a onto 12 PC; 12 IO on the error; 12 DCN inhibited one
    to one (crossed) by the PC."""
    populations = {
        "MF": {**RS, "N": 4, "assemblies": {"q1": 2, "q2": 2}},
        "GC": {**RS, "N": 12, "assemblies": {"hard": 6, "weak": 6}},
        "PC": {**RS, "N": 12, "assemblies": FOUR},
        "IO": {**IO, "N": 12, "assemblies": FOUR},
        "DCN": {**DCN, "N": 12, "assemblies": CROSSED},
    }
    inputs = {
        "mossy": {"kind": "gaussian", "target": "MF", "i_max": 10.0,
                  "variables": {"q1": {"range": [0, 1]}, "q2": {"range": [0, 1]}}},
        "olive": {"kind": "error", "target": "IO", "threshold": 0.1, "i_max": 20.0,
                  "dofs": [{"positive": "x+", "negative": "x-"}, {"positive": "y+", "negative": "y-"}]},
        "gc_hard": {"kind": "tonic", "target": "GC", "assembly": "hard", "current": 20.0},
        "gc_weak": {"kind": "tonic", "target": "GC", "assembly": "weak", "current": 6.0},
        "dcn_bias": {"kind": "tonic", "target": "DCN", "current": dcn_bias},
        "pc_bias": {"kind": "tonic", "target": "PC", "current": pc_bias},
    }
    projections = {"IO_PC": {"pre": "IO", "post": "PC", "kind": "o2o", "w_init": 43.0},
                   "PC_DCN": {"pre": "PC", "post": "DCN", "kind": "o2o", "w_init": -30.0, "tau_syn_ms": 10},
                   "GC_PC": {"pre": "GC", "post": "PC", "kind": "a2a", "w_init": w_pf, "w_max": 4.0,
                             "plasticity": "pf"}}
    return NetworkConfig.model_validate({"name": "tiny", "populations": populations, "projections": projections,
                                         "inputs": inputs, "plasticity": {"pf": rule or RULE}})


def test_kernel_is_the_alpha_function_peaking_at_its_lag():
    rule = ClimbingFibreRule.model_validate(RULE)
    k = kernel(rule, WINDOW)
    assert k[0] == 0.0 and len(k) == 7
    assert k[3] == pytest.approx(1.0)                       # 3 × 33 ms = the 99 ms peak
    assert k[1] == pytest.approx((1 / 3) * math.exp(2 / 3)) and np.argmax(k) == 3


@pytest.mark.parametrize("follows", [False, True])
def test_weight_change_is_the_hand_computed_pairing_of_each_cycle(follows):
    """With `ltp_follows_history` the potentiation of cycle t is scaled by the share of Σκ the
    history recorded so far covers: 0 at the first cycle, κ(T)/Σκ at the second, … 1 from the
    kernel's length on."""
    cb = Cerebellum(tiny(rule={**RULE, "ltp_follows_history": follows}), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
    net = cb.net
    gc, pc, io = net.pops["GC"], net.pops["PC"], net.pops["IO"]
    view = net.projections["GC_PC"]
    pre, post = view.pre_local, view.post_local
    kappa = [(k * WINDOW / 99.0) * math.exp(1 - k * WINDOW / 99.0) for k in range(7)]
    history: list[np.ndarray] = []
    # 10 cycles against a kernel of 7 (K = 6): the oldest cycles fall out of the trace, with errors late
    errors = [None, None, np.array([0.5, 0.0]), np.array([0.5, -0.5]), None, np.array([0.5, 0.0]),
              None, np.array([0.0, 0.5]), np.array([0.5, 0.0]), np.array([-0.5, 0.5])]
    depressed_somewhere = False
    for e in errors:
        w_before = net.weights("GC_PC").copy()
        cb.step({"q": np.array([0.5, 0.5])}, e)
        counts = cb.counter.counts
        history.insert(0, counts[gc.slice].astype(float))
        trace = sum(kappa[k] * n for k, n in enumerate(history[:7]))
        cf = np.zeros(pc.N)
        for name, sl in pc.assemblies.items():
            teach = io.assemblies[TEACHER[name]]
            cf[sl.start - pc.start:sl.stop - pc.start] = (counts[teach] > 0).sum() / (teach.stop - teach.start)
        cover = sum(kappa[:len(history[:7])]) / sum(kappa) if follows else 1.0
        expected = np.clip(w_before + 0.001 * cover * history[0][pre] - 0.01 * cf[post] * trace[pre], 0.0, 4.0)
        np.testing.assert_allclose(net.weights("GC_PC"), expected, rtol=0, atol=1e-12)
        depressed_somewhere |= bool((expected < w_before).any())
    assert history[0].sum() > 0 and depressed_somewhere, "the case must exercise both LTP and LTD"
    assert len(history) > 7, "the case must run past the kernel's reach"


@pytest.mark.parametrize("follows", [False, True])
def test_at_the_balance_rate_the_rule_holds_from_a_reach_s_first_cycle_only_if_ltp_follows_history(follows):
    """A parallel fibre firing once a cycle, its Purkinje cell's climbing-fibre signal at the
    balance c* = ltp / (ltd·Σκ): then LTD at cycle t is ltp·f(t), f the share of Σκ the history
    covers. Potentiation scaled by f cancels it from the first cycle; unscaled, the fibre gains
    ltp·(1 − f(t)) in each of the first K cycles of every reach, ltp·Σ_t (1 − f(t)) in all."""
    from neurocb.models.climbing import ClimbingFibre

    rule = ClimbingFibreRule.model_validate({**RULE, "ltp_follows_history": follows})
    cf = ClimbingFibre(rule, np.array([0]), np.array([0]), 1, WINDOW, w_max=None)
    balance = rule.ltp / (rule.ltd * cf.kernel.sum())
    w = np.array([1.0])
    gains = []
    for _ in range(3 * len(cf.kernel)):
        before = w.copy()
        cf.observe(np.array([1.0]))
        cf.apply(w, np.array([balance]))
        gains.append(float(w[0] - before[0]))
    f = np.cumsum(cf.kernel) / cf.kernel.sum()
    expected = np.zeros(len(gains)) if follows else rule.ltp * (1 - np.concatenate((f, np.ones(len(gains) - len(f)))))
    np.testing.assert_allclose(gains, expected, atol=1e-15)
    assert follows or sum(gains) == pytest.approx(rule.ltp * (1 - f).sum())


def test_a_positive_x_error_depresses_pc_x_minus_only():
    """IO x+ fires for e_x > 0 and teaches PC x− (the cell that inhibits DCN x+); no other PC is
    depressed, so the others only gain their fixed potentiation."""
    cb = Cerebellum(tiny(), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
    pc = cb.net.pops["PC"]
    post = cb.net.projections["GC_PC"].post_local
    w0 = cb.net.weights("GC_PC").copy()
    for _ in range(8):
        cb.step({"q": np.array([0.5, 0.5])}, np.array([1.0, 0.0]))
    dw = cb.net.weights("GC_PC") - w0
    for name, sl in pc.assemblies.items():
        mine = (post >= sl.start - pc.start) & (post < sl.stop - pc.start)
        if name == "x-":
            assert dw[mine].mean() < 0, "PC x- is taught by IO x+ and must be depressed"
        else:
            assert (dw[mine] >= 0).all(), f"PC {name} has no active teacher and must not be depressed"


def test_a_pc_x_minus_that_fires_less_raises_the_prediction_of_x():
    """The other half of the chain: PC x− → DCN x+ (crossed), so lowering PC x−'s parallel
    fibres disinhibits DCN x+ and ṽ_x = DCN x+ − DCN x− rises."""
    def prediction(scale_x_minus: float) -> float:
        cb = Cerebellum(tiny(w_pf=4.0, dcn_bias=20.0, pc_bias=3.0), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
        pc = cb.net.pops["PC"]
        post = cb.net.projections["GC_PC"].post_local
        sl = pc.assemblies["x-"]
        cb.net.weights("GC_PC")[(post >= sl.start - pc.start) & (post < sl.stop - pc.start)] *= scale_x_minus
        out = [cb.step({"q": np.array([0.5, 0.5])}, None, learn=False) for _ in range(12)]
        return float(np.mean([v[0] for v in out[2:]]))

    assert prediction(0.0) > prediction(1.0) + 0.05


def test_frozen_and_reset_leave_the_rule_idle_and_forgetful():
    cb = Cerebellum(tiny(), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
    w0 = cb.net.weights("GC_PC").copy()
    for _ in range(3):
        cb.step({"q": np.array([0.5, 0.5])}, np.array([1.0, 0.0]), learn=False)
    np.testing.assert_array_equal(cb.net.weights("GC_PC"), w0)
    cb.reset_state()
    assert not cb.climbing["GC_PC"].history


def test_the_rule_teaches_gc_pc_even_where_it_is_listed_as_gated():
    """The shipped experiments list GC_PC among the gated projections, with an eligibility trace:
    under the climbing rule it is taught by the rule alone, and the other gated ones as before."""
    a = Cerebellum(tiny(), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=("GC_PC",), eligibility_cycles=3)
    b = Cerebellum(tiny(), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
    assert a.gated == [] and list(a.climbing) == ["GC_PC"]
    for e in (None, np.array([1.0, 0.0]), np.array([0.5, -0.5]), None):
        a.step({"q": np.array([0.5, 0.5])}, e)
        b.step({"q": np.array([0.5, 0.5])}, e)
    np.testing.assert_array_equal(a.net.weights("GC_PC"), b.net.weights("GC_PC"))


def test_the_rule_refuses_a_schedule_and_other_projections():
    with pytest.raises(ValueError, match="apply_every_ms must be unset"):
        ClimbingFibreRule.model_validate({**RULE, "apply_every_ms": 10})
    cfg = tiny().model_dump()
    cfg["projections"]["GC_PC"]["pre"] = "MF"
    cfg["projections"]["GC_PC"].pop("per_pre_assembly", None)
    with pytest.raises(ValueError, match="teaches parallel fibres"):
        Cerebellum(NetworkConfig.model_validate(cfg), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
    inhibitory = tiny().model_dump()
    inhibitory["projections"]["GC_PC"].update(w_init=-0.5, w_max=-4.0)
    with pytest.raises(ValueError, match="excitatory parallel fibres"):
        Cerebellum(NetworkConfig.model_validate(inhibitory), WINDOW, dcn_max_hz=100.0, v_max=1.0, gated=())
    with pytest.raises(ValueError):
        ClimbingFibreRule.model_validate({**RULE, "pairing": "nearest"})
