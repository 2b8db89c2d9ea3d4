"""The Smith predictor's arithmetic (SPEC §1) against a hand computation, with a stand-in
cerebellum whose predictions are known."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from neurocb.models.smith import SmithPredictor, e_pred_deg


class FixedCerebellum:
    """Predicts 0.1·(cycle number) on both axes; records the errors it was taught with."""

    def __init__(self):
        self.cycle, self.taught = 0, []

    def step(self, q, v_star, error, learn=True):
        self.cycle += 1
        self.taught.append(np.array(error))
        return np.full(2, 0.1 * self.cycle)

    def decode(self):
        return np.zeros(2)

    def reset_state(self):
        self.cycle = 0


def test_smith_predictor_matches_hand_computation():
    tau, s_ref = 2, 0.05
    sp = SmithPredictor(FixedCerebellum(), tau, s_ref)
    v_star = np.array([1.0, 0.0])
    sensed = [np.array([0.0, 0.0]), np.array([0.01, 0.0]), np.array([0.03, 0.01]), np.array([0.05, 0.0])]
    for t, v in enumerate(sensed):
        v_hat = sp.correct(SimpleNamespace(q=np.zeros(2), v=v), v_star)
        due = np.zeros(2) if t < tau else np.full(2, 0.1 * (t - tau + 1))
        e = v / s_ref - due
        np.testing.assert_allclose(sp.cb.taught[-1], e)
        np.testing.assert_allclose(v_hat, 2 * v_star - (np.full(2, 0.1 * (t + 1)) + e))


def test_a_perfect_prediction_feeds_dm_the_desired_direction():
    class Perfect(FixedCerebellum):
        def step(self, q, v_star, error, learn=True):
            return np.array(v_star)

    sp = SmithPredictor(Perfect(), 2, 0.05)
    v_star = np.array([0.6, 0.8])
    out = [sp.correct(SimpleNamespace(q=np.zeros(2), v=0.05 * (v_star if t >= 2 else np.zeros(2))), v_star)
           for t in range(5)]
    np.testing.assert_allclose(out[-1], v_star)
    np.testing.assert_allclose(out[0], v_star)


def test_e_pred_is_the_angle():
    assert e_pred_deg(np.array([1.0, 0.0]), np.array([0.0, 2.0])) == 90.0
    assert np.isnan(e_pred_deg(np.zeros(2), np.ones(2)))
