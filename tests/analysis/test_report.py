"""write_figures on real run directories, and the `neurocb plot` command."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from matplotlib.image import imread
from typer.testing import CliRunner

from neurocb.analysis import report
from neurocb.analysis.plots import moving_average
from neurocb.cli import app
from neurocb.runs import start_run

ROOT = Path(__file__).resolve().parents[2]
CEREBELLUM = ROOT / "configs" / "network" / "cerebellum.yaml"
runner = CliRunner()

NETWORK = {
    "kind": "network",
    "name": "tiny",
    "populations": {
        "MF": {"N": 8, "assemblies": {"q1": 4, "q2": 4}},
        "PC": {"N": 4},
    },
}


def _assert_png(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 2000
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 200
    assert float(image[..., :3].std()) > 0.01  # something is drawn


def _tiny_run(tmp_path: Path, config: dict, poses: bool = True) -> Path:
    """A run directory holding MF/PC spikes and rates for 0.2 s, and optionally poses."""
    with start_run(config.get("name", "tiny"), "plots", config_yaml=yaml.safe_dump(config),
                   config_hash="x", seeds={"network": 0}, root=tmp_path) as run:
        batcher = run.log.spike_batcher()
        for step in range(200):
            batcher.add("MF", step, np.array([step % 8]))
            if step % 10 == 0:
                batcher.add("PC", step, np.array([0, 3]))
            if step % 10 == 0:
                run.log.rates("MF", step * 1e-3, np.full(8, 12.5), 0.01)
                run.log.rates("PC", step * 1e-3, np.array([100.0, 0, 0, 100.0]), 0.01)
            if poses and step % 20 == 0:
                run.log.pose("/arm/ee", step * 1e-3, (0.30 + step * 1e-4, -0.1, 0.2))
        if poses:
            run.log.pose("/target", 0.0, (0.33, -0.08, 0.2))
        run.write_metrics({"duration_s": 0.2})
        return run.path


def test_write_figures_on_a_logged_run(tmp_path):
    run_dir = _tiny_run(tmp_path, NETWORK)
    paths = report.write_figures(run_dir)
    assert [p.name for p in paths] == ["raster.png", "rates_over_time.png", "trajectory.png"]
    assert all(p.parent == run_dir / "figures" for p in paths)
    for path in paths:
        _assert_png(path)


def test_load_run_data_sizes_assemblies_window_and_rates(tmp_path):
    run_dir = _tiny_run(tmp_path, NETWORK)
    data = report.load_run_data(run_dir)
    assert data.populations == ["MF", "PC"]
    assert data.sizes == {"MF": 8, "PC": 4}
    assert data.assemblies == {"MF": {"q1": (0, 4), "q2": (4, 8)}}
    assert (data.t0, data.t1) == (0.0, 0.2)
    t, n = data.spikes["MF"]
    np.testing.assert_allclose(t, np.arange(200) * 1e-3)
    np.testing.assert_array_equal(n, np.arange(200) % 8)
    np.testing.assert_allclose(data.rates["MF"], 12.5)
    measured = report.measured_rates(data).rates
    assert measured["MF"] == {"mean_hz": pytest.approx(125.0), "max_hz": pytest.approx(125.0),
                              "active_frac": 1.0}
    assert measured["PC"]["mean_hz"] == pytest.approx(50.0)  # 2 of 4 neurons at 100 Hz
    assert measured["PC"]["active_frac"] == 0.5
    assert data.ee is not None and data.ee[1].shape == (10, 3)

    part = report.load_run_data(run_dir, "PC", t0=0.05, t1=0.1)
    assert part.populations == ["PC"] and (part.t0, part.t1) == (0.05, 0.1)
    assert np.all((part.spikes["PC"][0] >= 0.05) & (part.spikes["PC"][0] < 0.1))
    assert part.spikes["PC"][0].size == 10
    assert report.measured_rates(part).rates["PC"]["max_hz"] == pytest.approx(100.0)


def test_experiment_config_reads_the_cerebellum_section(tmp_path):
    config = {"kind": "experiment", "name": "radial", "cerebellum": NETWORK, "robot": {}}
    run_dir = _tiny_run(tmp_path, config, poses=False)
    data = report.load_run_data(run_dir)
    assert data.sizes == {"MF": 8, "PC": 4} and "q2" in data.assemblies["MF"]
    assert [p.name for p in report.write_figures(run_dir)] == ["raster.png", "rates_over_time.png"]


def test_layout_of_dm_and_experiment_configs():
    dm = {"kind": "dm", "network": {"kind": "network", "populations": {
        "q": {"N": 50, "assemblies": {"q1": 25, "q2": 25}}, "qdot": {"N": 80}}}}
    sizes, assemblies = report._layout(dm)
    assert sizes == {"q": 50, "qdot": 80} and assemblies == {"q": {"q1": (0, 25), "q2": (25, 50)}}
    experiment = {"kind": "experiment", "dm": dm, "cerebellum": NETWORK, "robot": {"N": 3}}
    sizes, _ = report._layout(experiment)
    assert list(sizes) == ["MF", "PC", "q", "qdot"]  # cerebellum first
    shipped = yaml.safe_load(CEREBELLUM.read_text())
    sizes, assemblies = report._layout(shipped)
    assert sizes["GC"] == 1500 and assemblies["PC"]["x-"] == (3, 6)


def test_busiest_neuron_never_below_the_mean(tmp_path):
    data = report.load_run_data(_tiny_run(tmp_path, NETWORK))
    t, busiest = report.busiest_neuron_rate(*data.spikes["PC"], 4, 0.0, 0.2)
    assert t.size == 20
    _, per_neuron = report.window_rates(*data.spikes["PC"], 4, 0.0, 0.2, 0.01)
    smoothed_mean = moving_average(per_neuron.mean(axis=1), 5)  # as rates_over_time.png draws the mean
    assert np.all(busiest >= smoothed_mean - 1e-9)
    assert np.any(busiest > smoothed_mean)
    np.testing.assert_allclose(busiest[2:-2], 100.0)  # neurons 0 and 3 fire every 10 ms


def test_errors_name_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"log\.mcap"):
        report.write_figures(tmp_path)
    run_dir = _tiny_run(tmp_path, NETWORK)
    with pytest.raises(ValueError, match="GC.*available: MF, PC"):
        report.write_figures(run_dir, populations=["GC"])
    with pytest.raises(ValueError, match="empty time window"):
        report.write_figures(run_dir, t0=0.2, t1=0.1)


def test_cli_plot_on_a_simulated_run(tmp_path):
    runs = tmp_path / "runs"
    result = runner.invoke(app, ["simulate", str(CEREBELLUM), "--duration", "200ms",
                                 "--runs-dir", str(runs)])
    assert result.exit_code == 0, result.output
    (run_dir,) = (runs / "cerebellum").iterdir()
    result = runner.invoke(app, ["plot", str(run_dir), "--populations", "MF,GC,PC,DCN",
                                 "--t0", "0", "--t1", "0.2"])
    assert result.exit_code == 0, result.output
    for name in ("raster.png", "rates_over_time.png"):
        assert str(run_dir / "figures" / name) in result.output
        _assert_png(run_dir / "figures" / name)
    assert not (run_dir / "figures" / "trajectory.png").exists()
    assert "max 62 Hz" in result.output and "30–50 Hz" in result.output  # the rate table

    missing = runner.invoke(app, ["plot", str(tmp_path)])
    assert missing.exit_code == 2 and "log.mcap" in missing.output


def test_a_self_describing_log_needs_no_config_for_sizes_and_assemblies(tmp_path):
    with start_run("t", "described", config_yaml="kind: other\n", config_hash="h", seeds={}, root=tmp_path) as run:
        run.log.population("X", 7, dt_s=1e-3, window_s=0.01, assemblies={"a": (0, 3), "b": (3, 7)})
        run.log.spikes("X", 0.0, 1e-3, np.array([0, 2]), np.array([1, 5]), step0=0)
    data = report.load_run_data(run.path)
    assert data.sizes["X"] == 7
    assert data.assemblies["X"] == {"a": (0, 3), "b": (3, 7)}
