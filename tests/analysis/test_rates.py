"""One computation of rates: what `neurocb plot` and `neurocb report` read back from a run's log
equals what the protocol tallied for metrics.json, population by population."""

from __future__ import annotations

import json

import numpy as np
import pytest

from neurocb.analysis.report import load_run_data
from neurocb.analysis.rates import clip_spans, inside, rates_over, recorded_spans
from neurocb.runs import spike_raster


def _run(root, stage):
    (run,) = sorted((root / "radial").glob(f"*-{stage}"))
    return run


def test_inside_and_clip_spans():
    spans = np.array([[0.0, 1.0], [2.0, 3.0]])
    np.testing.assert_array_equal(inside([0.0, 0.999, 1.0, 1.5, 2.0, 3.0], spans), [1, 1, 0, 0, 1, 0])
    np.testing.assert_allclose(clip_spans(spans, 0.5, 2.5), [[0.5, 1.0], [2.0, 2.5]])
    assert clip_spans(spans, 1.2, 1.8).shape == (0, 2)


def test_rates_over_counts_spikes_in_the_spans_only():
    spikes = {"IO": (np.array([0.1, 0.2, 0.5, 1.5, 2.1]), np.array([0, 0, 1, 1, 1]))}
    rates = rates_over(spikes, {"IO": 4}, np.array([[0.0, 1.0], [2.0, 2.5]]))["IO"]
    # neuron 0: 2 spikes, neuron 1: 2 (the one at 1.5 s is outside), over 1.5 s
    assert rates == pytest.approx({"mean_hz": 4 / 4 / 1.5, "max_hz": 2 / 1.5, "active_frac": 0.5})


@pytest.mark.parametrize("stage, key", [("radial", "cerebellum_test"), ("cb", "cerebellum_training")])
def test_rates_from_the_log_equal_metrics_json(tiny_radial, stage, key):
    run = _run(tiny_radial, stage)
    metrics = json.loads((_run(tiny_radial, "radial") / "metrics.json").read_text())
    expected = metrics["rates"][key]
    log = run / "log.mcap"
    spans = recorded_spans(log, "DCN")
    assert len(spans) >= 2  # one per reach the network ran in
    over = metrics["rates_over"][key]
    assert float(np.sum(np.diff(spans, axis=1))) == pytest.approx(over["network_time_s"], abs=1e-9)
    spikes = {p: spike_raster(log, p) for p in expected}
    got = rates_over(spikes, load_run_data(run).sizes, spans)
    for pop in expected:
        for stat in ("mean_hz", "max_hz", "active_frac"):
            assert got[pop][stat] == pytest.approx(expected[pop][stat], rel=1e-12, abs=1e-12), (pop, stat)


@pytest.mark.parametrize("stage, key", [("radial", "cerebellum_test"), ("cb", "cerebellum_training")])
def test_plot_prints_the_rates_eval_wrote(tiny_radial, stage, key):
    """`neurocb plot`'s table is `measured_rates` of the run: metrics.json's rates, window stated."""
    from typer.testing import CliRunner

    from neurocb.analysis.report import measured_rates
    from neurocb.cli import app

    run = _run(tiny_radial, stage)
    metrics = json.loads((_run(tiny_radial, "radial") / "metrics.json").read_text())
    measured = measured_rates(load_run_data(run))
    for pop, stats in metrics["rates"][key].items():
        # every statistic metrics.json holds, but its raw spike count and the span it is over (`what`)
        assert set(measured.rates[pop]) == set(stats) - {"duration_s", "spikes"}, pop
        assert measured.rates[pop] == pytest.approx({k: stats[k] for k in measured.rates[pop]}, rel=1e-12), pop
    assert measured.what == metrics["rates_over"][key]["what"]
    result = CliRunner().invoke(app, ["plot", str(run)])
    assert result.exit_code == 0, result.output
    assert measured.what in result.output
    written = {line.rsplit("/", 1)[-1] for line in result.output.splitlines() if line.endswith(".png")}
    eval_figures = {"radial_training.png", "radial_test.png", "e_pred.png", "rates_vs_paper.png", "predictions.png"}
    assert "distance_to_target.png" in written and not written & eval_figures
    phases = {"radial": {"dm-cb"}, "cb": {"training-end"}}[stage]  # one training repetition: it is the end
    assert {f"raster_{p}.png" for p in phases} <= written
