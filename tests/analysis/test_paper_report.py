"""`neurocb report` on a tiny real experiment: every figure the index promises is a PNG in the
folder, the rates it tabulates are metrics.json's, the Golgi figure shows what removing Golgi
inhibition does, and a target that names no radial run is one line and exit status 2."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from neurocb.analysis.paper_report import find_radial_run, optimiser_studies
from neurocb.cli import app

from conftest import RADIAL

PAPER_FIGURES = {"mf_gc_golgi.png", "pc_phase_portrait.png", "pc_rates.png", "e_pred.png", "io_dcn_rates.png",
                 "radial_training.png", "radial_test.png", "rates_vs_paper.png", "distance_to_target.png",
                 "raster_dm-cb.png", "rates_over_time_dm-cb.png"}


@pytest.fixture(scope="module")
def reported(tiny_radial, tmp_path_factory):
    from neurocb.optimise.study import optimise_layer

    optimise_layer(RADIAL, "mf", n_trials=3, runs_dir=tiny_radial)
    out = tmp_path_factory.mktemp("report")
    result = CliRunner().invoke(app, ["report", str(tiny_radial / "radial"), "--out", str(out)])
    assert result.exit_code == 0, result.output
    return tiny_radial, out


def test_every_figure_in_the_index_is_written(reported):
    _, out = reported
    index = (out / "index.md").read_text()
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", index)
    assert len(linked) == len(set(linked))
    assert PAPER_FIGURES | {"optimiser_progress.png"} <= set(linked)
    for name in linked:
        assert (out / name).read_bytes().startswith(b"\x89PNG"), name
    assert {p.name for p in out.glob("*.png")} == set(linked)  # nothing drawn that the index hides
    assert "No completed deformable test in deformable/" in index


def test_the_index_tabulates_metrics_json_rates(reported):
    root, out = reported
    metrics = json.loads((find_radial_run(root / "radial") / "metrics.json").read_text())
    index = (out / "index.md").read_text()
    for population, rates in metrics["rates"]["cerebellum_test"].items():
        row = next(line for line in index.splitlines() if line.startswith(f"| {population} |"))
        assert f"| mean {rates['mean_hz']:.3g} / max {rates['max_hz']:.3g} Hz" in row, row
    # the paper's published figures beside ours (its table of rates and the biology it cites)
    for population, paper, biology in (("MF", "max 62 Hz", "60 ± 35 Hz"), ("IO", "< 3 Hz", "≈ 1 Hz"),
                                       ("DCN", "max 40 Hz", "30–50 Hz")):
        row = next(line for line in index.splitlines() if line.startswith(f"| {population} |"))
        assert paper in row and biology in row, row
    over = metrics["rates_over"]["cerebellum_test"]
    assert f"{over['what']}: {over['network_time_s']:.1f} s of network time" in index


def test_removing_golgi_inhibition_raises_granule_rates(tiny_radial):
    from neurocb.analysis.radial_report import upstream_run
    from neurocb.analysis.replay import replay
    from neurocb.config import load_config

    radial = find_radial_run(tiny_radial / "radial")
    cb = upstream_run(radial, "cb", json.loads((radial / "metrics.json").read_text())["cb_key"])
    exp = load_config(cb / "config.yaml")
    on, off = replay(exp, cb, 0, 0, golgi=True), replay(exp, cb, 0, 0, golgi=False)
    again = replay(exp, cb, 0, 0, golgi=True)
    np.testing.assert_array_equal(on.spikes["MF"][0], off.spikes["MF"][0])  # Golgi cells inhibit GC only
    assert off.spikes["GC"][0].size > on.spikes["GC"][0].size
    np.testing.assert_array_equal(on.v, again.v)  # deterministic
    assert on.v.shape == (round(on.seconds * 1000), on.sizes["PC"])


def test_optimiser_studies_and_bad_targets(reported, tmp_path):
    root, _ = reported
    assert list(optimiser_studies(root / "radial")) == ["optimise-mf"]
    for target in (tmp_path / "missing", tmp_path):
        result = CliRunner().invoke(app, ["report", str(target)])
        assert result.exit_code == 2 and str(target) in result.output
        assert len(result.output.strip().splitlines()) == 1
    babble = next((root / "radial").glob("*-babble"))
    result = CliRunner().invoke(app, ["report", str(babble)])
    assert result.exit_code == 2 and "needs a radial run" in result.output
