"""SPEC §10's improvement figures, by hand."""

from __future__ import annotations

import math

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
