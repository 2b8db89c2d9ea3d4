"""The analysis scripts behind docs/cerebellum.md run end to end on a tiny budget."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from budget import TINY

ROOT = Path(__file__).resolve().parents[2]


def test_the_probe_measures_a_correlation_and_live_nuclei(tmp_path):
    import re

    sets = [arg for kv in TINY for arg in ("--set", kv)]
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "probe_cerebellum.py"), "--runs-dir", str(tmp_path),
                           *sets], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    found = re.search(r"correlation .*?: ([+-]\d\.\d\d); .* DCN mean rate (\d+) Hz", done.stdout)
    assert found, done.stdout
    assert -1.0 <= float(found.group(1)) <= 1.0 and int(found.group(2)) > 0, done.stdout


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
    import re

    # docs/robot.md's measurements of the slack cord: its settled centroid 12.4 mm from the
    # taut-string model on average, a lag of at most 3.8 mm, 3.3 s to settle within 1 mm
    gap = float(re.search(r"taut-string model over 5 x 5 poses: mean ([\d.]+) mm", done.stdout).group(1))
    lag = float(re.search(r"during the move: max ([\d.]+) mm", done.stdout).group(1))
    assert 8.0 <= gap <= 17.0 and 0.5 <= lag <= 6.0, done.stdout
    assert "within 1 mm not within 1 s" in done.stdout, done.stdout


def test_the_radial_table_judges_the_ideal_model_by_the_same_bars(tmp_path, capsys):
    import json

    import yaml

    table = _script("radial_table")

    def condition(devs_mm, times_s):
        rows = [{"success": 1.0, "max_deviation_m": d / 1000, "execution_time_s": t, "where_max_deviation": 0.5}
                for d, t in zip(devs_mm, times_s)]
        mean = {k: sum(r[k] for r in rows) / len(rows) for k in ("max_deviation_m", "execution_time_s")}
        return {"per_direction": rows, "mean": {**mean, "success": 1.0}}

    conditions = {"DM": condition([4, 4, 4, 4], [3, 3, 3, 3]), "DM+CB": condition([3, 3, 3, 3], [2, 2, 2, 2]),
                  "CB lesioned": condition([8, 8, 8, 8], [2, 2, 2, 2]),
                  "ideal model": condition([2, 2, 2, 5], [2, 2, 1, 1])}
    run = tmp_path / "20260101-000000-radial"
    run.mkdir()
    (run / "metrics.json").write_text(json.dumps({"conditions": conditions}))
    (run / "config.yaml").write_text(yaml.safe_dump({"seed": 7, "robot": {"sensors": {"dead_time_cycles": 3}}}))
    table.bound(list(table.rows(tmp_path)))
    row = capsys.readouterr().out.splitlines()[2]
    # ideal mean 2.75 mm / 1.5 s: against the lesion (8 mm / 2 s) 66 % straighter in 4 directions and
    # 25 % faster in 2; against DM (4 mm / 3 s) 31 % straighter in 3, 50 % faster in 4; DM + CB's
    # 3 mm is 9 % above the ideal model's 2.75
    assert row == ("| 7 | 3 | 2.8 mm / 1.50 s | +66 % (4) / +25 % (2) | +31 % (3) / +50 % (4) | +9 % |"), row
