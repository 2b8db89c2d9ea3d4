"""neurocb.analysis.headline against hand-computed figures."""

import math

import pytest

from neurocb.analysis.headline import headline, outside_band, spread


def radial_metrics(dev_dmcb: float) -> dict:
    mean = lambda d: {"max_deviation_m": d, "execution_time_s": 2.0, "success": 1.0}  # noqa: E731
    return {"conditions": {"DM": {"mean": mean(0.01)}, "DM+CB": {"mean": mean(dev_dmcb)}},
            "share_of_ideal": {"max_deviation": 0.8}}


def test_headline_reads_each_condition_and_the_share():
    h = headline("radial", radial_metrics(0.004))
    assert h["DM+CB.max_deviation_m"] == 0.004 and h["DM.success"] == 1.0
    assert h["share_of_ideal.max_deviation"] == 0.8
    d = headline("deformable", {"conditions": {"DM": {"reached": 7, "mean": {"final_error_m": None}}}})
    assert d["DM.reached"] == 7.0 and math.isnan(d["DM.final_error_m"])
    with pytest.raises(ValueError, match="expected one of radial, deformable"):
        headline("adapt", {})


def test_spread_is_the_sample_mean_and_sd():
    s = spread([{"a": 1.0}, {"a": 2.0}, {"a": 3.0, "b": 5.0}])
    assert s["a"] == {"mean": 2.0, "sd": 1.0, "n": 3}
    assert s["b"] == {"mean": 5.0, "sd": 0.0, "n": 1}


def test_outside_band_is_the_seeds_prediction_interval():
    sd = {"a.max_deviation_m": {"mean": 1.0, "sd": 1.0, "n": 3}, "b.success": {"mean": 1.0, "sd": 0.0, "n": 5}}
    half = 3 * math.sqrt(1 + 1 / 3)  # 3.46
    assert outside_band({"a.max_deviation_m": 1 + 3.4, "b.success": 1 - 2 / 80}, sd) == []
    far = outside_band({"a.max_deviation_m": 1 + 3.5, "b.success": 1 - 3 / 80}, sd)
    assert [line.split(":")[0] for line in far] == ["a.max_deviation_m", "b.success"]
    assert f"± {half:.3g}" in far[0]
    assert outside_band({"b.success": 1.0}, sd) != [], "a figure missing from the run counts"
    assert outside_band({"a.max_deviation_m": math.nan, "b.success": 1.0}, sd) != [], "so does a NaN"
