"""`neurocb eval adapt` from the command line (docs/adaptation.md): an experiment of another task is
one clear error, and the tiny adaptation experiment end to end writes the blocks, every
condition's reaches in the plan's order and figures, its reaches judged on the path the
perturbed camera reports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from budget import TINY
from typer.testing import CliRunner

from neurocb.cli import app

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"
ADAPT = EXPERIMENTS / "adapt.yaml"
runner = CliRunner()

TINY_ADAPT = [*TINY, "adapt.perturbation_passes=2"]
"""The tiny radial budget (2 directions, 0.5 s reaches), one pass per block, two perturbed."""
BLOCKS = [("baseline", 1), ("perturbation", 2), ("washout", 1), ("reexposure", 1)]


@pytest.mark.parametrize("task", ["radial", "deformable"])
def test_eval_adapt_refuses_an_experiment_of_another_task_in_one_line(tmp_path, task):
    result = runner.invoke(app, ["eval", "adapt", str(EXPERIMENTS / f"{task}.yaml"), "--runs-dir", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f"task: {task}" in lines[0], result.stderr
    assert "eval adapt runs an experiment with task: adapt" in lines[0] and f"eval {task} runs this one" in lines[0]
    assert not any(tmp_path.iterdir()), "nothing may run"


def _run(root: Path, *extra: str):
    args = ["eval", "adapt", str(ADAPT), "--runs-dir", str(root), *[a for kv in [*TINY_ADAPT, *extra]
                                                                   for a in ("--set", kv)]]
    result = runner.invoke(app, args, env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    runs = sorted((root / "adapt").glob("*-adapt*"), key=lambda d: d.stat().st_mtime)
    return result.output, runs[-1]


def _deviation(path, target):
    """Largest distance of `path` from the straight line from its first point to `target`."""
    d = target - path[0]
    rel = path - path[0]
    return float(np.abs(d[0] * rel[:, 1] - d[1] * rel[:, 0]).max() / np.linalg.norm(d))


@pytest.mark.slow
def test_eval_adapt_end_to_end_on_the_tiny_budget(tmp_path):
    output, run_dir = _run(tmp_path)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    n = 2
    expected_blocks, first = [], 0
    for name, passes in BLOCKS:
        expected_blocks.append({"name": name, "first": first, "last": first + n * passes - 1})
        first += n * passes
    assert metrics["blocks"] == expected_blocks
    order = [name for name, passes in BLOCKS for _ in range(n * passes)]

    labels = list(metrics["conditions"])
    assert labels[0] == "DM+CB"
    for part in ("PF frozen", "MF→DCN frozen", "all plasticity frozen", "lesioned", "ideal"):
        assert sum(part in label for label in labels) == 1, (part, labels)
    pf = next(label for label in labels if "PF frozen" in label)
    mf = next(label for label in labels if "MF→DCN frozen" in label)
    every = next(label for label in labels if "all plasticity frozen" in label)

    conditions = metrics["conditions"]
    directions = [r["direction"] for r in conditions["DM+CB"]["reaches"]]
    for label, c in conditions.items():
        reaches = c["reaches"]
        assert [r["block"] for r in reaches] == order, label
        assert [r["direction"] for r in reaches] == directions, f"{label}: every condition meets the same plan"
        for r in reaches:
            assert {"block", "direction", "max_deviation_m", "signed_deviation_m", "execution_time_s"} <= set(r)
            assert r["max_deviation_m"] >= 0 and abs(r["signed_deviation_m"]) == pytest.approx(r["max_deviation_m"])
            assert (r["execution_time_s"] is None) == (not r["reached"]), r
        baseline = [r["max_deviation_m"] for r in reaches if r["block"] == "baseline"]
        assert c["summary"]["baseline_m"] == pytest.approx(np.mean(baseline)), label
    for k in range(0, len(directions), n):
        assert sorted(directions[k:k + n]) == list(range(n))

    intact = conditions["DM+CB"]["reaches"]
    onset = expected_blocks[1]["first"]
    for label in (pf, mf, every):
        reaches = conditions[label]["reaches"]
        assert reaches[:onset] == intact[:onset], f"{label}: the same network as DM+CB until the onset"
        assert reaches[onset:] != intact[onset:], f"{label}: freezing at the onset must change what follows"
    gains = metrics["comparison"]["gain_by_pass"]
    assert set(gains) == {pf, every}
    for label, rows in gains.items():
        assert rows[0] == {"block": "baseline", "pass": 0, "gain_m": 0.0}, label
        here = [r["max_deviation_m"] for r in conditions[label]["reaches"]]
        perturbed = [i for i, r in enumerate(intact) if r["block"] == "perturbation"][:n]
        assert rows[1]["gain_m"] == pytest.approx(np.mean([here[i] - intact[i]["max_deviation_m"] for i in perturbed]))
    for label, c in conditions.items():
        assert [r["block"] for r in c["by_pass"]][0] == "baseline", label
        assert c["by_pass"][0]["max_deviation_m"] == pytest.approx(c["summary"]["baseline_m"]), label

    spec = metrics["perturbation"]
    assert spec["kind"] == "pose_rotation" and spec["degrees"] == 40.0
    lo, hi = spec["elbow_range_rad"]
    assert lo < hi
    centre, targets = np.array(metrics["centre_m"]), np.array(metrics["targets_m"])
    with np.load(run_dir / "adapt.npz") as arrays:
        for i, r in enumerate(intact):
            truth, q, seen = (arrays[f"DM+CB/{i}/{k}"] for k in ("x_true", "q", "x_perceived"))
            if r["block"] in ("perturbation", "reexposure"):
                phi = np.deg2rad(40.0 * np.clip((2 * q[:, 1] - lo - hi) / (hi - lo), -1, 1))
                d = np.diff(truth, axis=0)  # each step turned by the angle of the pose it ends in
                steps = np.column_stack((np.cos(phi[1:]) * d[:, 0] - np.sin(phi[1:]) * d[:, 1],
                                         np.sin(phi[1:]) * d[:, 0] + np.cos(phi[1:]) * d[:, 1]))
                rotated = truth[0] + np.vstack((np.zeros(2), np.cumsum(steps, axis=0)))
                np.testing.assert_allclose(seen, rotated, atol=1e-12)
                np.testing.assert_allclose(truth[0], centre, atol=2e-3)
                assert np.abs(seen - truth).max() > 1e-4, "the perturbation must show"
            else:
                np.testing.assert_array_equal(seen, truth)
            assert r["max_deviation_m"] == pytest.approx(_deviation(seen, targets[r["direction"]]), rel=1e-9)
    for name in ("adapt_curves.png", "adapt_signed.png"):
        assert (run_dir / "figures" / name).stat().st_size > 10_000
    assert "adaptation (pose_rotation 40°)" in output
    checks = metrics["layer_checks"]  # the trained network's, from its CB stage
    for key in ("gc_active_fraction", "pc_gain_hz_per_mv_ms", "pc_gain_residual_hz", "io_rate_hz",
                "dcn_modulation_by_pc"):
        assert np.isfinite(checks[key]), key
    assert 0 <= checks["gc_active_fraction"] <= 1 and checks["io_rate_hz"] >= 0

    # no perturbation: only the test reruns, and the reaches before the onset cannot tell
    output, quiet_dir = _run(tmp_path, "adapt.perturbation.kind=none")
    assert all(f"{stage}: reusing" in output for stage in ("babble", "dm", "cb")), output
    assert quiet_dir != run_dir
    quiet = json.loads((quiet_dir / "metrics.json").read_text())
    assert quiet["perturbation"] == {"kind": "none", "degrees": 40.0}
    assert quiet["blocks"] == metrics["blocks"]
    for label in labels:
        assert quiet["conditions"][label]["reaches"][:onset] == conditions[label]["reaches"][:onset], label
    assert quiet["conditions"]["DM+CB"]["reaches"][onset:] != intact[onset:]
    with np.load(quiet_dir / "adapt.npz") as arrays:
        for i in range(len(order)):
            np.testing.assert_array_equal(arrays[f"DM+CB/{i}/x_perceived"], arrays[f"DM+CB/{i}/x_true"])
    assert "adaptation (no perturbation)" in output
