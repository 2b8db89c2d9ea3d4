"""The classical Smith predictor (`ClassicalLaw`): its arithmetic by hand, its loop analysis
against a simulated delayed linear plant (with a perfect model and with the model cut), and the
gain choice's promise."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from neurocb.models.cerebellum import LesionedCerebellum
from neurocb.models.smith import ClassicalLaw, choose_classical_gains, classical_loop_pole_radius


class LinearModel:
    """ṽ = Â·v̂ (a 2 × 2 map): a perfect model of a linear plant when Â is the plant's map."""

    signals = frozenset({"v_hat"})

    def __init__(self, a_hat):
        self.a_hat, self.taught = np.asarray(a_hat, float), []

    def step(self, signals, error, learn=True):
        self.taught.append(np.array(error))
        return self.a_hat @ signals["v_hat"]

    def reset_state(self):
        pass


def _rotation(gain, deg):
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return gain * np.array([[c, -s], [s, c]])


def _run(predictor, plant, latency, cycles, v_star=np.array([1.0, 0.0]), s_ref=0.05):
    """Closed loop: the sensed velocity at t is plant·v̂(t − latency); returns v̂ per cycle."""
    sent = []
    for t in range(cycles):
        sensed = s_ref * plant @ sent[t - latency] if t >= latency else np.zeros(2)
        v_hat = predictor.correct(SimpleNamespace(q=np.zeros(2), v=sensed), v_star)
        predictor.efference(np.zeros(2), v_star, v_hat, np.zeros(2))
        sent.append(v_hat)
    return np.asarray(sent)


@pytest.mark.parametrize("kp", [0.0, 0.4])
def test_classical_law_matches_hand_computation(kp):
    """g = v* − (ṽ(t−1) + e), I += k·g, v̂ = v* + I + K_p·g, e = v − ṽ(t − τ), the model fed v̂."""
    tau, k, s_ref = 2, 0.3, 0.05
    model = LinearModel(0.5 * np.eye(2))
    sp = ClassicalLaw(model, tau, s_ref, integral_gain=k, proportional_gain=kp)
    v_star = np.array([0.6, 0.8])
    sensed = [np.zeros(2), np.array([0.01, 0.0]), np.array([0.02, 0.03]), np.array([0.0, 0.04])]
    integral, preds = np.zeros(2), []
    for t, v in enumerate(sensed):
        v_hat = sp.correct(SimpleNamespace(q=np.zeros(2), v=v), v_star)
        due = preds[t - tau] if t >= tau else np.zeros(2)
        e = v / s_ref - due
        last = preds[-1] if preds else np.zeros(2)
        gap = v_star - (last + e)
        integral = integral + k * gap
        np.testing.assert_allclose(v_hat, v_star + integral + kp * gap)
        sp.efference(np.zeros(2), v_star, v_hat, np.zeros(2))
        np.testing.assert_allclose(model.taught[-1], e)
        preds.append(0.5 * v_hat)


@pytest.mark.parametrize("gain, deg, latency, k, kp", [(0.85, 15.0, 6, 0.11, 0.0), (0.5, 0.0, 4, 0.2, 0.0),
                                                    (1.2, -20.0, 6, 0.08, 0.0), (0.85, 15.0, 6, 0.16, 0.3),
                                                    (0.85, 0.0, 9, 0.09, 0.25)])
def test_perfect_model_takes_the_delay_out_of_the_loop(gain, deg, latency, k, kp):
    """With ṽ = A·v̂ the loop settles at v̂ = A⁻¹v* at the rate of the delay-free roots (|1 − kA|
    without K_p), whatever the latency."""
    plant = _rotation(gain, deg)
    v_hat = _run(ClassicalLaw(LinearModel(plant), latency, 0.05, integral_gain=k, proportional_gain=kp),
                 plant, latency, 150)
    target = np.linalg.solve(plant, [1.0, 0.0])
    gap = np.linalg.norm(v_hat - target, axis=1)
    rate = (gap[60] / gap[20]) ** (1 / 40)
    A = gain * np.exp(1j * np.deg2rad(deg))
    assert rate == pytest.approx(classical_loop_pole_radius(A, latency, k, model_gain=A, proportional_gain=kp),
                                 abs=0.01)
    assert gap[-1] < 1e-3


@pytest.mark.parametrize("latency, k, n, kp", [(6, 0.11, 1.0, 0.0), (4, 0.2, 2.0, 0.0), (8, 0.05, 1.0, 0.0),
                                              (6, 0.16, 1.0, 0.3), (5, 0.1, 2.0, 0.5)])
def test_lesioned_loop_decays_at_the_analysed_rate(latency, k, n, kp):
    """ṽ ≡ 0: both gains act on the delayed, filtered sensed velocity; its distance from the
    fixed point A⁻¹v* shrinks by the largest pole modulus per cycle."""
    plant = _rotation(0.85, 15.0)
    v_hat = _run(ClassicalLaw(LesionedCerebellum(), latency, 0.05, integral_gain=k, error_filter_cycles=n,
                              proportional_gain=kp), plant, latency, 400)
    gap = np.linalg.norm(v_hat - np.linalg.solve(plant, [1.0, 0.0]), axis=1)
    rate = (np.linalg.norm(gap[120:180]) / np.linalg.norm(gap[60:120])) ** (1 / 60)
    A = 0.85 * np.exp(1j * np.deg2rad(15.0))
    assert rate == pytest.approx(classical_loop_pole_radius(A, latency, k, model_gain=0.0, error_filter_cycles=n,
                                                            proportional_gain=kp), abs=0.01)


def test_the_batched_pole_radius_agrees_with_numpys_roots():
    """The companion-matrix moduli against `np.roots` of the polynomial multiplied out by hand."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        L, k, kp, n = int(rng.integers(2, 10)), rng.uniform(0.01, 0.5), rng.uniform(0, 0.8), rng.choice([1.0, 3.0])
        A = rng.uniform(0.4, 1.3) * np.exp(1j * rng.uniform(-0.4, 0.4))
        Ah = rng.choice([0.0, A, 0.7 * A])
        a = 1.0 / n
        head = np.polymul(np.polymul([1.0, -(1.0 - a)], np.r_[1.0, np.zeros(L - 2)]),
                          [1.0, -(1.0 - (kp + k) * Ah), -kp * Ah])
        tail = a * (A - Ah) * np.array([kp + k, -kp])
        poly = np.polyadd(head, tail)
        assert classical_loop_pole_radius(A, L, k, model_gain=Ah, error_filter_cycles=n, proportional_gain=kp) == \
            pytest.approx(np.abs(np.roots(poly)).max(), rel=1e-9)


def test_a_gain_that_rings_without_a_model_is_stable_with_one():
    """The Smith predictor's signature: at a long latency, a gain that makes the lesioned loop
    unstable still settles fast with a perfect model."""
    assert classical_loop_pole_radius(0.85, 9, 0.35, model_gain=0.0) > 1.0
    assert classical_loop_pole_radius(0.85, 9, 0.35, model_gain=0.85) < 0.75


@pytest.mark.parametrize("latency", [4, 5, 6])
def test_chosen_gains_keep_both_loops_settling(latency):
    chosen = choose_classical_gains(latency)
    for gain in (0.5, 0.85, 1.2):
        for deg in (-20.0, 0.0, 20.0):
            A = gain * np.exp(1j * np.deg2rad(deg))
            k, n, kp = chosen["integral_gain"], chosen["error_filter_cycles"], chosen["proportional_gain"]
            assert classical_loop_pole_radius(A, latency, k, model_gain=0.0, error_filter_cycles=n,
                                              proportional_gain=kp) <= 0.95 + 1e-9
            assert classical_loop_pole_radius(A, latency, k, model_gain=A, error_filter_cycles=n,
                                              proportional_gain=kp) < 1.0


def test_proportional_action_buys_speed_the_lesion_allows():
    """At the shipped latency the integral alone is bounded by the lesion at k ≈ 0.11; a
    proportional term lets the same rule reach a faster perfect-model loop."""
    alone = choose_classical_gains(6, proportional_gains=(0.0,))
    both = choose_classical_gains(6)
    assert both["proportional_gain"] > 0
    assert both["perfect"] < alone["perfect"] - 0.01
    assert both["lesioned"] <= 0.95 and alone["lesioned"] <= 0.95


def test_a_latency_no_gain_can_stabilise_is_an_error():
    with pytest.raises(ValueError, match="latency"):
        choose_classical_gains(20, lesion_radius=0.9)



def test_the_shipped_gains_are_what_the_loop_analysis_chooses_at_the_shipped_latency():
    from pathlib import Path

    from neurocb.config import load_config
    from neurocb.protocols.pipeline import loop_latency_cycles

    exp = load_config(Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml")
    chosen = choose_classical_gains(loop_latency_cycles(exp.robot))
    assert exp.cb.control_law == "smith"
    assert exp.cb.integral_gain == pytest.approx(chosen["integral_gain"])
    assert exp.cb.proportional_gain == pytest.approx(chosen["proportional_gain"])
    assert exp.cb.error_filter_cycles == chosen["error_filter_cycles"]


@pytest.mark.parametrize("tau", [1, 2, 6])
def test_the_ideal_models_training_pairs_are_the_predictors_comparisons(tau):
    """`matured_pairs` pairs each cycle's inputs with the velocity sensed τ later: exactly the
    prediction and the sensed velocity the predictor compares (e(t) = v(t) − ṽ(t − τ))."""
    from neurocb.models.cerebellum import MossyReader
    from neurocb.models.ideal import matured_pairs

    rng = np.random.default_rng(tau)
    model = LinearModel(0.7 * np.eye(2))
    sp = ClassicalLaw(model, tau, 0.05, integral_gain=0.1)
    sensed = 0.05 * rng.normal(size=(20, 2))
    for t in range(20):
        v_hat = sp.correct(SimpleNamespace(q=np.zeros(2), v=sensed[t]), np.array([1.0, 0.0]))
        sp.efference(np.zeros(2), np.array([1.0, 0.0]), v_hat, np.zeros(2))
    reader = MossyReader(["v_hat_x", "v_hat_y"])
    x, y = matured_pairs([reader(s) for s in sp.inputs], sp.sensed, sp.tau)
    for t in range(tau, 20):
        np.testing.assert_allclose(sp.errors[t], sp.sensed[t] - sp.predictions[t - tau])
        np.testing.assert_allclose(y[t - tau], sp.sensed[t])
        np.testing.assert_allclose(0.7 * x[t - tau], sp.predictions[t - tau])


def test_the_chosen_gains_settle_a_simulated_lesioned_loop():
    """Independent of the polynomial: the shipped latency's chosen k, in the law itself around a
    delayed plant with the model cut, brings v̂ to within 5 % of A⁻¹v* by 150 cycles at every
    design gain, and a gain twice as large does not at the largest."""
    chosen = choose_classical_gains(6)
    for gain in (0.5, 0.85, 1.2):
        for deg in (-20.0, 20.0):
            plant = _rotation(gain, deg)
            target = np.linalg.solve(plant, [1.0, 0.0])
            v_hat = _run(ClassicalLaw(LesionedCerebellum(), 6, 0.05, integral_gain=chosen["integral_gain"],
                                      proportional_gain=chosen["proportional_gain"]), plant, 6, 150)
            assert np.linalg.norm(v_hat[-1] - target) < 0.05 * np.linalg.norm(target), (gain, deg)
    wild = _run(ClassicalLaw(LesionedCerebellum(), 6, 0.05, integral_gain=2 * chosen["integral_gain"] + 0.1,
                             proportional_gain=chosen["proportional_gain"]), _rotation(1.2, 20.0), 6, 150)
    assert np.linalg.norm(wild[-1] - np.linalg.solve(_rotation(1.2, 20.0), [1.0, 0.0])) > 0.05
