"""The analysis scripts behind docs/cerebellum.md: the ideal forward model learns what it should,
and both scripts run end to end on a tiny budget."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np

from neurocb.models.smith import SmithPredictor

from budget import TINY

ROOT = Path(__file__).resolve().parents[2]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_ideal_forward_model_recalls_the_velocity_sensed_tau_cycles_after_a_state():
    """Inside the real SmithPredictor, on reaches whose sensed velocity is a known function of the
    joint state τ cycles earlier, each reach teaches the memory that function (rate 1). The second
    reach runs while the memory predicts, so the model must add its own due prediction back to
    the predictor's error to recover what was sensed."""
    tau, s_ref = 2, 0.05
    model = _load("ideal_forward_model").MemoryForwardModel(tau, rate=1.0, k=1)
    predictor = SmithPredictor(model, tau, s_ref)

    def reach(states, law):
        for t, q in enumerate(states):
            sensed = law(states[t - tau]) if t >= tau else np.zeros(2)
            predictor.correct(type("Obs", (), {"q": q, "v": s_ref * sensed})(), np.array([1.0, 0.0]))
        predictor.reset()  # the next reach begins: the memory learns from this one

    first = [np.array([0.01 * t, -0.02 * t]) for t in range(30)]
    reach(first, lambda q: np.array([np.sin(10 * q[0]), q[1] + 0.3]))
    for q in first[:-tau]:
        np.testing.assert_allclose(model.recall(q), [np.sin(10 * q[0]), q[1] + 0.3], atol=1e-12)
    second = [q + 1e-3 for q in first]
    assert np.abs(model.recall(second[5])).max() > 0.1  # it predicts during the second reach
    reach(second, lambda q: np.array([q[0] ** 2, -1.0]))
    for q in second[:-tau]:
        np.testing.assert_allclose(model.recall(q), [q[0] ** 2, -1.0], atol=1e-12)


def test_the_analysis_scripts_run(tmp_path):
    sets = [arg for kv in TINY for arg in ("--set", kv)]
    for script, expected in (("ideal_forward_model.py", "ideal forward model"), ("probe_cerebellum.py", "correlation")):
        done = subprocess.run([sys.executable, str(ROOT / "scripts" / script), "--runs-dir", str(tmp_path), *sets],
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        assert expected in done.stdout and "mean" in done.stdout, done.stdout
