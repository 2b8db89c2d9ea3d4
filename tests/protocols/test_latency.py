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
    assert delay == half, (first, half, full, delay)
    world.close()


def test_prediction_delay_defaults_to_what_each_law_predicts():
    """The classical law's model predicts the velocity its command causes: it matures after the
    whole loop latency; the paper's ṽ(t+τ) after the camera's dead time."""
    exp = load_config(RADIAL)
    assert prediction_delay(exp) == loop_latency_cycles(exp.robot) == 6  # docs/cerebellum.md's 200 ms
    paper = load_config(RADIAL, ["cb.control_law=paper", "cb.predict_position=false"])
    assert prediction_delay(paper) == paper.robot.sensors.dead_time_cycles
    assert prediction_delay(load_config(RADIAL, ["cb.prediction_delay_cycles=5"])) == 5


def test_a_gated_projection_must_be_plastic_and_a_lesion_listed_once():
    from neurocb.config import ConfigError
    import pytest

    with pytest.raises(ConfigError, match="not plastic"):
        load_config(RADIAL, ["cb.gated=[GC_PC, MF_GC]"])
    with pytest.raises(ConfigError, match="twice"):
        load_config(RADIAL, ["radial.cell_lesions=[golgi, golgi]"])


def test_the_position_lead_is_the_worlds_unseen_motion():
    """With a perfect model (the velocities the camera goes on to report) the present point the
    predictor infers, over `pipeline.position_lead` cycles, is where the real world's arm is when
    the cycle's command acts: exactly with a one-frame velocity estimate; a lead one cycle shorter
    or longer misses by millimetres."""
    from neurocb.models.smith import ClassicalLaw
    from neurocb.protocols.pipeline import position_lead

    exp = load_config(RADIAL, ["robot.camera.mode=ideal", "robot.sensors.noise_std_m=0",
                               "robot.sensors.velocity_frames=1"])
    s = exp.robot.sensors
    tau, lead, s_ref, cycle_s = prediction_delay(exp), position_lead(exp), exp.dm.reference_speed_m_s, \
        exp.robot.cycle_ms / 1000.0
    world = World.from_config(exp.robot)
    obs, true = [world.reset()], [world.true_point()]
    n = 70
    for c in range(n):
        u = 0.4 * np.array([np.sin(0.15 * c), np.cos(0.11 * c)])
        obs.append(world.step(u))
        true.append(world.true_point())
    world.close()

    class Replay:
        """ṽ(c) = the velocity sensed τ cycles after command c: a perfect forward model."""
        signals = frozenset({"v_hat"})

        def __init__(self):
            self.c = 0

        def step(self, signals, error, learn=True):
            self.c += 1
            return np.asarray(obs[self.c - 1 + tau].v) / s_ref

        def reset_state(self):
            pass

    def misses(lead_cycles):
        sp = ClassicalLaw(Replay(), tau, s_ref, integral_gain=0.1, position_lead_cycles=lead_cycles,
                          cycle_s=cycle_s)
        out = []
        for c in range(n - tau):
            present = sp.present_point(obs[c])
            sp.correct(obs[c], np.zeros(2))
            sp.efference(np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
            if c >= tau + lead_cycles and c + s.command_delay_cycles < len(true):
                out.append(np.linalg.norm(present - true[c + s.command_delay_cycles]))
        return np.sqrt(np.mean(np.square(out)))

    assert lead == s.dead_time_cycles + s.command_delay_cycles
    assert misses(lead) < 1e-9
    assert misses(lead - 1) > 1e-3 and misses(lead + 1) > 1e-3


def test_the_papers_law_refuses_a_present_point_when_the_config_is_read():
    import pytest

    from neurocb.config import ConfigError
    from neurocb.protocols.pipeline import law_gains

    with pytest.raises(ConfigError, match=r"cb: predict_position needs control_law 'smith'"):
        load_config(RADIAL, ["cb.control_law=paper"])
    assert law_gains(load_config(RADIAL, ["cb.control_law=paper", "cb.predict_position=false"]))["law"] == "paper"
