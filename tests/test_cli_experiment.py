"""Experiment commands from the command line: overlays from the optimiser, stage reuse."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest
from budget import DEFORMABLE_TINY
from typer.testing import CliRunner

from neurocb.cli import app
from _script import NEUROCB

RADIAL = Path(__file__).resolve().parents[1] / "experiments" / "radial.yaml"
runner = CliRunner()


def test_babble_with_an_overlay_then_reuse(tmp_path):
    overlay = tmp_path / "best.yaml"
    overlay.write_text("kind: overlay\nexperiment: radial\nlayer: mf\nset:\n  babble.n_targets: 3\n")
    args = ["babble", str(RADIAL), "--overlay", str(overlay), "--set", "robot.camera.mode=ideal",
            "--runs-dir", str(tmp_path / "runs")]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    (run_dir,) = (tmp_path / "runs" / "radial").glob("*-babble")
    assert json.loads((run_dir / "metrics.json").read_text())["targets"] == 3
    twice = runner.invoke(app, args)
    assert twice.exit_code == 0 and "babble: reusing" in twice.output, twice.output
    forced = runner.invoke(app, [*args, "--force", "babble"])
    assert forced.exit_code == 0 and len(list((tmp_path / "runs" / "radial").glob("*-babble*"))) == 2
    again = runner.invoke(app, ["train", *args[1:], "--stage", "dm"])
    assert again.exit_code == 0, again.output
    assert "babble: reusing" in again.output


def test_a_broken_overlay_is_one_clear_error(tmp_path):
    overlay = tmp_path / "best.yaml"
    overlay.write_text("kind: overlay\nset: [1, 2]\n")
    result = runner.invoke(app, ["babble", str(RADIAL), "--overlay", str(overlay), "--runs-dir", str(tmp_path)])
    assert result.exit_code == 2
    assert str(overlay) in result.stderr and "Traceback" not in result.output


def test_a_sweep_runs_each_point_through_the_cached_pipeline_and_tabulates_it(tmp_path):
    """Two dead times on the tiny budget: one radial run per point (babbling, DM, CB, test each),
    a sweep run with a table whose rows point at them, and a figure; a second sweep reuses all."""
    from budget import TINY

    args = ["eval", "radial", str(RADIAL), "--runs-dir", str(tmp_path), "--jobs", "1",
            "--sweep", "robot.sensors.dead_time_cycles=1,3", *[a for kv in TINY for a in ("--set", kv)]]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    (sweep_dir,) = (tmp_path / "radial").glob("*-sweep")
    rows = json.loads((sweep_dir / "metrics.json").read_text())["rows"]
    assert [r["value"] for r in rows] == [1, 3] and rows[0]["run"] != rows[1]["run"]
    assert [r["latency_cycles"] for r in rows] == [4, 6]
    for row in rows:
        config = (sweep_dir.parent / row["run"] / "config.yaml").read_text()
        assert f"dead_time_cycles: {row['value']}" in config
    table = (sweep_dir / "sweep.md").read_text()
    assert table.startswith("| robot.sensors.dead_time_cycles | DM | DM+CB |") and len(table.splitlines()) == 4
    assert (sweep_dir / "figures" / "sweep.png").stat().st_size > 10_000
    again = runner.invoke(app, args)
    assert again.exit_code == 0 and again.output.count("reusing") >= 8, again.output


def test_a_malformed_sweep_is_one_clear_error(tmp_path):
    result = runner.invoke(app, ["eval", "radial", str(RADIAL), "--runs-dir", str(tmp_path), "--sweep", "seed"])
    assert result.exit_code == 2 and "FIELD=V1,V2" in result.stderr and "Traceback" not in result.output


def test_a_sweep_point_the_control_law_cannot_design_fails_before_anything_runs(tmp_path):
    result = runner.invoke(app, ["eval", "radial", str(RADIAL), "--runs-dir", str(tmp_path), "--set", "cb.integral_gain=null",
                                 "--sweep", "robot.sensors.dead_time_cycles=3,7"])
    assert result.exit_code != 0 and "dead_time_cycles=7" in result.output + result.stderr
    assert not (tmp_path / "radial").exists() or not any((tmp_path / "radial").iterdir())


def test_force_with_an_unknown_stage_lists_the_stages(tmp_path):
    result = runner.invoke(app, ["eval", "radial", str(RADIAL), "--force", "bable", "--runs-dir", str(tmp_path)])
    assert result.exit_code == 2
    assert "--force: no stage 'bable'; the stages are babble, dm, cb, cb-golgi" in result.stderr
    assert "Traceback" not in result.output and not (tmp_path / "radial").exists()


def test_inspect_shows_what_each_stage_of_an_experiment_measured(tmp_path):
    """`inspect` on each of a radial experiment's runs, named relative to --runs-dir: the figures
    its metrics.json holds, as the command that ran it printed them."""
    from budget import TINY

    runs = tmp_path / "runs"
    result = runner.invoke(app, ["eval", "radial", str(RADIAL), "--runs-dir", str(runs), "--jobs", "1",
                                 *[a for kv in TINY for a in ("--set", kv)]], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    shown = {}
    for stage in ("babble", "dm", "cb", "radial"):
        (run_dir,) = (runs / "radial").glob(f"*-{stage}")
        res = runner.invoke(app, ["inspect", f"radial/{run_dir.name}", "--runs-dir", str(runs)], env={"COLUMNS": "200"})
        assert res.exit_code == 0, res.output
        shown[stage] = (json.loads((run_dir / "metrics.json").read_text()), res.output)
    babble, text = shown["babble"]
    assert f"babbling: {babble['targets']} targets, {babble['cycles']} control cycles" in text
    dm, text = shown["dm"]
    assert f"DM trained on {dm['samples']} samples" in text and f"mean {dm['map_check']['mean_deg']:.1f}°" in text
    cb, text = shown["cb"]
    assert ", ".join(f"{x:.1f}" for x in cb["e_pred_by_repetition_deg"]) in text
    window = f"over {cb['rates_over']['what']}" if cb.get("rates_over") else "during training"
    assert f"firing rates {window}" in text and f"mean {cb['rates']['DCN']['mean_hz']:.3g}" in text
    radial, text = shown["radial"]
    over = (radial.get("rates_over") or {}).get("cerebellum_test")
    window = f"over {over['what']}" if over else "during the test"
    assert "radial reaching, per direction" in text and f"firing rates {window}" in text
    assert f"mean {radial['rates']['cerebellum_test']['PC']['mean_hz']:.3g}" in text
    share = radial["cerebellum_share"]
    assert (f"better in {share['max_deviation']['directions_better']} of 2 directions by max deviation, "
            f"{share['execution_time']['directions_better']} of 2 by execution time") in " ".join(text.split())
    # the per-direction table, row for row as `eval radial` printed it at the end of the test
    printed = result.output.splitlines()
    start = next(i for i, line in enumerate(printed) if "radial reaching, per direction" in line)
    rows = [line for line in printed[start:] if line.lstrip("│ ").split(" ")[0] in ("0°", "180°", "mean")][:3]
    assert len(rows) == 3 and all(row in text.splitlines() for row in rows), (rows, text)


def test_force_help_names_every_stage():
    from neurocb.cli.experiment import STAGES_HELP
    from neurocb.protocols.pipeline import stage_names

    named = [w.strip(",;:()") for w in STAGES_HELP.split()]
    assert [s for s in named if s in stage_names()] == list(stage_names())
    res = runner.invoke(app, ["eval", "radial", "--help"], env={"COLUMNS": "200"})
    assert all(stage in res.output for stage in stage_names())
    top = runner.invoke(app, ["--help"], env={"COLUMNS": "200"})
    assert all(f"{stage} (" in top.output for stage in ("babble", "dm", "cb", "radial"))


DEFORMABLE = RADIAL.parent / "deformable.yaml"


def _tiny(root: Path, budget=DEFORMABLE_TINY) -> list[str]:
    return [str(DEFORMABLE), "--runs-dir", str(root), *[a for kv in budget for a in ("--set", kv)]]


def test_babble_train_and_eval_deformable_share_the_cached_stages(tmp_path):
    """`neurocb babble` and `train --stage cb` on the deformable experiment, then `eval deformable`
    reuses them and runs only its test; a second `eval deformable` reuses everything."""
    assert runner.invoke(app, ["babble", *_tiny(tmp_path)]).exit_code == 0
    trained = runner.invoke(app, ["train", *_tiny(tmp_path), "--stage", "cb"])
    assert trained.exit_code == 0 and "cerebellum trained on 3 reaches" in trained.output, trained.output
    first = runner.invoke(app, ["eval", "deformable", *_tiny(tmp_path)])
    assert first.exit_code == 0, first.output
    assert "reused: babble, dm, cb; ran: deformable" in first.output.replace("\n", " ")
    squeezed = "".join(first.output.split())
    assert "DM+CB:" in squeezed and "(paper:10of10,<4mm)" in squeezed and "(paper:3of10,≈7mm)" in squeezed
    again = runner.invoke(app, ["eval", "deformable", *_tiny(tmp_path)])
    assert again.exit_code == 0 and "ran: nothing" in again.output, again.output


def test_targets_the_reachable_set_cannot_space_are_one_clear_failure(tmp_path):
    result = runner.invoke(app, ["eval", "deformable", *_tiny(tmp_path, [*DEFORMABLE_TINY, "deformable.min_spacing_m=0.5"])])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "TargetSpacingError" in result.stderr and "not 500.0 mm (deformable.min_spacing_m" in result.stderr


@pytest.mark.slow
@pytest.mark.skipif(NEUROCB is None, reason="console script not installed")
def test_ctrl_c_in_the_deformable_test_then_resume_gives_the_uninterrupted_numbers(tmp_path):
    """Ctrl-C while the deformable test runs: exit status 130, the test marked interrupted and the
    stages before it completed; the next `eval deformable` reuses them, redoes the test alone and
    writes the metrics of a run never interrupted, byte for byte."""
    budget = [*DEFORMABLE_TINY, "reach.timeout_s=3", "deformable.targets=6", "deformable.min_spacing_m=0.005",
              "reach.tolerance_m=0.0024"]   # under half the spacing: a reach starts within it of the last target
    clean = subprocess.run([NEUROCB, "eval", "deformable", *_tiny(tmp_path / "clean", budget)],
                           capture_output=True, text=True, timeout=600)
    assert clean.returncode == 0, clean.stderr
    (reference,) = (tmp_path / "clean" / "deformable").glob("*-deformable")
    root = tmp_path / "cut"
    proc = subprocess.Popen([NEUROCB, "eval", "deformable", *_tiny(root, budget)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and not list(root.glob("deformable/*-deformable/log.mcap")):
        time.sleep(0.05)
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err, err
    statuses = {json.loads(f.read_text())["stage"]: json.loads(f.read_text())["status"]
                for f in root.glob("deformable/*/run.json")}
    assert statuses == {"babble": "completed", "dm": "completed", "cb": "completed", "deformable": "interrupted"}
    again = subprocess.run([NEUROCB, "eval", "deformable", *_tiny(root, budget)], capture_output=True, text=True,
                           timeout=600)
    assert again.returncode == 0, again.stderr
    assert all(f"{s}: reusing" in again.stdout for s in ("babble", "dm", "cb")) and "deformable: running" in again.stdout
    done = [d for d in root.glob("deformable/*-deformable") if json.loads((d / "run.json").read_text())["status"] == "completed"]
    assert (done[0] / "metrics.json").read_bytes() == (reference / "metrics.json").read_bytes()
