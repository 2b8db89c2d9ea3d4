"""The study machinery: resume, failures, overlays, stage chaining, reproducibility, Spark."""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from neurocb.config import ConfigError, dump_yaml
from neurocb.optimise import layers, load_experiment, optimise_layer, read_overlay
from neurocb.optimise.objectives import Objective
from neurocb.optimise.study import TRIALS_LOG, TrialObjective, read_log

from .conftest import write_experiment


def _records(run_dir: Path) -> list[dict]:
    return read_log(run_dir / TRIALS_LOG)


def test_interrupted_study_resumes_to_the_same_best(tmp_path, experiment):
    whole = optimise_layer(experiment, "mf", runs_dir=tmp_path / "a")
    with pytest.raises(KeyboardInterrupt):
        optimise_layer(experiment, "mf", runs_dir=tmp_path / "b", stop_after=5)
    (cut,) = (tmp_path / "b" / "tiny").iterdir()
    assert json.loads((cut / "run.json").read_text())["status"] == "interrupted"
    assert len(_records(cut)) == 6                                  # trial 0 and 5 suggestions
    resumed = optimise_layer(experiment, "mf", runs_dir=tmp_path / "b")
    assert resumed.resumed == 6 and resumed.n_trials == whole.n_trials == 12
    assert resumed.best_loss == whole.best_loss
    assert resumed.best_params == whole.best_params
    strip = lambda rs: [(r["params"], r["status"], r["loss"]) for r in rs]  # noqa: E731
    assert strip(_records(resumed.run_dir)) == strip(_records(whole.run_dir))
    assert whole.best_loss < whole.baseline["loss"]
    again = optimise_layer(experiment, "mf", runs_dir=tmp_path / "b")
    assert again.reused and again.run_dir == resumed.run_dir


def test_a_batch_of_suggestions_is_the_same_study_in_workers_in_process_and_resumed(tmp_path, experiment):
    """Batches of 3 suggestions (each from the trials before its batch): evaluated in two worker
    processes or here, and cut short in the middle of a batch then resumed, the same trials. The
    study runs past ATPE's random start, so that suggestions depend on the history."""
    batched, n = ["optimise.mf.batch=3"], 14
    strip = lambda r: [(x["tid"], x["params"], x["status"], x["loss"]) for x in _records(r.run_dir)]  # noqa: E731
    here = optimise_layer(experiment, "mf", overrides=batched, runs_dir=tmp_path / "a", n_trials=n, jobs=1)
    there = optimise_layer(experiment, "mf", overrides=batched, runs_dir=tmp_path / "b", n_trials=n, jobs=2)
    assert strip(here) == strip(there) and [x[0] for x in strip(here)] == list(range(n))
    with pytest.raises(KeyboardInterrupt):
        optimise_layer(experiment, "mf", overrides=batched, runs_dir=tmp_path / "c", n_trials=n, stop_after=10)
    resumed = optimise_layer(experiment, "mf", overrides=batched, runs_dir=tmp_path / "c", n_trials=n, jobs=2)
    assert resumed.resumed == 11 and strip(resumed) == strip(here)
    one = optimise_layer(experiment, "mf", runs_dir=tmp_path / "d", n_trials=n)
    assert [x[1] for x in strip(one)] != [x[1] for x in strip(here)]  # later trials see fewer results


def test_extending_a_finished_study_equals_running_the_larger_budget(tmp_path, experiment):
    small = optimise_layer(experiment, "mf", runs_dir=tmp_path, n_trials=4)
    bigger = optimise_layer(experiment, "mf", runs_dir=tmp_path, n_trials=7)
    fresh = optimise_layer(experiment, "mf", runs_dir=tmp_path / "other", n_trials=7)
    assert bigger.resumed == 4 and small.n_trials == 4
    assert [r["params"] for r in _records(bigger.run_dir)] == [r["params"] for r in _records(fresh.run_dir)]


def test_failed_and_nan_trials_are_recorded_and_the_study_goes_on(tmp_path, monkeypatch):
    exp = write_experiment(tmp_path, n=8)
    calls = {"n": 0}

    def fake(experiment, layer, tests, backend="auto"):
        calls["n"] += 1
        d = experiment.cerebellum.populations["MF"].d
        if calls["n"] in (2, 4):
            raise RuntimeError("simulated crash")
        loss = float("nan") if calls["n"] == 3 else (d - 8.0) ** 2
        return Objective({"O1_1": loss, "O1_2": 0.0}, {"O1_1": 1.0, "O1_2": 0.0})

    monkeypatch.setattr(layers, "evaluate_layer", fake)
    result = optimise_layer(exp, "mf", runs_dir=tmp_path / "runs")
    records = _records(result.run_dir)
    assert [r["status"] for r in records][:4] == ["ok", "fail", "fail", "fail"]      # trial 0: the start
    assert "simulated crash" in records[1]["error"] and "nan" in records[2]["error"].lower()
    assert len(records) == 8 and result.n_failed == 3
    ok = [r for r in records if r["status"] == "ok"]
    assert result.best_loss == min(r["loss"] for r in ok)
    assert result.best_params == min(ok, key=lambda r: r["loss"])["params"]


def test_an_invalid_candidate_config_is_a_failed_trial(experiment):
    exp = load_experiment(experiment)
    objective = TrialObjective(dump_yaml(exp), "mf", layers.draw_tests(exp, "mf"))
    result = objective({"cerebellum.projections.GgC_GC.w_init": -20.0})
    assert result["status"] == "fail" and result["loss"] is None
    assert "w_max" in result["error"] and "neurocb-candidate" not in result["error"]


def test_best_overlay_round_trips_through_the_loader(tmp_path):
    exp = write_experiment(tmp_path, n=3)
    result = optimise_layer(exp, "mf", runs_dir=tmp_path / "runs")
    overlay = result.run_dir / "best.yaml"
    params = read_overlay(overlay)
    assert params == result.best_params
    loaded = load_experiment(exp, [overlay])
    assert loaded.cerebellum.populations["MF"].d == params["cerebellum.populations.MF.d"]
    assert loaded.cerebellum.inputs["mossy"].i_max == params["cerebellum.inputs.mossy.i_max"]
    doc = yaml.safe_load(overlay.read_text())
    assert doc["kind"] == "overlay" and doc["layer"] == "mf" and doc["loss"] == result.best_loss


def test_later_stages_freeze_the_winners_of_earlier_ones(tmp_path):
    exp = write_experiment(tmp_path, n=3, stages="mf,gc")
    runs = tmp_path / "runs"
    alone = optimise_layer(exp, "gc", runs_dir=runs, n_trials=1)
    assert alone.missing_previous == ["mf"] and alone.overlays == []
    mf = optimise_layer(exp, "mf", runs_dir=runs)
    gc = optimise_layer(exp, "gc", runs_dir=runs)
    assert gc.overlays == [str(mf.run_dir / "best.yaml")] and not gc.missing_previous
    frozen = yaml.safe_load((gc.run_dir / "config.yaml").read_text())
    assert frozen["cerebellum"]["populations"]["MF"]["d"] == mf.best_params["cerebellum.populations.MF.d"]
    changed = optimise_layer(exp, "gc", runs_dir=runs, n_trials=1, overrides=["cerebellum.populations.MF.a=0.1"])
    assert changed.missing_previous == ["mf"]


def test_tpe_fallback_is_reproducible(tmp_path):
    exp = write_experiment(tmp_path, n=4, algorithm="tpe")
    a = optimise_layer(exp, "mf", runs_dir=tmp_path / "a")
    b = optimise_layer(exp, "mf", runs_dir=tmp_path / "b")
    assert [r["params"] for r in _records(a.run_dir)] == [r["params"] for r in _records(b.run_dir)]
    assert len({json.dumps(r["params"]) for r in _records(a.run_dir)}) == 4


def test_harness_scores_a_silent_layer_as_the_paper_says(experiment):
    exp = load_experiment(experiment, overrides=["cerebellum.inputs.mossy.i_max=0.0"])
    mf = layers.evaluate_layer(exp, "mf", layers.draw_tests(exp, "mf"))
    assert mf.terms["O1_1"] == 62.0 and mf.terms["O1_2"] == 10.0    # no MF spike: |0 − 62|, assembly size


def test_harness_gc_silent_scores_phi(tmp_path):
    exp_path = write_experiment(tmp_path, stages="gc")
    exp = load_experiment(exp_path, overrides=["cerebellum.projections.MF_GC.w_init=0.0"])
    gc = layers.evaluate_layer(exp, "gc", layers.draw_tests(exp, "gc"))
    assert gc.terms["O2_1"] == 86.0 and gc.terms["O2_3"] == 1499.0 and gc.terms["O2_4"] == 0.0


def test_test_inputs_are_fixed_by_the_seed_and_v_star_is_a_unit_vector(experiment):
    exp = load_experiment(experiment)
    a, b = layers.draw_tests(exp, "mf"), layers.draw_tests(exp, "mf")
    assert np.array_equal(a.mossy, b.mossy)
    assert np.allclose(np.hypot(a.mossy[:, 2], a.mossy[:, 3]), 1.0)
    assert np.all((a.mossy[:, 0] >= -170) & (a.mossy[:, 0] <= -135))


def test_unknown_space_path_is_located_in_the_yaml(tmp_path):
    exp = write_experiment(tmp_path, stages="mf")
    exp.write_text(exp.read_text().replace("cerebellum.populations.MF.d:", "cerebellum.populations.MF.dd:"))
    with pytest.raises(ConfigError) as info:
        optimise_layer(exp, "mf", runs_dir=tmp_path / "runs")
    (issue,) = info.value.issues
    line = exp.read_text().splitlines().index("      cerebellum.populations.MF.dd:   [uniform, 2, 20]") + 1
    assert issue.file.endswith("tiny.yaml") and issue.line == line
    assert "does not name a number" in issue.message


@pytest.mark.parametrize("entry, message", [
    ("[uniform, 1]", "expected [distribution, low, high]"),
    ("[loguniform, 0, 1]", "loguniform needs low > 0"),
    ("[quniform, 1, 5]", "quniform takes a step q"),
    ("[uniform, 5, 1]", "low < high"),
    ("[normal, 0, 1]", "expected 'uniform', 'loguniform' or 'quniform'"),
])
def test_bad_search_dimensions_are_config_errors(tmp_path, entry, message):
    exp = write_experiment(tmp_path, stages="mf")
    exp.write_text(exp.read_text().replace("[uniform, 2, 20]", entry))
    with pytest.raises(ConfigError, match=message.replace("[", r"\[")):
        load_experiment(exp)


@pytest.fixture
def spark_launch(tmp_path, monkeypatch):
    """`neurocb optimise --spark` as the README launches it, `.venv/bin/neurocb` with no venv
    activated: the `python3` on PATH is another interpreter (here one that cannot even start),
    PYSPARK_PYTHON unset; no Spark session of an earlier test left to reuse. Yields the folder of
    that `python3`."""
    pytest.importorskip("pyspark")
    from pyspark.sql import SparkSession

    other = tmp_path / "other-python"
    other.mkdir()
    (other / "python3").write_text("#!/bin/sh\necho 'not the Python neurocb runs in' >&2\nexit 1\n")
    (other / "python3").chmod(0o755)
    monkeypatch.setenv("PATH", f"{other}{os.pathsep}{os.environ['PATH']}")
    for name in ("PYSPARK_PYTHON", "PYSPARK_DRIVER_PYTHON"):
        monkeypatch.setenv(name, "")      # recorded as unset, so that what the run sets is undone
        monkeypatch.delenv(name)

    def stop():
        session = SparkSession.getActiveSession()
        if session is not None:
            session.stop()

    stop()
    yield other
    stop()


@pytest.mark.slow
def test_spark_trials_in_local_mode_complete(tmp_path, spark_launch):
    exp = write_experiment(tmp_path, n=4)
    result = optimise_layer(exp, "mf", runs_dir=tmp_path / "runs", spark="local[2]")
    assert os.environ["PYSPARK_PYTHON"] == os.environ["PYSPARK_DRIVER_PYTHON"] == sys.executable
    records = _records(result.run_dir)
    assert len(records) == 4 and all(r["status"] == "ok" for r in records)
    assert all(set(r["params"]) == {"cerebellum.populations.MF.d", "cerebellum.inputs.mossy.i_max"} for r in records)
    assert math.isfinite(result.best_loss) and (result.run_dir / "best.yaml").is_file()


@pytest.mark.slow
def test_spark_workers_that_cannot_run_neurocb_are_one_line_and_status_1(tmp_path, spark_launch, monkeypatch):
    """PYSPARK_PYTHON set by the user to a Python without neurocb (here PATH's `python3`): the
    workers are tried before any trial is handed to them, and the command ends in one line
    saying so, not a traceback ending 'There are no evaluation tasks'."""
    from typer.testing import CliRunner

    from neurocb.cli import app

    monkeypatch.setenv("PYSPARK_PYTHON", "python3")
    exp = write_experiment(tmp_path, n=3)
    res = CliRunner().invoke(app, ["optimise", str(exp), "--layer", "mf", "--spark", "local[1]",
                                   "--runs-dir", str(tmp_path / "runs")])
    assert res.exit_code == 1, res.output
    assert "Traceback" not in res.output + res.stderr and "evaluation tasks" not in res.stderr
    (line,) = [line for line in res.stderr.splitlines() if line.strip() and "━" not in line]   # beside the bar
    assert line.startswith("optimise mf: Spark's Python workers (python3) cannot run neurocb: "), res.stderr
    assert line.endswith(f"or unset it for this one, {sys.executable})")


def test_a_spark_failure_is_said_as_the_python_exception_inside_it():
    """Spark's errors quote the worker's traceback inside the Java one; the line kept is the
    worker's exception (what the user has to fix), else the first line."""
    from neurocb.optimise.study import _spark_message

    java = ("An error occurred while calling z:org.apache.spark.api.python.PythonRDD.collectAndServe.\n"
            ": org.apache.spark.SparkException: Job aborted due to stage failure: Task 0 in stage 0.0 failed\n"
            "org.apache.spark.api.python.PythonException: Traceback (most recent call last):\n"
            '  File "worker.py", line 1, in main\n'
            "ModuleNotFoundError: No module named 'neurocb'\n"
            "\tat org.apache.spark.api.python.BasePythonRunner.handlePythonException(PythonRunner.scala:1)\n"
            "Caused by: java.io.EOFException: end of stream\n")
    assert _spark_message(RuntimeError(java)) == "ModuleNotFoundError: No module named 'neurocb'"
    assert _spark_message(RuntimeError("Java gateway process exited\nbefore sending its port")) == \
        "Java gateway process exited"


def test_spark_without_pyspark_says_how_to_install(tmp_path, monkeypatch, experiment):
    from neurocb.optimise.study import StudyError

    monkeypatch.setitem(sys.modules, "pyspark", None)
    monkeypatch.setitem(sys.modules, "pyspark.sql", None)
    with pytest.raises(StudyError, match=r"pip install 'neurocb\[spark\]'"):
        optimise_layer(experiment, "mf", runs_dir=tmp_path, spark="local[2]", n_trials=1)


def test_same_seed_same_trials_and_same_best_yaml(tmp_path):
    exp = write_experiment(tmp_path, n=8)
    a = optimise_layer(exp, "mf", runs_dir=tmp_path / "a")
    b = optimise_layer(exp, "mf", runs_dir=tmp_path / "b")
    strip = lambda rs: [(r["params"], r["status"], r["loss"], r.get("terms")) for r in rs]  # noqa: E731
    assert strip(_records(a.run_dir)) == strip(_records(b.run_dir))
    assert (a.run_dir / "best.yaml").read_text() == (b.run_dir / "best.yaml").read_text()
    other = optimise_layer(exp, "mf", runs_dir=tmp_path / "c", overrides=["seed=4"])
    assert [r["params"] for r in _records(other.run_dir)] != [r["params"] for r in _records(a.run_dir)]


def _fake_objective(monkeypatch, best_d: float):
    """Score MF by (d − best_d)², so the searcher's task is known in advance."""
    def fake(experiment, layer, tests, backend="auto"):
        loss = (experiment.cerebellum.populations["MF"].d - best_d) ** 2
        return Objective({"O1_1": loss, "O1_2": 0.0}, {"O1_1": 1.0, "O1_2": 0.0})

    monkeypatch.setattr(layers, "evaluate_layer", fake)


def test_trial_0_is_the_starting_point_and_best_yaml_is_never_worse(tmp_path, monkeypatch):
    exp = write_experiment(tmp_path, n=6)
    start_d = load_experiment(exp).cerebellum.populations["MF"].d
    _fake_objective(monkeypatch, best_d=8.0)
    assert start_d != 8.0
    result = optimise_layer(exp, "mf", runs_dir=tmp_path / "runs")
    records = _records(result.run_dir)
    assert records[0]["tid"] == 0 and records[0]["start"] is True
    assert records[0]["params"] == result.baseline_params
    assert records[0]["params"]["cerebellum.populations.MF.d"] == start_d
    assert records[0]["loss"] == result.baseline["loss"] == (start_d - 8.0) ** 2
    assert not any(r.get("start") for r in records[1:]) and len(records) == 6
    assert result.best_loss == min(r["loss"] for r in records)
    best_d = read_overlay(result.run_dir / "best.yaml")["cerebellum.populations.MF.d"]
    assert (best_d - 8.0) ** 2 == result.best_loss <= (start_d - 8.0) ** 2   # the fake objective, recomputed
    if not result.start_is_best:
        assert result.best_searched == {"trial": result.best_trial, "loss": result.best_loss}
    metrics = json.loads((result.run_dir / "metrics.json").read_text())
    assert metrics["best_trial"] == result.best_trial and metrics["start_is_best"] == result.start_is_best


def test_a_study_that_finds_nothing_better_keeps_the_start_and_says_so(tmp_path, monkeypatch):
    exp = write_experiment(tmp_path, n=5)
    start_d = load_experiment(exp).cerebellum.populations["MF"].d
    _fake_objective(monkeypatch, best_d=start_d)                    # nothing can beat the start
    result = optimise_layer(exp, "mf", runs_dir=tmp_path / "runs")
    assert result.start_is_best and result.best_trial == 0 and result.best_loss == 0.0
    assert result.best_params == result.baseline_params
    assert result.best_searched["loss"] > 0 and result.best_searched["trial"] >= 1
    text = (result.run_dir / "best.yaml").read_text()
    doc = yaml.safe_load(text)
    assert doc["trial"] == 0 and doc["start_loss"] == 0.0 and "no searched trial beat the starting point" in doc["note"]
    assert text.splitlines()[1].startswith("# NOTE: no searched trial beat the starting point")
    assert read_overlay(result.run_dir / "best.yaml") == result.baseline_params
