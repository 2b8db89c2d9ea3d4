"""The paper's improvement figures (docs/model.md §10), by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from neurocb.protocols.evaluate import improvement


def _summary(values):
    finite = [v for v in values if not math.isnan(v)]
    return {"per_direction": [{"t": v} for v in values], "mean": {"t": sum(finite) / len(finite)}}


def test_reduction_ratio_and_directions_better():
    out = improvement(_summary([2.0, 3.0, 4.0]), _summary([1.0, 3.0, 2.0]), "t")
    assert out["dm"] == 3.0 and out["dmcb"] == 2.0
    assert out["reduction_pct"] == pytest.approx(50.0) and out["ratio"] == pytest.approx(1.5)
    assert out["directions_better"] == 2  # a tie is not better


def test_a_direction_reached_only_by_the_second_condition_counts_for_it():
    nan = float("nan")
    out = improvement(_summary([2.0, nan, nan]), _summary([3.0, 5.0, nan]), "t", ("before", "after"))
    assert out["directions_better"] == 1  # the second; never reached by either is no one's
    assert set(out) >= {"before", "after"}


def _means(deviation, time):
    return {"mean": {"max_deviation_m": deviation, "execution_time_s": time}}


def test_share_of_ideal_is_the_fraction_of_the_ideal_models_gain_over_the_lesion():
    from neurocb.protocols.evaluate import share_of_ideal

    share = share_of_ideal(_means(0.010, 3.0), _means(0.007, 2.5), _means(0.006, 2.0))
    assert share["max_deviation"] == pytest.approx(0.75) and share["execution_time"] == pytest.approx(0.5)
    none = share_of_ideal(_means(0.005, float("nan")), _means(0.004, 2.0), _means(0.006, 2.0))
    assert none == {"max_deviation": None, "execution_time": None}


def test_prediction_lead_finds_the_lag_a_prediction_runs_ahead_of_the_sensed_velocity():
    """A prediction that is the sensed velocity 6 cycles early peaks at lag 6."""
    from types import SimpleNamespace

    from neurocb.protocols.evaluate import prediction_lead

    rng = np.random.default_rng(1)
    reaches = []
    for _ in range(4):
        v = np.cumsum(rng.normal(size=(66, 2)), axis=0)
        reaches.append(SimpleNamespace(trace={"v_pred": v[6:], "v_sensed": v[:-6]}))
    assert prediction_lead([reaches])["peak_lag_cycles"] == 6
