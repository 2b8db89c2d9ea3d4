"""The analysis scripts behind docs/cerebellum.md run end to end on a tiny budget."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from budget import TINY

ROOT = Path(__file__).resolve().parents[2]


def test_the_analysis_scripts_run(tmp_path):
    sets = [arg for kv in TINY for arg in ("--set", kv)]
    for script, expected in (("probe_cerebellum.py", "correlation"),):
        done = subprocess.run([sys.executable, str(ROOT / "scripts" / script), "--runs-dir", str(tmp_path), *sets],
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        assert expected in done.stdout and "mean" in done.stdout, done.stdout


def test_the_deformable_object_script_measures_the_cord():
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "deformable_object.py"), "--after", "1"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "taut-string model" in done.stdout and "settles within 1 mm" in done.stdout, done.stdout
