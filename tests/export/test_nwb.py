"""NWB export of a real run: clean under nwbinspector, and read back with pynwb to the spike
counts the simulator tallied (metrics.json), the reaches the test made and their outcomes."""

from __future__ import annotations

import datetime as dt
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from neurocb.cli import app
from neurocb.runs import read_topic

pynwb = pytest.importorskip("pynwb")
nwbinspector = pytest.importorskip("nwbinspector")

SERIOUS = {"CRITICAL", "BEST_PRACTICE_VIOLATION"}


@pytest.fixture(scope="module")
def exported(rendered_radial_run, tmp_path_factory):
    from neurocb.export import export_nwb

    return export_nwb(rendered_radial_run, tmp_path_factory.mktemp("nwb") / "run.nwb")


def test_nwbinspector_finds_nothing_critical_or_in_violation(exported):
    found = list(nwbinspector.inspect_nwbfile(nwbfile_path=str(exported)))
    serious = [f"{m.importance.name} {m.check_function_name}: {m.message}" for m in found
               if m.importance.name in SERIOUS]
    assert serious == []


def test_read_back_spikes_are_the_simulators_counts(exported, rendered_radial_run):
    metrics = json.loads((rendered_radial_run / "metrics.json").read_text())
    counted = metrics["rates"]["cerebellum_test"]
    config = yaml.safe_load((rendered_radial_run / "config.yaml").read_text())["cerebellum"]["populations"]
    with pynwb.NWBHDF5IO(str(exported), "r") as io:
        nwb = io.read()
        units = nwb.units.to_dataframe()
        assert nwb.units.resolution == 1e-3
    assert len(units) == sum(p["N"] for p in config.values())
    for pop, spec in config.items():
        rows = units[units["population"] == pop]
        assert list(rows["neuron"]) == list(range(spec["N"]))
        assert sum(len(t) for t in rows["spike_times"]) == counted[pop]["spikes"]
        widths = list((spec.get("assemblies") or {}).values())
        expected = [a for a, w in (spec.get("assemblies") or {}).items() for _ in range(w)]
        assert list(rows["assembly"]) == expected + [""] * (spec["N"] - sum(widths))
    observed = units["obs_intervals"].iloc[0]
    assert sum(b - a for a, b in observed) == pytest.approx(counted["MF"]["duration_s"], abs=1e-6)
    for times in units["spike_times"]:
        inside = np.zeros(len(times), bool)
        for a, b in observed:
            inside |= (times >= a) & (times < b)
        assert inside.all()


def test_trials_are_the_test_reaches_with_their_outcomes(exported, rendered_radial_run):
    metrics = json.loads((rendered_radial_run / "metrics.json").read_text())
    with pynwb.NWBHDF5IO(str(exported), "r") as io:
        nwb = io.read()
        trials = nwb.trials.to_dataframe()
        started = nwb.session_start_time
    run = json.loads((rendered_radial_run / "run.json").read_text())
    assert started == dt.datetime.fromisoformat(run["start_time"])
    per_condition = metrics["conditions"]
    repetitions = yaml.safe_load((rendered_radial_run / "config.yaml").read_text())["radial"]["test_repetitions"]
    assert len(trials) == len(per_condition) * len(metrics["targets_m"]) * repetitions
    assert set(trials["condition"]) == set(per_condition)
    with np.load(rendered_radial_run / "radial.npz") as npz:
        for _, row in trials.iterrows():
            t_s = npz[f"{row['condition']}/{row['direction']}/{row['repetition']}/t_s"]
            assert row["stop_time"] - row["start_time"] == pytest.approx(t_s[-1], abs=1e-9)
            np.testing.assert_allclose([row["target_x_m"], row["target_y_m"]], metrics["targets_m"][row["direction"]])
    for name, condition in per_condition.items():
        for k, direction in enumerate(condition["per_direction"]):
            rows = trials[(trials["condition"] == name) & (trials["direction"] == k)]
            assert rows["success"].mean() == pytest.approx(direction["success"])
            assert rows["max_deviation_m"].mean() == pytest.approx(direction["max_deviation_m"])


def test_arm_series_have_units_and_every_logged_sample(exported, rendered_radial_run):
    joints = list(read_topic(rendered_radial_run / "log.mcap", "/arm/joints"))
    with pynwb.NWBHDF5IO(str(exported), "r") as io:
        nwb = io.read()
        behavior = nwb.processing["behavior"]
        angles = behavior["joints"]["joint_position"]
        assert angles.unit == "radians" and angles.data.shape == (len(joints), 2)
        np.testing.assert_allclose(angles.get_timestamps(), [t for t, _ in joints], atol=1e-9)
        np.testing.assert_allclose(angles.data[:, 1], [m["joints"][1]["position"] for _, m in joints])
        assert behavior["joints"]["joint_velocity"].unit == "radians/second"
        position = behavior["position"]
        assert {"tracked_point_seen", "tracked_point_true", "target"} <= set(position.spatial_series)
        assert position["tracked_point_true"].unit == "meters"
        assert "kind: experiment" in nwb.protocol and json.loads(nwb.notes)["run_id"] == nwb.identifier


def test_the_cli_exports_and_says_what_is_wrong(rendered_radial_run, tmp_path):
    runner = CliRunner()
    done = runner.invoke(app, ["export", str(rendered_radial_run), "--to", "nwb", "--out", str(tmp_path / "a.nwb")])
    assert done.exit_code == 0, done.output
    assert done.output.strip() == str(tmp_path / "a.nwb") and (tmp_path / "a.nwb").is_file()
    wrong = runner.invoke(app, ["export", str(rendered_radial_run), "--to", "pdf"])
    assert wrong.exit_code == 2 and "expected one of nwb, pynn" in wrong.output
    missing = runner.invoke(app, ["export", str(tmp_path), "--to", "nwb"])
    assert missing.exit_code == 2 and "not a run directory" in missing.output


def test_without_pynwb_the_export_says_how_to_install_it(rendered_radial_run, monkeypatch, tmp_path):
    from neurocb.export import export_nwb

    monkeypatch.setitem(sys.modules, "pynwb", None)
    with pytest.raises(ImportError, match=r"neurocb\[nwb\]"):
        export_nwb(rendered_radial_run, tmp_path / "x.nwb")


def test_an_interrupted_export_leaves_the_previous_one_byte_for_byte(rendered_radial_run, exported, monkeypatch,
                                                                     tmp_path):
    from neurocb.cli.common import Terminated

    previous = tmp_path / "prev.nwb"
    previous.write_bytes(exported.read_bytes())
    before = previous.read_bytes()

    def interrupted(self, *args, **kwargs):
        self._file.create_dataset("half", data=np.zeros(1000))
        raise Terminated()

    monkeypatch.setattr(pynwb.NWBHDF5IO, "write", interrupted)
    done = CliRunner().invoke(app, ["export", str(rendered_radial_run), "--to", "nwb", "--out", str(previous)])
    assert done.exit_code == 143, done.output
    assert done.output.strip().splitlines()[-1].startswith("interrupted (SIGTERM)")
    assert previous.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["prev.nwb"]


def _copy(run, where):
    import shutil

    return Path(shutil.copytree(run, where / run.name))


@pytest.mark.parametrize("damage, expected", [
    (lambda d: (d / "log.mcap").write_bytes(bytes(range(256)) * 40), r"log\.mcap: holds no messages"),
    (lambda d: (d / "run.json").write_text("{\"status\": "), r"run\.json: not valid JSON"),
    (lambda d: (d / "run.json").write_text("[1, 2]"), r"run\.json: not a run's record"),
    (lambda d: (d / "metrics.json").write_text("[]"), r"metrics\.json: expected an object"),
])
def test_a_damaged_run_is_refused_in_one_line_naming_the_file(rendered_radial_run, tmp_path, damage, expected):
    import re

    run = _copy(rendered_radial_run, tmp_path)
    damage(run)
    done = CliRunner().invoke(app, ["export", str(run), "--to", "nwb", "--out", str(tmp_path / "x.nwb")])
    assert done.exit_code == 2, done.output
    assert len(done.output.strip().splitlines()) == 1 and re.search(expected, done.output), done.output
    assert not (tmp_path / "x.nwb").exists()


def test_an_incomplete_run_is_exported_only_when_asked_and_says_what_it_holds(rendered_radial_run, tmp_path):
    from neurocb.runs import summarize

    failed = _copy(rendered_radial_run, tmp_path / "failed")
    info = json.loads((failed / "run.json").read_text())
    (failed / "run.json").write_text(json.dumps({**info, "status": "failed"}))
    cut = _copy(rendered_radial_run, tmp_path / "cut")
    data = (cut / "log.mcap").read_bytes()
    for keep in (0.9, 0.8, 0.7, 0.6, 0.5):          # cut inside a late chunk: the earlier chunks survive
        (cut / "log.mcap").write_bytes(data[:int(len(data) * keep)])
        n = summarize(cut / "log.mcap")["message_count"]
        if n:
            break
    assert summarize(cut / "log.mcap")["truncated"] and 0 < n < summarize(rendered_radial_run / "log.mcap")["message_count"]
    runner = CliRunner()
    for run, why in ((failed, "the run is failed, not completed"), (cut, f"its log is cut short after {n} messages")):
        refused = runner.invoke(app, ["export", str(run), "--to", "nwb", "--out", str(tmp_path / "x.nwb")])
        assert refused.exit_code == 2 and why in refused.output and "--allow-incomplete" in refused.output, refused.output
        assert not (tmp_path / "x.nwb").exists()
        asked = runner.invoke(app, ["export", str(run), "--to", "nwb", "--out", str(tmp_path / "x.nwb"),
                                    "--allow-incomplete"])
        assert asked.exit_code == 0, asked.output
        assert f"exported what the log holds: {why}" in asked.output
        with pynwb.NWBHDF5IO(str(tmp_path / "x.nwb"), "r") as io:
            assert len(io.read().trials) > 0
        (tmp_path / "x.nwb").unlink()
