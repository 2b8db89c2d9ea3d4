"""The ideal model refitted online (`models.ideal.AdaptiveModel`, docs/adaptation.md) against batch
least squares solved by numpy on the same pairs: recursive least squares with no forgetting is
the batch fit of everything seen, each error is paired with the features of the prediction made
τ calls earlier, and with forgetting the model follows a sudden change of the plant."""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.models.ideal import AdaptiveModel, quadratic_features

SIGNALS = frozenset({"x"})


def _encode(signals):
    return np.asarray(signals["x"], float)


def _model(tau, forgetting=1.0):
    return AdaptiveModel(_encode, SIGNALS, tau, forgetting)


def _lstsq(x, y):
    return np.linalg.lstsq(quadratic_features(x), y, rcond=None)[0]


def _plant(x):
    """Not in the span of the quadratic features, so that which pairs a fit saw changes its answer."""
    return np.column_stack((np.sin(2 * x[:, 0]) + x[:, 1] ** 3, np.cos(x[:, 0] * x[:, 1]) - x[:, 0]))


def _feed(model, xs, ys, tau):
    """Step through `xs` as a Smith predictor would: each call's error is the velocity sensed now
    (ys of the input τ calls back) minus the prediction returned τ calls back; None before any
    prediction has matured. Returns the predictions."""
    made = []
    for k, x in enumerate(xs):
        error = ys[k - tau] - made[k - tau] if k >= tau else None
        made.append(model.step({"x": x}, error))
    return made


def test_without_forgetting_the_online_fit_is_the_batch_fit_of_everything_seen():
    rng = np.random.default_rng(0)
    xa, xb = rng.uniform(-1, 1, (60, 2)), rng.uniform(-1, 1, (40, 2)) + [0.4, -0.3]
    ya = _plant(xa) + rng.normal(0, 0.05, (60, 2))
    yb = _plant(xb) + rng.normal(0, 0.05, (40, 2))
    tau = 3
    model = _model(tau)
    model.fit(xa, ya, ridge=0.0)
    np.testing.assert_allclose(model.weights, _lstsq(xa, ya), atol=1e-9)
    # τ more calls so that the last pair of B matures; their own predictions never do
    tail = rng.uniform(-1, 1, (tau, 2))
    _feed(model, np.vstack((xb, tail)), np.vstack((yb, _plant(tail))), tau)
    everything = _lstsq(np.vstack((xa, xb)), np.vstack((ya, yb)))
    np.testing.assert_allclose(model.weights, everything, atol=1e-7)
    assert np.abs(_lstsq(xa, ya) - everything).max() > 0.01, "the test needs B to change the fit"


def test_the_default_ridge_start_is_the_ridge_fit_and_prediction_is_features_times_weights():
    rng = np.random.default_rng(1)
    x = rng.uniform(-1, 1, (50, 2))
    y = _plant(x)
    model = _model(2)
    out = model.fit(x, y)
    phi = quadratic_features(x)
    w = np.linalg.solve(phi.T @ phi + 1e-3 * len(x) * np.eye(phi.shape[1]), phi.T @ y)
    np.testing.assert_allclose(model.weights, w, atol=1e-10)
    assert out["samples"] == 50 and out["memory_cycles"] == 50
    probe = np.array([0.2, -0.7])
    np.testing.assert_allclose(model.step({"x": probe}), quadratic_features(probe)[0] @ w, atol=1e-12)
    assert _model(2, 0.98).fit(x, y)["memory_cycles"] == pytest.approx(50.0)


def test_each_error_is_credited_to_the_prediction_made_tau_calls_earlier():
    """τ = 2: the error given at call 3 completes the pair of call 1's input (call 1's prediction
    + the error), errors None before it ignored: the result is the batch fit with exactly that pair
    added, not call 2's or call 0's."""
    rng = np.random.default_rng(2)
    x0 = rng.uniform(-1, 1, (40, 2))
    y0 = _plant(x0)
    model = _model(2)
    model.fit(x0, y0, ridge=0.0)
    calls = [np.array([0.9, 0.9]), np.array([-0.8, 0.6]), np.array([0.1, -0.9]), np.array([0.5, 0.5])]
    made = [model.step({"x": calls[k]}, None) for k in range(3)]
    np.testing.assert_allclose(model.weights, _lstsq(x0, y0), atol=1e-9)  # no error yet: no update
    before = model.weights.copy()
    error = np.array([0.7, -0.4])
    model.step({"x": calls[3]}, error)

    def refit(k):
        return _lstsq(np.vstack((x0, calls[k])), np.vstack((y0, made[k] + error)))

    np.testing.assert_allclose(model.weights, refit(1), atol=1e-8)
    for wrong in (0, 2):
        assert np.abs(refit(wrong) - refit(1)).max() > 1e-3
    assert np.abs(model.weights - before).max() > 1e-3


def _fitted(seed: int):
    """A τ = 2 model fitted (no ridge) to 40 pairs of the plant: the generator, data and weights."""
    rng = np.random.default_rng(seed)
    x0 = rng.uniform(-1, 1, (40, 2))
    y0 = _plant(x0)
    model = _model(2)
    model.fit(x0, y0, ridge=0.0)
    return rng, x0, y0, model, model.weights.copy()


def test_learn_false_keeps_the_weights_and_the_alignment():
    rng, x0, y0, model, w0 = _fitted(3)
    calls = rng.uniform(-1, 1, (5, 2))
    made = [model.step({"x": c}, np.ones(2), learn=False) for c in calls[:4]]
    np.testing.assert_array_equal(model.weights, w0)
    error = np.array([-0.3, 0.2])
    model.step({"x": calls[4]}, error)
    expected = _lstsq(np.vstack((x0, calls[2])), np.vstack((y0, made[2] + error)))
    np.testing.assert_allclose(model.weights, expected, atol=1e-8)


def test_reset_state_drops_the_predictions_waiting_for_their_error():
    rng, x0, y0, model, w0 = _fitted(4)
    for c in rng.uniform(-1, 1, (2, 2)):
        model.step({"x": c}, None)
    model.reset_state()
    calls = rng.uniform(-1, 1, (3, 2))
    error = np.array([0.5, 0.5])
    made = [model.step({"x": calls[0]}, error), model.step({"x": calls[1]}, error)]
    np.testing.assert_array_equal(model.weights, w0)  # nothing waited long enough: no update
    model.step({"x": calls[2]}, error)  # now call 0 of the new reach meets its error
    expected = _lstsq(np.vstack((x0, calls[0])), np.vstack((y0, made[0] + error)))
    np.testing.assert_allclose(model.weights, expected, atol=1e-8)


def _linear(a):
    return lambda x: x @ np.asarray(a).T


def _map_error(model, a, rng):
    probe = rng.uniform(-1, 1, (200, 2))
    predicted = quadratic_features(probe) @ model.weights
    return float(np.abs(predicted - _linear(a)(probe)).max())


def test_with_forgetting_the_model_follows_a_sudden_change_within_a_few_memory_lengths():
    """A linear plant switched from A1 to A2: with λ = 0.95 (a memory of 20 cycles) the model holds
    A2 to a few % of the change after 5 memory lengths; with λ = 1 (its start counting as all
    400 training cycles) it is still most of the way at A1."""
    rng = np.random.default_rng(5)
    a1 = np.array([[1.0, 0.0], [0.0, 1.0]])
    c, s = np.cos(np.deg2rad(40)), np.sin(np.deg2rad(40))
    a2 = 0.8 * np.array([[c, -s], [s, c]])
    x_train = rng.uniform(-1, 1, (400, 2))
    errors = {}
    for lam in (0.95, 1.0):
        model = _model(1, lam)
        model.fit(x_train, _linear(a1)(x_train), ridge=1e-6)
        assert _map_error(model, a1, rng) < 1e-3
        xs = rng.uniform(-1, 1, (101, 2))
        _feed(model, xs, _linear(a2)(xs), 1)
        errors[lam] = _map_error(model, a2, rng)
    probe = rng.uniform(-1, 1, (200, 2))
    change = float(np.abs(_linear(a2)(probe) - _linear(a1)(probe)).max())
    assert errors[0.95] < 0.05 * change, errors
    assert errors[1.0] > 0.5 * change, errors


def test_a_forgetting_factor_outside_0_1_and_an_unfitted_step_are_refused():
    for bad in (0.0, -0.5, 1.01):
        with pytest.raises(ValueError, match="forgetting"):
            _model(2, bad)
    with pytest.raises(RuntimeError, match="not been fitted"):
        _model(2).step({"x": np.zeros(2)})
