"""The predictor's present point (`ClassicalLaw.present_point`, `cb.predict_position`): against an
independently simulated delayed point arm, with a perfect model it is exactly where the arm will
be when the command takes effect; with the model cut it is the seen point, and the arm overshoots
by the motion in flight."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from neurocb.models.cerebellum import LesionedCerebellum
from neurocb.models.controller import desired_direction
from neurocb.models.smith import ClassicalLaw

S_REF, CYCLE_S = 0.04, 1 / 30


class PlantModel:
    """ṽ = A·v̂: the velocity the point arm below will show for the command, in units of s_ref."""

    signals = frozenset({"v_hat"})

    def __init__(self, a):
        self.a = np.asarray(a, float)

    def step(self, signals, error, learn=True):
        return self.a @ signals["v_hat"]

    def reset_state(self):
        pass


def _reach(model, a, dead, delay, target, cycles=120, lead=None, then=None):
    """A point arm: the command of cycle t moves it at s_ref·A·v̂(t) over cycle t + `delay`; the
    camera shows the point `dead` cycles old and its last completed step as the velocity. v* points
    from the predictor's present point. With `then` = (cycle, target, carry_on) a second target is
    set at that cycle, the arm still moving, and the predictor goes on (`go_on`) or starts afresh
    (`reset`). Returns the true points, the present points and the predictor."""
    latency = dead + delay + 1
    lead = dead + delay if lead is None else lead
    sp = ClassicalLaw(model, latency, S_REF, integral_gain=0.16, proportional_gain=0.3, position_lead_cycles=lead,
                      cycle_s=CYCLE_S)
    x, sent, present = [np.zeros(2)], [], []
    for t in range(cycles):
        if then is not None and t == then[0]:
            target = then[1]
            (sp.go_on if then[2] else sp.reset)()
        seen = x[max(t - dead, 0)]
        velocity = (x[t - dead] - x[t - dead - 1]) / CYCLE_S if t - dead >= 1 else np.zeros(2)
        obs = SimpleNamespace(x=seen, v=velocity, q=np.zeros(2))
        present.append(sp.present_point(obs))
        v_hat = sp.correct(obs, desired_direction(present[-1], target))
        sp.efference(np.zeros(2), np.zeros(2), v_hat, np.zeros(2))
        sent.append(v_hat)
        acting = sent[t - delay] if t >= delay else np.zeros(2)
        x.append(x[t] + CYCLE_S * S_REF * np.asarray(a, float) @ acting)
    return np.asarray(x), np.asarray(present), sp


@pytest.mark.parametrize("dead, delay", [(3, 1), (1, 1), (6, 2)])
def test_with_a_perfect_model_the_present_point_is_where_the_command_will_act(dead, delay):
    a = 0.9 * np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    x, present, _ = _reach(PlantModel(a), a, dead, delay, target=np.array([0.07, 0.0]), cycles=40)
    for t in range(dead + 1, 40 - delay):
        np.testing.assert_allclose(present[t], x[t + delay], atol=1e-12)


def test_with_the_model_cut_the_present_point_is_the_seen_one():
    a = np.eye(2)
    x, present, _ = _reach(LesionedCerebellum(), a, 3, 1, target=np.array([0.07, 0.0]), cycles=40)
    for t in range(4, 40):
        np.testing.assert_allclose(present[t], x[t - 3])


def test_the_predicted_point_stops_the_arm_at_the_target_and_the_seen_one_overshoots():
    """Moving at s_ref, the arm covers s_ref·Δt a cycle: reacting to the seen point it runs past
    the target by about the motion in flight (dead time + command delay cycles), reacting to the
    predicted one by at most about a cycle's step."""
    a, target, dead, delay = np.eye(2), np.array([0.07, 0.0]), 4, 1
    step = S_REF * CYCLE_S
    predicted, _, _ = _reach(PlantModel(a), a, dead, delay, target)
    seen, _, _ = _reach(PlantModel(a), a, dead, delay, target, lead=0)
    past = lambda x: float((x[:, 0] - target[0]).max())
    assert past(predicted) < 1.5 * step
    assert past(seen) > (dead + delay - 1) * step


def test_a_lead_longer_than_the_predictions_in_flight_is_refused():
    with pytest.raises(ValueError, match="position lead"):
        ClassicalLaw(LesionedCerebellum(), 4, S_REF, integral_gain=0.1, position_lead_cycles=5, cycle_s=CYCLE_S)


def test_a_reach_that_goes_on_keeps_the_predictions_in_flight():
    """With a perfect model the error is zero once the start's transient is past; a reach that
    goes on from a moving arm keeps it zero, while starting afresh compares the motion already
    under way with no prediction: an error of the whole sensed velocity for τ cycles."""
    a = 0.9 * np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    first, second, dead, delay = np.array([0.07, 0.0]), np.array([0.07, 0.07]), 3, 1
    carried, afresh = (np.asarray(_reach(PlantModel(a), a, dead, delay, first, 60, then=(20, second, on))[2].errors)
                       for on in (True, False))
    np.testing.assert_allclose(carried, 0.0, atol=1e-12)
    tau = dead + delay + 1
    assert np.linalg.norm(afresh[:tau], axis=1).min() > 0.5


def test_going_on_keeps_the_networks_and_the_prediction_and_restarts_the_integral():
    """`Controller.go_on`: no network is reset, the first command of the new reach compares the
    sensed velocity with the prediction made τ cycles before the boundary and corrects v* with the
    newest prediction, the integral starting from zero (v̂ = v* + k·g + K_p·g)."""
    from neurocb.models.controller import Controller

    class Counting(PlantModel):
        resets = 0

        def reset_state(self):
            self.resets += 1

    class DM:
        def __init__(self):
            self.net = SimpleNamespace(reset_state=self._reset)
            self.resets = 0

        def _reset(self):
            self.resets += 1

        def command(self, q, v_in):
            return np.asarray(v_in, float)

    model, dm, tau, k, kp = Counting(np.eye(2)), DM(), 3, 0.16, 0.3
    sp = ClassicalLaw(model, tau, S_REF, integral_gain=k, proportional_gain=kp)
    controller = Controller(dm, sp)
    controller.reset()
    resets = (model.resets, dm.resets)
    rng = np.random.default_rng(1)
    target = np.array([0.05, 0.02])
    made = []
    for _ in range(6):
        obs = SimpleNamespace(x=rng.normal(size=2) * 0.01, v=rng.normal(size=2) * S_REF, q=np.zeros(2))
        made.append(controller.command(obs, target))
    controller.go_on()
    assert (model.resets, dm.resets) == resets and sp.predictions == [] and sp.errors == []
    obs = SimpleNamespace(x=np.zeros(2), v=np.array([0.5, -0.2]) * S_REF, q=np.zeros(2))
    v_hat = controller.command(obs, target)
    # the plant model predicts A·v̂ = v̂: due now is the command of τ cycles ago, the newest the last one
    np.testing.assert_allclose(sp.errors[0], np.array([0.5, -0.2]) - made[-tau])
    v_star = target / np.linalg.norm(target)
    gap = v_star - (made[-1] + sp.errors[0])
    np.testing.assert_allclose(v_hat, v_star + k * gap + kp * gap)
