"""Each objective term of docs/model.md §8 on synthetic spike counts whose value is worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from neurocb.optimise.objectives import (e_pred, f1_mf, f2_gc, f3_pc, f4_dcn, gaussian_mle, improvement_score,
                                         label, xnor)


def test_gaussian_mle_is_the_count_weighted_mean_and_sd():
    assert gaussian_mle([0, 2, 0, 2]) == (2.0, 1.0)
    mean, sd = gaussian_mle([1, 0, 0, 0, 3])
    assert mean == 3.0 and sd == pytest.approx(math.sqrt((1 * 9 + 3 * 1) / 4))
    assert all(math.isnan(x) for x in gaussian_mle([0, 0, 0]))


def test_f1_rate_and_gaussian_centre_terms():
    # One assembly of 5 MF, 500 ms windows: 10 spikes = 20 Hz.
    counts = np.array([[0, 10, 20, 10, 0],      # peak 40 Hz, G_mean 2, nearest 2 → 0
                       [0, 0, 0, 5, 15]])       # peak 30 Hz, G_mean (15 + 60)/20 = 3.75, nearest 4 → 0.25
    obj = f1_mf(counts, {"q1": slice(0, 5)}, np.array([[2], [4]]), 500, desired_max_hz=35)
    assert obj.terms == pytest.approx({"O1_1": 5.0, "O1_2": 0.125})
    assert obj.loss == pytest.approx(0.5 * 5 + 0.5 * 0.125)
    assert obj.stats["MF_max_hz"] == 40.0


def test_f1_over_two_assemblies_and_a_silent_one_scoring_its_size():
    counts = np.array([[0, 4, 0, 0, 0, 0]])     # assembly a: 3 neurons, peak 8 Hz at index 1; b silent
    obj = f1_mf(counts, {"a": slice(0, 3), "b": slice(3, 6)}, np.array([[0, 1]]), 500, desired_max_hz=10,
                weights=(1.0, 0.0))
    assert obj.terms["O1_1"] == pytest.approx(((10 - 8) + 10) / 2)
    assert obj.terms["O1_2"] == pytest.approx((1 + 3) / 2)
    assert obj.loss == pytest.approx(6.0)


def _gc_raster():
    """5 inputs, 10 GC, 1 s windows (count = Hz), desired 30 Hz → active above 9.9 Hz.

    Exactly 3 GC active per input (plus subthreshold spikes); the most active GC per input are
    0, 0, 1, 2, 2: neurons 0 and 2 repeated once each.
    """
    gc = np.zeros((5, 10))
    rows = {0: (0, 3, 4), 1: (0, 5, 6), 2: (1, 7, 8), 3: (2, 3, 9), 4: (2, 6, 8)}
    for n, (win, a, b) in rows.items():
        gc[n, [win, a, b]] = [30, 20, 15]
        gc[n, 1 if win != 1 else 0] += 5
    gc[4, 2] = 40
    ggc = np.tile([100.0, 50.0], (5, 1))
    return gc, ggc


def test_f2_hand_computed_sparsity_and_uniqueness():
    gc, ggc = _gc_raster()
    obj = f2_gc(gc, ggc, 1000, gc_desired_hz=30, ggc_desired_hz=90, phi=1000)
    assert obj.terms["O2_1"] == pytest.approx(10 / 5)          # only input 4 peaks at 40 Hz
    assert obj.terms["O2_2"] == pytest.approx(10.0)            # |100 − 90| every input
    assert obj.terms["O2_3"] == pytest.approx(1.0)             # λ = 3 → Λ = 2 → |Λ − 1| = 1
    assert obj.terms["O2_4"] == pytest.approx(0.3 * 1 + 0.7 * (1 + 0 + 1) / 3)
    assert obj.stats["GC_active_mean"] == 3.0 and obj.stats["GC_active_sd"] == 0.0
    assert obj.loss == pytest.approx(0.1 * 2 + 0.1 * 10 + 0.2 * 1 + 0.6 * (0.3 + 0.7 * 2 / 3))


def test_f2_silent_granule_layer_scores_phi_and_no_repetitions():
    gc = np.zeros((3, 10))
    gc[:, 4] = 5.0                                             # fires, but below 0.33 · 30 Hz
    obj = f2_gc(gc, np.zeros((3, 2)), 1000, gc_desired_hz=30, ggc_desired_hz=90, phi=1000)
    assert obj.terms["O2_3"] == pytest.approx(999.0)
    assert obj.terms["O2_4"] == pytest.approx(0.3 * 2 + 0.7 * 2)   # neuron 4 wins all 3 inputs
    quiet = f2_gc(np.zeros((3, 10)), np.zeros((3, 2)), 1000, 30, 90, phi=1000)
    assert quiet.terms["O2_4"] == 0.0 and quiet.terms["O2_1"] == 30.0


def test_f2_one_active_gc_per_input_and_all_unique():
    gc = np.eye(4) * 50
    obj = f2_gc(gc, np.zeros((4, 1)), 1000, 50, 10, phi=100)
    assert obj.terms["O2_3"] == pytest.approx(1.0)             # λ = 1 → Λ = 0 → |0 − 1| = 1
    assert obj.terms["O2_4"] == 0.0 and obj.terms["O2_1"] == 0.0


GROUPS = [(slice(0, 3), slice(3, 6)), (slice(6, 9), slice(9, 12))]


def test_f3_simple_complex_rates_and_xnor_alternation():
    ss = np.full((2, 12), 60.0)
    cs = np.full((2, 12), 20.0)
    driven = np.zeros((2, 12), bool)
    cs[0, 0:3] = cs[0, 9:12] = 150.0                            # input 0: x+ and y− driven and active
    driven[0, 0:3] = driven[0, 9:12] = True
    cs[1, 0:6] = 150.0                                          # input 1: x+ driven, but x− active too
    driven[1, 0:3] = True
    obj = f3_pc(ss, cs, driven, GROUPS, 1000, ss_desired_hz=70, cs_desired_hz=160, threshold_hz=70)
    assert obj.terms["O3_1"] == pytest.approx(10.0)
    assert obj.terms["O3_2"] == pytest.approx(10.0)
    assert obj.terms["O3_3"] == pytest.approx((0 + 0 + 1 + 1) / 4)   # input 1: x both on, y both off
    assert obj.loss == pytest.approx(0.2 * 10 + 0.2 * 10 + 0.6 * 0.5)


def test_xnor_truth_table():
    assert xnor([0, 0, 1, 1], [0, 1, 0, 1]).tolist() == [1, 0, 0, 1]


def test_improvement_score_loses_033_per_fall():
    assert improvement_score([4, 3, 2, 1]) == pytest.approx(0.01)
    assert improvement_score([1, 2, 3, 4]) == 1.0
    assert improvement_score([3, 2, 2, 1]) == pytest.approx(1 - 2 * 0.33)
    assert improvement_score([4, 3, 2, 1, 0], decrement=0.33) == 0.0


def test_e_pred_is_the_angle_between_prediction_and_velocity():
    got = e_pred([[1, 0], [1, 0], [0, 2], [1, 1], [0, 0]], [[3, 0], [-1, 0], [1, 0], [1, 0], [1, 0]])
    assert got[:4] == pytest.approx([0, math.pi, math.pi / 2, math.pi / 4])
    assert math.isnan(got[4])


def test_f4_terms_on_recorded_reaches():
    e = [np.array([0.4, 0.6]), np.array([0.3, 0.3]), np.array([0.2, np.nan]), np.array([0.4, 0.4])]
    times = [2.0, 1.5, 1.6, 1.2]
    dcn = np.zeros((1, 12))
    dcn[0, 0:3] = 40.0                                         # DCN x+ above the DCN mean, x− not
    dcn[0, 6:12] = 10.0                                        # y+ and y− equal: both below the mean
    pc = np.zeros((1, 12))
    pc[0, 0:3] = 100.0                                         # PC x+ active: it inhibits DCN x− (crossed)
    obj = f4_dcn(e, times, dcn, pc, GROUPS, GROUPS, 1000, desired_max_hz=30, pc_threshold_hz=70)
    assert obj.terms["O4_1"] == pytest.approx(np.mean([0.4, 0.6, 0.3, 0.3, 0.2, 0.4, 0.4]))
    assert obj.terms["O4_2"] == pytest.approx(1 - 2 * 0.33)    # means 0.5, 0.3, 0.2, 0.4: two falls
    assert obj.terms["O4_3"] == pytest.approx(1 - 2 * 0.33)    # 2.0 → 1.5 fell, → 1.6 rose, → 1.2 fell
    assert obj.terms["O4_4"] == pytest.approx(10.0)
    assert obj.terms["O4_5"] == pytest.approx((0 + 1) / 2)
    # (DCN, the PC inhibiting it) per group: x+ (1, PC x− 0) x− (0, PC x+ 1) y+ (0, 0) y− (0, 0) → XNOR 0, 0, 1, 1
    assert obj.terms["O4_6"] == pytest.approx(0.5)
    w = (0.3, 0.1, 0.1, 0.1, 0.2, 0.2)
    assert obj.loss == pytest.approx(sum(wi * obj.terms[f"O4_{i + 1}"] for i, wi in enumerate(w)))


def test_term_labels_use_the_papers_superscripts():
    assert label("O2_3") == "O2³" and label("O4_6") == "O4⁶"


def test_weights_must_match_the_terms():
    with pytest.raises(ValueError):
        f3_pc(np.zeros((1, 12)), np.zeros((1, 12)), np.zeros((1, 12), bool), GROUPS, 1000, 70, 160, 70, weights=(1, 1))


def test_o4_rate_term_in_units_of_the_desired_rate():
    """O4⁴ with rate_unit_hz = desired is the Hz value divided by it; nothing else changes."""
    from neurocb.optimise.objectives import f4_dcn

    dcn = np.array([[4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]])
    pc = np.zeros((2, 12))
    groups = [(slice(0, 3), slice(3, 6)), (slice(6, 9), slice(9, 12))]
    args = ([np.array([0.5]), np.array([0.4])], [2.0, 1.5], dcn, pc, groups, groups, 100.0, 40.0, 70.0)
    hz, rel = f4_dcn(*args), f4_dcn(*args, rate_unit_hz=40.0)
    o4 = "O4_4"
    assert hz.terms[o4] == pytest.approx(10.0)            # maxima 40 and 20 Hz against 40 Hz
    assert rel.terms[o4] == pytest.approx(0.25)
    assert {k: v for k, v in rel.terms.items() if k != o4} == {k: v for k, v in hz.terms.items() if k != o4}
