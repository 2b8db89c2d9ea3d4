"""Experiment commands from the command line: overlays from the optimiser, stage reuse."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from neurocb.cli import app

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
    again = runner.invoke(app, ["train", *args[1:], "--stage", "dm"])
    assert again.exit_code == 0, again.output
    assert "babble: reusing" in again.output


def test_a_broken_overlay_is_one_clear_error(tmp_path):
    overlay = tmp_path / "best.yaml"
    overlay.write_text("kind: overlay\nset: [1, 2]\n")
    result = runner.invoke(app, ["babble", str(RADIAL), "--overlay", str(overlay), "--runs-dir", str(tmp_path)])
    assert result.exit_code == 2
    assert str(overlay) in result.stderr and "Traceback" not in result.output
