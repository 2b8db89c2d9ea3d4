"""Run directories: layout, status on exit, provenance, stage cache, metrics."""

from __future__ import annotations

import datetime as dt
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from neurocb.runs import default_runs_root, find_completed, load_run, start_run, summarize
from neurocb.runs import jsonio, rundir
from neurocb.runs.mcapread import read_attachment, read_metadata, read_topic
from neurocb.runs import provenance
from neurocb.runs.provenance import cpu_info, git_diff, git_state

CONFIG = "experiment: radial\nseed: 7\n"


def _start(root, name="trial", **kwargs):
    kwargs.setdefault("config_yaml", CONFIG)
    kwargs.setdefault("config_hash", "h-radial")
    kwargs.setdefault("seeds", {"root": 7, "babble": np.int64(11)})
    return start_run("radial", name, root=root, **kwargs)


@pytest.fixture
def clock(monkeypatch):
    """Deterministic, strictly increasing UTC start times one second apart."""
    now = [dt.datetime(2024, 5, 1, 12, 0, 0, tzinfo=dt.timezone.utc)]

    def tick():
        now[0] += dt.timedelta(seconds=1)
        return now[0]

    monkeypatch.setattr(rundir, "_utc_now", tick)


def test_completed_run_records_provenance(tmp_path):
    with _start(tmp_path, metadata={"note": "smoke"}) as run:
        assert json.loads((run.path / "run.json").read_text())["status"] == "running"
        run.log.pose("/arm/ee", 0.1, [0.0, 0.1, 0.2])
        run.update(summary={"mean_error_m": np.float32(0.25)})
    assert re.fullmatch(r"\d{8}-\d{6}-trial", run.path.name)
    assert run.path.parent == tmp_path / "radial"
    info = load_run(run.path)
    assert info["status"] == "completed"
    assert info["experiment"] == "radial" and info["name"] == "trial"
    assert info["config_hash"] == "h-radial"
    assert info["seeds"] == {"root": 7, "babble": 11}
    assert info["metadata"] == {"note": "smoke"}
    assert info["summary"] == {"mean_error_m": 0.25}
    assert isinstance(info["argv"], list) and info["host"] and info["python"]
    start = dt.datetime.fromisoformat(info["start_time"])
    end = dt.datetime.fromisoformat(info["end_time"])
    assert start.utcoffset() == dt.timedelta(0) and end >= start
    assert info["duration_s"] >= 0
    assert {"numpy", "numba", "mcap", "zstandard", "lightgbm", "matplotlib", "typer", "neurocb"} <= set(info["versions"])
    assert {"commit", "dirty"} <= set(info["git"])
    if info["git"]["commit"] is not None:
        assert re.fullmatch(r"[0-9a-f]{40}", info["git"]["commit"])
        assert isinstance(info["git"]["dirty"], bool)
    assert (run.path / "config.yaml").read_text() == CONFIG

    log = run.path / "log.mcap"
    assert read_attachment(log, "config.yaml").decode() == CONFIG
    meta = read_metadata(log)
    assert meta["seeds"] == {"root": "7", "babble": "11"}
    assert meta["run"]["config_hash"] == "h-radial"
    assert {"commit", "dirty"} <= set(meta["git"]) and "numpy" in meta["versions"]
    assert meta["run"]["run_id"] == info["run_id"]
    assert summarize(log)["topics"]["/arm/ee"]["count"] == 1


def test_failed_run_records_error_and_leaves_a_readable_log(tmp_path):
    with pytest.raises(ZeroDivisionError):
        with _start(tmp_path) as run:
            run.log.event("/protocol/phase", 0.5, {"phase": "train"})
            run.log.spike_batcher().add("pc", 3, [1, 2])
            1 / 0
    info = load_run(run.path)
    assert info["status"] == "failed"
    assert info["error"]["type"] == "ZeroDivisionError"
    assert info["error"]["message"] == "division by zero"
    assert "ZeroDivisionError" in info["error"]["traceback"]
    assert "end_time" in info and "duration_s" in info
    summary = summarize(run.path / "log.mcap")
    assert summary["indexed"]
    assert summary["topics"]["/protocol/phase"]["count"] == 1
    assert summary["topics"]["/snn/pc/spikes"]["count"] == 1


def test_interrupted_run_leaves_a_readable_log(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with _start(tmp_path) as run:
            run.log.event("/protocol/phase", 0.0, {"phase": "babble"})
            raise KeyboardInterrupt
    info = load_run(run.path)
    assert info["status"] == "interrupted" and "error" not in info
    phases = [m for _, m in read_topic(run.path / "log.mcap", "/protocol/phase")]
    assert phases == [{"phase": "babble"}]


def test_run_without_mcap(tmp_path):
    with _start(tmp_path, mcap=False) as run:
        assert run.log is None
    assert not (run.path / "log.mcap").exists()
    assert load_run(run.path)["status"] == "completed"


def test_run_dirs_are_unique(tmp_path, monkeypatch):
    fixed = dt.datetime(2024, 5, 1, 12, 0, 0, tzinfo=dt.timezone.utc)
    monkeypatch.setattr(rundir, "_utc_now", lambda: fixed)
    paths = []
    for _ in range(3):
        with _start(tmp_path, mcap=False) as run:
            paths.append(run.path.name)
    assert paths == ["20240501-120000-trial", "20240501-120000-trial-1", "20240501-120000-trial-2"]


@pytest.mark.parametrize("bad", ["", "../up", "a/b", ".hidden"])
def test_names_must_be_path_components(tmp_path, bad):
    with pytest.raises(ValueError):
        with _start(tmp_path, name=bad):
            pass


def test_find_completed_picks_newest_matching_run(tmp_path, clock):
    def make(stage, config_hash, fail=False, via_update=False):
        try:
            kwargs = {} if via_update else {"stage": stage}
            with _start(tmp_path, config_hash=config_hash, mcap=False, **kwargs) as run:
                if via_update:
                    run.update(stage=stage)
                if fail:
                    raise RuntimeError("boom")
        except RuntimeError:
            pass
        return run.path

    make("babble", "a")
    newer = make("babble", "a", via_update=True)
    make("babble", "a", fail=True)
    make("babble", "b")
    make("train", "a")
    (tmp_path / "radial" / "junk").mkdir()
    assert find_completed(tmp_path, "radial", "babble", "a") == newer
    assert find_completed(tmp_path, "radial", "babble", "c") is None
    assert find_completed(tmp_path, "deformable", "babble", "a") is None


def test_update_refuses_fields_the_run_manages(tmp_path):
    with _start(tmp_path, mcap=False) as run:
        with pytest.raises(ValueError):
            run.update(status="completed")
    assert load_run(run.path)["status"] == "completed"


def test_metrics_are_written_atomically_with_numpy_values(tmp_path, monkeypatch):
    with _start(tmp_path, mcap=False) as run:
        run.write_metrics(
            {
                "error_m": np.float64(0.0021),
                "n": np.int32(8),
                "per_target": np.arange(3, dtype=np.float32) / 2,
                "ok": np.bool_(True),
                "diverged": float("nan"),
            }
        )
        before = (run.path / "metrics.json").read_text()

        def refuse(src, dst):
            raise OSError("disk full")

        monkeypatch.setattr(jsonio.os, "replace", refuse)
        with pytest.raises(OSError):
            run.write_metrics({"error_m": 1.0})
        monkeypatch.undo()
        assert (run.path / "metrics.json").read_text() == before
        left = sorted(p.name for p in run.path.iterdir() if p.name != "git.diff")
        assert left == ["config.yaml", "metrics.json", "run.json"]
    metrics = load_run(run.path)["metrics"]
    assert metrics == {
        "error_m": 0.0021,
        "n": 8,
        "per_target": [0.0, 0.5, 1.0],
        "ok": True,
        "diverged": None,
    }


def test_artefacts_live_inside_the_run(tmp_path):
    with _start(tmp_path, mcap=False) as run:
        weights = run.artefact("train/weights.npz")
        assert weights.parent.is_dir() and weights.parent.parent == run.path
        for bad in ("../escape.npz", "/abs.npz"):
            with pytest.raises(ValueError):
                run.artefact(bad)


def test_default_runs_root(tmp_path, monkeypatch):
    monkeypatch.delenv("NEUROCB_RUNS_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    assert default_runs_root() == tmp_path / "runs"
    monkeypatch.setenv("NEUROCB_RUNS_DIR", str(tmp_path / "elsewhere"))
    assert default_runs_root() == tmp_path / "elsewhere"


def test_missing_git_never_fails_a_run(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert git_state() == {"commit": None, "dirty": None}
    with _start(tmp_path, mcap=False) as run:
        pass
    assert load_run(run.path)["git"] == {"commit": None, "dirty": None}


def test_git_state_outside_a_checkout(tmp_path):
    assert git_state(tmp_path) == {"commit": None, "dirty": None}


def test_a_log_that_cannot_be_finished_fails_the_run(tmp_path, monkeypatch):
    with pytest.raises(OSError, match="disk full"):
        with _start(tmp_path) as run:

            def broken_close():
                raise OSError("disk full")

            monkeypatch.setattr(run.log, "close", broken_close)
    info = load_run(run.path)
    assert info["status"] == "failed" and info["error"]["type"] == "OSError"


def _committed_package(root: Path, source: str) -> Path:
    """A git repository at `root` whose one commit holds a package `pkg` of one file, `source`."""
    def git(*args):
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", "-C", str(root), *args],
                       check=True, capture_output=True)

    package = root / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text(source)
    git("init", "-q")
    git("add", ".")
    git("commit", "-q", "-m", "init")
    return package


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_git_state_of_a_checkout(tmp_path):
    package = _committed_package(tmp_path, "")
    state = git_state(package)
    assert re.fullmatch(r"[0-9a-f]{40}", state["commit"]) and state["dirty"] is False
    (package / "__init__.py").write_text("x = 1\n")
    assert git_state(package)["dirty"] is True


def test_a_run_has_an_id_its_artefact_format_and_the_cpu_it_ran_on(tmp_path):
    import os

    with _start(tmp_path, mcap=False, artefact_format=8) as first:
        pass
    with _start(tmp_path, mcap=False) as second:
        pass
    a, b = load_run(first.path), load_run(second.path)
    assert re.fullmatch(r"[0-9a-f]{32}", a["run_id"]) and a["run_id"] != b["run_id"]
    assert a["artefact_format"] == 8 and b["artefact_format"] is None
    assert a["cpu"]["logical_cores"] == os.cpu_count()
    assert 1 <= a["cpu"]["usable_cores"] <= os.cpu_count()
    assert a["cpu"]["model"] is None or isinstance(a["cpu"]["model"], str)
    with pytest.raises(ValueError, match="managed by the run"):
        with _start(tmp_path, mcap=False) as run:
            run.update(run_id="mine")


def test_cpu_model_comes_from_proc_cpuinfo(monkeypatch, tmp_path):
    fake = tmp_path / "cpuinfo"
    fake.write_text("processor\t: 0\nvendor_id\t: X\nmodel name\t: Test CPU @ 1.00GHz\n")
    real = provenance.Path

    monkeypatch.setattr(provenance, "Path", lambda p: fake if p == "/proc/cpuinfo" else real(p))
    assert cpu_info()["model"] == "Test CPU @ 1.00GHz"


def test_a_dirty_checkout_leaves_its_diff_in_the_run(tmp_path, monkeypatch):
    monkeypatch.setattr(rundir, "git_state", lambda: {"commit": "a" * 40, "dirty": True})
    monkeypatch.setattr(rundir, "git_diff", lambda: {"diff": "--- a/x\n+++ b/x\n+changed\n", "untracked": ["new.py"]})
    with _start(tmp_path) as run:
        pass
    info = load_run(run.path)
    assert info["git"]["diff"] == "git.diff" and info["git"]["untracked"] == ["new.py"]
    assert (run.path / "git.diff").read_text() == "--- a/x\n+++ b/x\n+changed\n"
    assert info["git"]["diff_sha256"] == info["artefacts"]["git.diff"]
    assert read_attachment(run.path / "log.mcap", "git.diff").decode().endswith("+changed\n")
    before = rundir.artefact_digest(run.path)
    (run.path / "git.diff").write_text("other")
    recorded = json.loads((run.path / "run.json").read_text())
    recorded["artefacts"]["git.diff"] = "0" * 64
    (run.path / "run.json").write_text(json.dumps(recorded))
    assert rundir.artefact_digest(run.path) == before


def test_a_clean_checkout_writes_no_diff(tmp_path, monkeypatch):
    monkeypatch.setattr(rundir, "git_state", lambda: {"commit": "a" * 40, "dirty": False})
    with _start(tmp_path, mcap=False) as run:
        pass
    assert not (run.path / "git.diff").exists() and "diff" not in load_run(run.path)["git"]


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_git_diff_of_a_checkout(tmp_path):
    package = _committed_package(tmp_path, "x = 0\n")
    assert git_diff(package) == {"diff": "", "untracked": []}
    (package / "__init__.py").write_text("x = 1\n")
    (tmp_path / "notes.txt").write_text("new")
    changes = git_diff(package)
    assert "-x = 0\n+x = 1\n" in changes["diff"] and "pkg/__init__.py" in changes["diff"]
    assert changes["untracked"] == ["notes.txt"]
    assert git_diff(tmp_path / "elsewhere") is None
