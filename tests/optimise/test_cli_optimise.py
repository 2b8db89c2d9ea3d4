"""`neurocb optimise` as a user meets it: tables, the DCN message, argument errors."""

from __future__ import annotations

from typer.testing import CliRunner

from neurocb.cli import app

from .conftest import write_experiment

runner = CliRunner()


def test_layer_mf_prints_best_parameters_terms_and_paper_targets(tmp_path):
    exp = write_experiment(tmp_path, n=3)
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path / "runs")])
    assert res.exit_code == 0, res.output
    for text in ("best hyperparameters", "cerebellum.inputs.mossy.i_max", "O1¹", "O1²", "MF max (Hz)", "best.yaml"):
        assert text in res.output
    again = runner.invoke(app, ["optimise", str(exp), "--layer", "mf", "--runs-dir", str(tmp_path / "runs")])
    assert again.exit_code == 0 and "already optimised" in again.output


def test_layer_dcn_says_it_needs_the_reach_loop(tmp_path):
    exp = write_experiment(tmp_path, extra="\n  dcn:\n    space: {cerebellum.projections.MF_DCN.w_init: [uniform, 1, 15]}\n"
                                           "    n_trials: 2\n")
    res = runner.invoke(app, ["optimise", str(exp), "--layer", "dcn", "--runs-dir", str(tmp_path / "runs")])
    assert res.exit_code == 1
    assert "needs the cerebellum reach loop (issue 5); not yet available" in res.output


def test_all_runs_the_configured_stages_then_stops_at_dcn(tmp_path):
    exp = write_experiment(tmp_path, n=2, stages="mf,gc", extra="\n  dcn:\n    space: {cerebellum.projections.MF_DCN.w_init: "
                                                                "[uniform, 1, 15]}\n    n_trials: 2\n")
    res = runner.invoke(app, ["optimise", str(exp), "--all", "--trials", "2", "--runs-dir", str(tmp_path / "runs")])
    assert res.exit_code == 1
    assert "mf: best hyperparameters" in res.output and "gc: best hyperparameters" in res.output
    assert "reach loop" in res.output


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
