"""The analysis scripts behind docs/cerebellum.md run end to end on a tiny budget."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from budget import TINY
from lone_neuron import euler_spikes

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


def test_the_adapt_table_reads_each_seed_s_newest_run_and_averages_the_curves_over_seeds(tmp_path, capsys):
    import json

    import yaml

    table = _script("adapt_table")
    labels = ("DM+CB", "PF frozen at onset", "all plasticity frozen at onset", "ideal adaptive")
    summary = {"recovery": 0.5, "aftereffect_m": 2e-3, "savings_ratio": 0.6}

    def run(name, seed, kind, gain_mm, pe):
        passes = [("baseline", 0), ("perturbation", 0)]
        metrics = {
            "perturbation": {"kind": kind},
            "conditions": {label: {"summary": summary,
                                   "by_pass": [{"block": b, "pass": k, "max_deviation_m": 5e-3, "prediction_error_rms": pe}
                                               for b, k in passes]} for label in labels},
            "comparison": {"end_straighter_than_pf_frozen": 0.25, "perturbation_mean_vs_pf_frozen": 0.03,
                           "recovery_share_of_ideal": 0.8,
                           "gain_by_pass": {label: [{"block": "baseline", "pass": 0, "gain_m": 0.0},
                                                    {"block": "perturbation", "pass": 0, "gain_m": gain_mm / 1e3}]
                                            for label in labels[1:3]}},
            "layer_checks": {"gc_active_fraction": 0.06, "pc_gain_hz_per_mv_ms": 12.0, "pc_gain_residual_hz": 0.5,
                             "pc_rate_monotonic": True, "io_rate_hz": 4.0, "dcn_modulation_by_pc": 0.6},
        }
        d = tmp_path / name
        d.mkdir()
        (d / "metrics.json").write_text(json.dumps(metrics))
        (d / "config.yaml").write_text(yaml.safe_dump({"seed": seed}))

    run("20260101-000000-adapt", 0, "pose_rotation", 9.0, 0.1)   # older: replaced by the next
    run("20260101-000001-adapt", 0, "pose_rotation", 1.0, 1.0)
    run("20260101-000002-adapt", 1, "pose_rotation", 3.0, 2.0)
    run("20260101-000003-adapt", 0, "none", 0.0, 1.0)
    runs = table.newest_runs(tmp_path)
    assert sorted(runs) == [("none", 0), ("pose_rotation", 0), ("pose_rotation", 1)]
    rows = table.bars(runs)
    assert rows[2] == "| 0 | 0.50 / 0.50 / 0.50 / 0.50 | 25 % | 2.0 / 2.0 | 0.60 | 0.80 | 3 % |", rows[2]
    assert rows[3].endswith("| 0.80 | – |"), rows[3]
    curves = table.curves(runs, "pose_rotation")
    # gains of 1 and 3 mm over the two seeds: mean 2, standard error sd/√2 = 1.41/1.41 = 1
    assert "| intact's gain over PF frozen at onset (mm) | +0.00 ± 0.00 | +2.00 ± 1.00 |" in curves
    assert "| prediction error, DM+CB | 1.50 ± 0.50 | 1.50 ± 0.50 |" in curves
    assert table.layers(runs)[2] == "| 0 | 6.0 % | 12.00 | 0.50 | True | 4.00 | 0.60 |"


def test_the_fi_curve_is_a_lone_neurons_steady_rate_and_the_papers_purkinje_staircase():
    fi = _script("fi_curve")
    rs = dict(a=0.02, b=0.2, c=-65.0, d=8.0, v0=-65.0)
    currents = [0.0, 4.0, 10.0, 20.0]
    got = fi.rates_hz(rs["a"], rs["b"], rs["c"], rs["d"], rs["v0"], currents)
    settle, count = 500, 2000                                # fi_curve's defaults
    expected = [((euler_spikes(rs, np.full(settle + count, i), v0=rs["v0"]) >= settle).sum() * 1000.0 / count)
                for i in currents]
    assert got == pytest.approx(expected, abs=1.0)          # within one spike of 2 s
    assert got[0] == 0 and got[1] < got[2] < got[3]
    # docs/cerebellum.md's table of the paper's PC (a 1.74, b 1.24, c -59, d 6): silent to
    # -51.7, 24.5 Hz at -51.6, then locked to 1000/k Hz (here k = 3) by the 1 ms steps
    pc = fi.rates_hz(1.74, 1.24, -59.0, 6.0, -65.0, [-51.7, -51.6, -30.0])
    assert pc[0] == 0 and pc[1] == pytest.approx(24.5, abs=0.5) and pc[2] == pytest.approx(1000 / 3, abs=0.5)


def test_climbing_balance_sums_the_rules_two_terms_by_the_cycle_of_the_reach(tmp_path):
    """On the tiny budget: with ltd 0 nothing is depressed in any window and potentiation is not;
    the totals row is the windows' sum."""
    sets = [arg for kv in [*TINY, "cerebellum.plasticity.pf_climbing.ltd=0"] for arg in ("--set", kv)]
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "climbing_balance.py"),
                           str(ROOT / "experiments" / "radial_cortex.yaml"), "--runs-dir", str(tmp_path), *sets],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    table = done.stdout[done.stdout.index("cycles of the reach"):].splitlines()[1:]
    rows = [line.split() for line in table if line.strip()]
    windows, total = rows[:-1], rows[-1]
    assert len(windows) == 5 and total[0] == "all"
    assert all(float(r[2]) == 0.0 for r in rows) and float(total[1]) > 0
    assert sum(float(r[1]) for r in windows) == pytest.approx(float(total[1]), rel=1e-3)
