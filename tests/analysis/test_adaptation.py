"""The adaptation experiment's figures (`analysis.adaptation`, docs/adaptation.md "What is
measured") on hand-made reach lists whose figures are worked out here by hand, and its learning
curves figure (`plots.learning_curves`) against the data given."""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.analysis import plots
from neurocb.analysis.adaptation import by_pass, compare, gain_by_pass, summary


def _r(block, direction, signed_mm):
    """A reach of `block` in `direction` whose largest deviation is `signed_mm` (+ left)."""
    return {"block": block, "direction": direction, "max_deviation_m": abs(signed_mm) / 1000,
            "signed_deviation_m": signed_mm / 1000}


def _experiment():
    """Two directions. Baseline 2, 4 mm (mean 3). Perturbation: pass 1 bows direction 1 left
    (+13) and direction 0 right (−11), mean 12, excess 9; pass 2 both 6 (signs swapped, so that
    only the first reach per direction sets the side), excess 3; pass 3 5 and 4 mm (end 4.5).
    Washout: direction 0 +3 (against its first error, right: +3), direction 1 −5 (against its
    first, left: +5), then a third reach of 40 mm beyond the first pass. Re-exposure 7 and 5
    (excess 3)."""
    return [
        _r("baseline", 0, 2.0), _r("baseline", 1, -4.0),
        _r("perturbation", 1, 13.0), _r("perturbation", 0, -11.0),
        _r("perturbation", 0, 6.0), _r("perturbation", 1, -6.0),
        _r("perturbation", 1, -5.0), _r("perturbation", 0, 4.0),
        _r("washout", 0, 3.0), _r("washout", 1, -5.0), _r("washout", 0, 40.0),
        _r("reexposure", 1, 7.0), _r("reexposure", 0, -5.0),
    ]


def test_the_figures_of_a_hand_made_experiment():
    s = summary(_experiment(), 2)
    expected = {
        "baseline_m": 3e-3,
        "perturbation_mean_m": (13 + 11 + 6 + 6 + 5 + 4) / 6 * 1e-3,
        "first_excess_m": 9e-3,
        "second_excess_m": 3e-3,
        "recovery": 1 - 3 / 9,
        "end_m": 4.5e-3,
        "aftereffect_m": (3 + 5) / 2 * 1e-3,
        "reexposure_excess_m": 3e-3,
        "savings_ratio": 3 / 9,
    }
    assert set(s) == set(expected)
    for key, value in expected.items():
        assert s[key] == pytest.approx(value, rel=1e-9, abs=1e-15), key


def test_an_arm_that_bows_the_same_way_after_the_perturbation_has_a_negative_aftereffect():
    reaches = _experiment()
    flipped = [dict(r, signed_deviation_m=-r["signed_deviation_m"]) if r["block"] == "washout" else r for r in reaches]
    assert summary(flipped, 2)["aftereffect_m"] == pytest.approx(-4e-3)


def test_a_worse_second_pass_recovers_negatively_and_a_faster_relearning_saves():
    reaches = [_r("baseline", 0, 1.0), _r("perturbation", 0, 3.0), _r("perturbation", 0, 5.0),
               _r("washout", 0, -1.0), _r("reexposure", 0, 1.5)]
    s = summary(reaches, 1)
    assert s["first_excess_m"] == pytest.approx(2e-3) and s["second_excess_m"] == pytest.approx(4e-3)
    assert s["recovery"] == pytest.approx(-1.0)
    assert s["end_m"] == pytest.approx(5e-3)
    assert s["aftereffect_m"] == pytest.approx(1e-3)
    assert s["savings_ratio"] == pytest.approx(0.25)


def test_nothing_to_recover_or_save_when_the_perturbation_is_no_worse_than_the_baseline():
    reaches = [_r("baseline", 0, 5.0), _r("perturbation", 0, 4.0), _r("perturbation", 0, 3.0),
               _r("washout", 0, 1.0), _r("reexposure", 0, 6.0)]
    s = summary(reaches, 1)
    assert s["first_excess_m"] == pytest.approx(-1e-3)
    assert s["recovery"] is None and s["savings_ratio"] is None
    assert s["reexposure_excess_m"] == pytest.approx(1e-3) and s["end_m"] == pytest.approx(3e-3)
    exactly = summary([_r("baseline", 0, 5.0), _r("perturbation", 0, 5.0), _r("perturbation", 0, 3.0)], 1)
    assert exactly["first_excess_m"] == 0.0 and exactly["recovery"] is None


def test_figures_of_blocks_too_short_or_missing_are_none():
    only_one_pass = [_r("baseline", 0, 1.0), _r("baseline", 1, 1.0), _r("perturbation", 0, 4.0),
                     _r("perturbation", 1, 4.0), _r("reexposure", 0, 2.0)]
    s = summary(only_one_pass, 2)
    assert s["first_excess_m"] == pytest.approx(3e-3) and s["end_m"] == pytest.approx(4e-3)
    assert s["second_excess_m"] is None and s["recovery"] is None
    assert s["aftereffect_m"] is None  # no washout
    assert s["reexposure_excess_m"] is None and s["savings_ratio"] is None  # half a pass
    short = summary(only_one_pass[:3], 2)
    assert short["first_excess_m"] is None and short["end_m"] is None
    assert short["perturbation_mean_m"] == pytest.approx(4e-3)
    no_baseline = summary(only_one_pass[2:4], 2)
    assert no_baseline["baseline_m"] is None and no_baseline["first_excess_m"] is None
    assert no_baseline["end_m"] == pytest.approx(4e-3)


def test_the_aftereffect_skips_directions_the_perturbation_never_visited():
    reaches = [_r("baseline", 0, 1.0), _r("perturbation", 0, 4.0), _r("washout", 1, 9.0)]
    assert summary(reaches, 1)["aftereffect_m"] is None
    reaches = [_r("baseline", 0, 1.0), _r("baseline", 1, 1.0), _r("perturbation", 0, 4.0), _r("perturbation", 0, 4.0),
               _r("washout", 2, 9.0), _r("washout", 0, -2.0)]
    assert summary(reaches, 2)["aftereffect_m"] == pytest.approx(2e-3)


def test_by_pass_cuts_each_block_into_runs_of_n_in_the_blocks_order():
    reaches = _experiment()
    for r, pe in zip(reaches, [1, 2, 4, 6, 1, 1, 0, 2, 3, 3, 3, 5, 7]):
        r["prediction_error_rms"] = float(pe)
    reaches[0]["prediction_error_rms"] = None
    rows = by_pass(reaches, 2)
    assert [(r["block"], r["pass"]) for r in rows] == [("baseline", 0), ("perturbation", 0), ("perturbation", 1),
                                                      ("perturbation", 2), ("washout", 0), ("washout", 1),
                                                      ("reexposure", 0)]
    assert [r["max_deviation_m"] for r in rows] == pytest.approx(np.array([3, 12, 6, 4.5, 4, 40, 6]) * 1e-3)
    assert [r["prediction_error_rms"] for r in rows] == pytest.approx([2, 5, 1, 1, 3, 3, 6])
    assert all(r["prediction_error_rms"] is None for r in by_pass(_experiment(), 2))


def test_gain_by_pass_pairs_the_same_reaches_and_refuses_different_plans():
    intact = _experiment()
    other = [{**r, "max_deviation_m": r["max_deviation_m"] + 1e-3 * i} for i, r in enumerate(intact)]
    rows = gain_by_pass(intact, other, 2)
    assert [(r["block"], r["pass"]) for r in rows][:2] == [("baseline", 0), ("perturbation", 0)]
    assert [r["gain_m"] for r in rows] == pytest.approx(np.array([0.5, 2.5, 4.5, 6.5, 8.5, 10, 11.5]) * 1e-3)
    assert [r["gain_m"] for r in gain_by_pass(intact, intact, 2)] == [0.0] * 7
    with pytest.raises(ValueError, match="same reaches"):
        gain_by_pass(intact, intact[::-1], 2)


def _s(**kw):
    return {"end_m": None, "perturbation_mean_m": None, "recovery": None, **kw}


def test_compare_sets_intact_against_pf_frozen_and_the_ideal():
    summaries = {"intact": _s(end_m=4e-3, perturbation_mean_m=6e-3, recovery=0.4),
                 "pf": _s(end_m=5e-3, perturbation_mean_m=8e-3, recovery=0.1),
                 "ideal": _s(end_m=1e-3, perturbation_mean_m=2e-3, recovery=0.8)}
    out = compare(summaries, "intact", "pf", "ideal")
    assert out["end_straighter_than_pf_frozen"] == pytest.approx(0.2)
    assert out["perturbation_mean_vs_pf_frozen"] == pytest.approx(-0.25)
    assert out["recovery_share_of_ideal"] == pytest.approx(0.5)
    assert compare(summaries, "intact", None, None) == {}
    assert compare(summaries, "intact", "absent", "absent") == {}
    assert set(compare(summaries, "intact", "pf", None)) == {"end_straighter_than_pf_frozen",
                                                              "perturbation_mean_vs_pf_frozen"}


def test_compare_sets_intact_against_every_site_frozen_by_the_same_figures():
    summaries = {"intact": _s(end_m=4e-3, perturbation_mean_m=6e-3, recovery=0.4),
                 "pf": _s(end_m=5e-3, perturbation_mean_m=8e-3), "all": _s(end_m=8e-3, perturbation_mean_m=4e-3)}
    out = compare(summaries, "intact", "pf", None, all_frozen="all")
    assert out["end_straighter_than_all_frozen"] == pytest.approx(0.5)
    assert out["perturbation_mean_vs_all_frozen"] == pytest.approx(0.5)
    assert out["end_straighter_than_pf_frozen"] == pytest.approx(0.2)
    assert "end_straighter_than_all_frozen" not in compare(summaries, "intact", "pf", None, all_frozen="absent")


@pytest.mark.parametrize(("intact", "pf", "ideal"), [
    (_s(end_m=4e-3, perturbation_mean_m=6e-3, recovery=0.4), _s(end_m=0.0, perturbation_mean_m=0.0), _s(recovery=0.0)),
    (_s(end_m=4e-3, perturbation_mean_m=6e-3, recovery=0.4), _s(), _s(recovery=-0.3)),
    (_s(), _s(end_m=5e-3, perturbation_mean_m=8e-3), _s(recovery=0.8)),
])
def test_compare_has_none_where_a_share_cannot_be_taken(intact, pf, ideal):
    out = compare({"intact": intact, "pf": pf, "ideal": ideal}, "intact", "pf", "ideal")
    assert out == {"end_straighter_than_pf_frozen": None, "perturbation_mean_vs_pf_frozen": None,
                   "recovery_share_of_ideal": None}


def test_learning_curves_draw_each_condition_as_given_and_shade_the_perturbed_blocks():
    blocks = [{"name": "baseline", "first": 0, "last": 1}, {"name": "perturbation", "first": 2, "last": 5},
              {"name": "washout", "first": 6, "last": 7}, {"name": "reexposure", "first": 8, "last": 9}]
    rng = np.random.default_rng(0)
    curves = {"DM+CB": rng.uniform(0, 20, 10), "ideal adaptive": rng.uniform(0, 20, 10)}
    fig = plots.learning_curves(curves, blocks, title="adaptation")
    (ax,) = fig.axes
    drawn = {line.get_label(): line for line in ax.get_lines()}
    assert set(drawn) == set(curves)
    for label, y in curves.items():
        np.testing.assert_array_equal(drawn[label].get_xdata(), np.arange(10))
        np.testing.assert_array_equal(drawn[label].get_ydata(), y)
    spans = sorted((p.get_x(), p.get_x() + p.get_width()) for p in ax.patches)
    assert spans == [pytest.approx((1.5, 5.5)), pytest.approx((7.5, 9.5))]
    assert [t.get_text() for t in ax.texts] == ["baseline", "perturbation", "washout", "reexposure"]
    assert ax.get_title() == "adaptation"
