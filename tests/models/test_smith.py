"""The paper's Smith predictor law (`PaperLaw`) against a hand computation, with a stand-in
cerebellum whose predictions are known, and its loop analysis against a simulated linear plant."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.models.cerebellum import LesionedCerebellum
from neurocb.models.smith import PaperLaw as SmithPredictor, e_pred_deg, error_loop_pole_radius
from neurocb.protocols.pipeline import law_gains, loop_latency_cycles

RADIAL_PAPER = Path(__file__).resolve().parents[2] / "experiments" / "radial_paper.yaml"


class FixedCerebellum:
    """Predicts 0.1·(cycle number) on both axes; records the errors it was taught with."""

    def __init__(self):
        self.cycle, self.taught = 0, []

    def step(self, signals, error, learn=True):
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


def test_the_error_filter_is_a_first_order_lag_on_the_feedback_path_only():
    """With F over N cycles: F_t = F_(t−1) + (e_t − F_(t−1))/N enters v̌; the olive still gets e_t."""
    tau, s_ref, n = 2, 0.05, 4.0
    sp = SmithPredictor(FixedCerebellum(), tau, s_ref, error_filter_cycles=n)
    v_star = np.array([0.0, 1.0])
    rng = np.random.default_rng(3)
    filtered = np.zeros(2)
    for t in range(12):
        v = 0.05 * rng.normal(size=2)
        v_hat = sp.correct(SimpleNamespace(q=np.zeros(2), v=v), v_star)
        due = np.zeros(2) if t < tau else np.full(2, 0.1 * (t - tau + 1))
        e = v / s_ref - due
        filtered = filtered + (e - filtered) / n
        np.testing.assert_allclose(sp.cb.taught[-1], e)
        np.testing.assert_allclose(v_hat, 2 * v_star - (np.full(2, 0.1 * (t + 1)) + filtered))


def test_a_constant_error_passes_the_filter_after_its_time_constant():
    """A step of error reaches 1 − (1 − 1/N)^t of its size after t cycles; a reset starts from 0."""
    class Silent(FixedCerebellum):
        def step(self, signals, error, learn=True):
            return np.zeros(2)

    n = 10.0
    sp = SmithPredictor(Silent(), 1, 0.05, error_filter_cycles=n)
    v_star = np.array([1.0, 0.0])
    for t in range(1, 31):
        v_hat = sp.correct(SimpleNamespace(q=np.zeros(2), v=np.array([0.05, 0.0])), v_star)
        np.testing.assert_allclose(v_hat[0], 2.0 - (1.0 - (1.0 - 1.0 / n) ** t))
    sp.reset()
    np.testing.assert_allclose(sp.correct(SimpleNamespace(q=np.zeros(2), v=np.zeros(2)), v_star), 2 * v_star)


def test_a_perfect_prediction_feeds_dm_the_desired_direction():
    class Perfect(FixedCerebellum):
        def step(self, signals, error, learn=True):
            return np.array(signals["v_star"])

    sp = SmithPredictor(Perfect(), 2, 0.05)
    v_star = np.array([0.6, 0.8])
    out = [sp.correct(SimpleNamespace(q=np.zeros(2), v=0.05 * (v_star if t >= 2 else np.zeros(2))), v_star)
           for t in range(5)]
    np.testing.assert_allclose(out[-1], v_star)
    np.testing.assert_allclose(out[0], v_star)


def test_e_pred_is_the_angle():
    assert e_pred_deg(np.array([1.0, 0.0]), np.array([0.0, 2.0])) == 90.0
    assert np.isnan(e_pred_deg(np.zeros(2), np.ones(2)))


def test_a_lesioned_cerebellum_leaves_the_filtered_velocity_feedback():
    """ṽ ≡ 0: e = v/s_ref, and DM is fed 2v* − F(v/s_ref)."""
    sp = SmithPredictor(LesionedCerebellum(), 2, 0.05, error_filter_cycles=2.0)
    v_star, filtered = np.array([0.6, -0.8]), np.zeros(2)
    for v in (np.array([0.01, 0.0]), np.array([0.02, -0.03]), np.array([0.0, 0.04])):
        filtered += (v / 0.05 - filtered) / 2.0
        np.testing.assert_allclose(sp.correct(SimpleNamespace(q=np.zeros(2), v=v), v_star), 2 * v_star - filtered)


@pytest.mark.parametrize("gain, latency", [(0.85, 5), (1.0, 4), (0.5, 3)])
def test_without_the_filter_the_loop_poles_lie_at_the_latency_root_of_the_gain(gain, latency):
    """N = 1: z^L + A = 0, so |z| = A^(1/L) for every root."""
    assert error_loop_pole_radius(gain, latency) == pytest.approx(gain ** (1.0 / latency), rel=1e-9)


@pytest.mark.parametrize("n", [1.0, 4.0, 10.0])
def test_the_pole_radius_is_the_decay_rate_of_the_lesioned_predictor_on_a_delayed_plant(n):
    """SmithPredictor with ṽ ≡ 0 around a linear plant that senses A·v̂ after L cycles: v̂ settles
    on 2v*/(1 + A), its distance from there shrinking by the pole radius per cycle."""
    gain, latency, s_ref = 0.85, 5, 0.05
    sp = SmithPredictor(LesionedCerebellum(), 2, s_ref, error_filter_cycles=n)
    v_star, sent = np.array([1.0, 0.0]), []
    for t in range(120):  # short enough that the gap stays far above rounding
        sensed = gain * s_ref * sent[t - latency] if t >= latency else np.zeros(2)
        sent.append(sp.correct(SimpleNamespace(q=np.zeros(2), v=sensed), v_star))
    gap = np.asarray(sent)[:, 0] - 2.0 / (1.0 + gain)
    rate = (np.linalg.norm(gap[80:]) / np.linalg.norm(gap[40:80])) ** (1.0 / 40)
    assert rate == pytest.approx(error_loop_pole_radius(gain, latency, n), abs=0.01)  # oscillation phase


def test_a_loop_without_latency_is_refused():
    with pytest.raises(ValueError, match="latency"):
        error_loop_pole_radius(0.85, 0)


def test_the_paper_laws_chosen_filter_damps_the_loop_over_dms_range_of_gains():
    """The paper-law experiment's latency and the filter chosen for it, DM gains 0.5–1.2: unfiltered
    the loop is at best marginal (|z| ≥ 0.96 from A = 0.85, unstable above 1); filtered every pole
    lies inside 0.87."""
    exp = load_config(RADIAL_PAPER)
    latency = loop_latency_cycles(exp.robot)
    gains = np.linspace(0.5, 1.2, 15)
    assert min(error_loop_pole_radius(a, latency) for a in gains if a >= 0.85) > 0.96
    assert error_loop_pole_radius(1.2, latency) > 1.0
    n = law_gains(exp)["error_filter_cycles"]
    assert max(error_loop_pole_radius(a, latency, n) for a in gains) < 0.87


def test_the_paper_law_refuses_a_model_of_the_command():
    class Efference(FixedCerebellum):
        signals = frozenset({"q", "v_hat"})

    with pytest.raises(ValueError, match="v_hat"):
        SmithPredictor(Efference(), 2, 0.05)


def test_a_prediction_must_wait_at_least_one_cycle():
    with pytest.raises(ValueError, match="≥ 1"):
        SmithPredictor(LesionedCerebellum(), 0, 0.05)
