"""`neurocb optimise` as a user meets it: tables, the DCN stage, argument errors."""

from __future__ import annotations

import yaml
from typer.testing import CliRunner

from neurocb.cli import app

from .conftest import TINY_REACH, write_experiment

runner = CliRunner()


def test_layer_mf_prints_best_parameters_terms_and_paper_targets(tmp_path):
    exp = write_experiment(tmp_path, n=3)
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path / "runs")])
    assert res.exit_code == 0, res.output
    for text in ("best hyperparameters", "cerebellum.inputs.mossy.i_max", "O1¹", "O1²", "MF max (Hz)", "best.yaml"):
        assert text in res.output
    again = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path / "runs")])
    assert again.exit_code == 0 and "already optimised" in again.output


def test_layer_dcn_runs_simulated_reaches_and_prints_f4(tmp_path):
    exp = write_experiment(tmp_path, stages="dcn")
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "dcn", "--runs-dir", str(tmp_path / "runs"),
                              *[a for s in TINY_REACH for a in ("--set", s)]])
    assert res.exit_code == 0, res.output
    for text in ("dcn: best hyperparameters", "cerebellum.projections.MF_DCN.w_init", "O4¹", "O4⁶",
                 "DCN max (Hz)", "e_pred, last repeat", "best.yaml"):
        assert text in res.output


def test_all_runs_every_configured_stage_in_order_through_dcn(tmp_path):
    exp = write_experiment(tmp_path, n=2, stages="mf,gc,pc,dcn")
    res = runner.invoke(app, ["optimise", str(exp), "--all", "--trials", "2", "--runs-dir", str(tmp_path / "runs"),
                              *[a for s in TINY_REACH for a in ("--set", s)]])
    assert res.exit_code == 0, res.output
    heads = [res.output.index(f"{name}: best hyperparameters") for name in ("mf", "gc", "pc", "dcn")]
    assert heads == sorted(heads)
    frozen = yaml.safe_load(next((tmp_path / "runs" / "tiny").glob("*optimise-dcn/run.json")).read_text())
    assert len(frozen["metadata"]["overlays"]) == 3                 # MF, GC and PC winners frozen


def test_layer_and_all_are_exclusive_and_layer_names_checked(tmp_path):
    exp = write_experiment(tmp_path)
    assert runner.invoke(app, ["optimise", str(exp)]).exit_code == 2
    assert runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--all"]).exit_code == 2
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "io"])
    assert res.exit_code == 2 and "expected one of mf, gc, pc, dcn" in res.output


def test_unconfigured_stage_and_bad_config_are_one_line_errors(tmp_path):
    exp = write_experiment(tmp_path)
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "pc", "--runs-dir", str(tmp_path)])
    assert res.exit_code == 1 and "no optimise.pc section" in res.output
    exp.write_text(exp.read_text().replace("n_test: 3", "n_tests: 3"))
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path)])
    assert res.exit_code == 2 and "optimise.mf.n_tests: unknown field" in res.output


def test_the_start_is_compared_and_a_study_that_found_nothing_better_warns(tmp_path, monkeypatch):
    from neurocb.optimise import layers, load_experiment
    from neurocb.optimise.objectives import Objective

    exp = write_experiment(tmp_path, n=4)
    start_d = load_experiment(exp).cerebellum.populations["MF"].d
    best_d = {"d": start_d}

    def fake(experiment, layer, tests, backend="auto"):
        loss = (experiment.cerebellum.populations["MF"].d - best_d["d"]) ** 2 + 1.0
        return Objective({"O1_1": loss, "O1_2": 0.0}, {"O1_1": 1.0, "O1_2": 0.0})

    monkeypatch.setattr(layers, "evaluate_layer", fake)
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path / "a")])
    assert res.exit_code == 0, res.output
    assert "f at the starting point (trial 0) 1;" in res.output and "best of 3 searched trials:" in res.output
    assert "best.yaml = the starting point (trial 0)" in res.output
    assert "warning: optimise mf: no searched trial beat the starting point" in " ".join(res.output.split())
    best_d["d"] = 8.0 if start_d != 8.0 else 9.0                     # now the search can win
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path / "b")])
    assert res.exit_code == 0, res.output
    assert "warning" not in res.output and "below the start" in res.output
