"""The loop's latency as the pipeline computes it, against the World's measured step response;
and the Smith predictor's τ defaults to what each control law predicts."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from neurocb.config import load_config
from neurocb.protocols.pipeline import loop_latency_cycles, prediction_delay
from neurocb.robot import World

RADIAL = Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml"


def test_loop_latency_matches_the_measured_step_response():
    exp = load_config(RADIAL, ["robot.camera.mode=ideal", "robot.sensors.noise_std_m=0"])
    world = World.from_config(exp.robot)
    world.reset()
    speeds = [np.linalg.norm(world.step(np.array([0.3, -0.3])).v) for _ in range(15)]
    steady = speeds[-1]
    first = next(k for k, s in enumerate(speeds) if s > 1e-9)
    half = next(k for k, s in enumerate(speeds) if s >= 0.5 * steady)
    full = next(k for k, s in enumerate(speeds) if s >= 0.95 * steady)
    delay = loop_latency_cycles(exp.robot) - 1     # speeds[k] is the observation after k + 1 commands
    assert first <= delay <= full, (first, half, full, delay)
    assert abs(delay - half) <= 1, (first, half, full, delay)
    world.close()


def test_prediction_delay_defaults_to_what_each_law_predicts():
    """The classical law's model predicts the velocity its command causes: it matures after the
    whole loop latency; the paper's ṽ(t+τ) after the camera's dead time."""
    exp = load_config(RADIAL)
    assert prediction_delay(exp) == loop_latency_cycles(exp.robot)
    paper = load_config(RADIAL, ["cb.control_law=paper"])
    assert prediction_delay(paper) == paper.robot.sensors.dead_time_cycles
    assert prediction_delay(load_config(RADIAL, ["cb.prediction_delay_cycles=5"])) == 5


def test_a_gated_projection_must_be_plastic_and_a_lesion_listed_once():
    from neurocb.config import ConfigError
    import pytest

    with pytest.raises(ConfigError, match="not plastic"):
        load_config(RADIAL, ["cb.gated=[GC_PC, MF_GC]"])
    with pytest.raises(ConfigError, match="twice"):
        load_config(RADIAL, ["radial.cell_lesions=[golgi, golgi]"])
