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


def _script(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readout_capacity_scores_held_out_reaches():
    import numpy as np

    capacity = _script("readout_capacity")
    rng = np.random.default_rng(0)
    reach_of = np.repeat(np.arange(8), 50)
    x = rng.normal(size=(400, 5))
    exact = x @ rng.normal(size=(5, 2)) + 0.3
    assert capacity.held_out_rms(x, exact, reach_of, 1e-6) < 1e-4
    noise = rng.normal(size=(400, 2))
    # features that carry nothing: the held-out error is the target's own RMS, no better
    assert capacity.held_out_rms(x, noise, reach_of, 1e-6) >= 0.95 * np.sqrt((noise ** 2).sum(axis=1).mean())


def test_readout_capacity_runs_on_a_cb_stage(tmp_path):
    from neurocb.config import load_config
    from neurocb.protocols import pipeline as pl
    from neurocb.protocols.stages import Pipeline

    p = Pipeline(load_config(ROOT / "experiments" / "radial.yaml", TINY), root=tmp_path)
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "readout_capacity.py"), str(pl.cb_stage(p))],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "weights trained" in done.stdout
    assert {"MF", "GC", "PC", "DCN", "MF + GC"} <= {line.split("  ")[0].strip() for line in done.stdout.splitlines()[1:]}


def test_the_deformable_object_script_measures_the_cord():
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "deformable_object.py"), "--after", "1"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "taut-string model" in done.stdout and "settles within 1 mm" in done.stdout, done.stdout
