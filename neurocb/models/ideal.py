"""The ideal forward model: the reference a cerebellum is measured against (docs/cerebellum.md).

A non-spiking model of the same inputs as the cerebellum's mossy fibres, fitted once to the same
training data (every cycle of the CB training reaches: what the mossy fibres encoded, and the
velocity the camera sensed when that cycle's prediction matured). Two kinds compete, and the one
with the smaller error on reaches held out of its fit is used (`fit_ideal`): least squares on
quadratic features (smooth, global) and a nearest-neighbour lookup (local: it holds DM's
direction-specific errors that a quadratic cannot). It runs in the same Smith predictor as the
cerebellum, so `(lesioned − intact) / (lesioned − ideal)` says how much of what a good forward
model can buy the spiking network gets (`share_of_ideal`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping

import numpy as np
from scipy.spatial import cKDTree


class IdealFitError(ValueError):
    """The training data cannot fit an ideal forward model (no reach long enough to compare)."""


def quadratic_features(x: np.ndarray) -> np.ndarray:
    """[1, x_i, x_i·x_j (i ≤ j)] per row: enough for a velocity that is a pose-dependent linear
    map of the command (v ≈ A(q)·v̂, bilinear in q and v̂) and its curvature."""
    x = np.atleast_2d(np.asarray(x, float))
    i, j = np.triu_indices(x.shape[1])
    return np.hstack((np.ones((len(x), 1)), x, x[:, i] * x[:, j]))


class LeastSquaresModel:
    """ṽ = W·φ(inputs), W by ridge-regularised least squares; nothing learnt while it runs.

    `encode` turns a mapping of signals into the input vector, exactly as the cerebellum's mossy
    fibres read them (`Cerebellum.encode`), and `signals` names what it reads.
    """

    def __init__(self, encode: Callable[[Mapping[str, np.ndarray]], np.ndarray], signals: frozenset[str],
                 weights: np.ndarray | None = None):
        self.encode, self.signals, self.weights = encode, frozenset(signals), weights

    def fit(self, inputs: np.ndarray, sensed: np.ndarray, ridge: float = 1e-3) -> dict:
        """Fit W to pairs (inputs, velocity sensed when the prediction matured); returns the fit's
        RMS residual on the training data."""
        phi = quadratic_features(inputs)
        y = np.asarray(sensed, float)
        if len(phi) == 0:
            raise ValueError("no training samples to fit the ideal forward model to")
        gram = phi.T @ phi + ridge * len(phi) * np.eye(phi.shape[1])
        self.weights = np.linalg.solve(gram, phi.T @ y)
        return {"samples": len(y), "rms_residual": _rms(self.predict(inputs), y)}

    def predict(self, inputs: np.ndarray) -> np.ndarray:
        """ṽ for each row of inputs."""
        if self.weights is None:
            raise RuntimeError("the ideal forward model has not been fitted")
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging loop's inputs: the world refuses its command
            return quadratic_features(inputs) @ self.weights

    def step(self, signals, error=None, *, learn: bool = True) -> np.ndarray:
        return self.predict(self.encode(signals))[0]

    def reset_state(self) -> None:
        pass

    def save(self, path: str | Path) -> None:
        np.savez(path, kind="least_squares", weights=self.weights)

    def load(self, path: str | Path) -> None:
        with np.load(path) as data:
            self.weights = data["weights"]


class AdaptiveModel:
    """The ideal model refitted online: least squares on the quadratic features, updated every
    cycle by recursive least squares with forgetting factor λ as each prediction matures (the
    reference of the adaptation experiment, docs/adaptation.md).

    Every cycle the prediction made `tau` cycles ago meets its error e = v − ṽ, so the pair it
    completes is (φ then, ṽ then + e); RLS with forgetting minimises Σ_k λ^(n−k)·‖y_k − W·φ_k‖²,
    the same fit as `LeastSquaresModel` weighted towards the newest cycles (λ = 1: all alike). It
    starts from `LeastSquaresModel.fit` on the training data, whose information counts as
    1/(1 − λ) cycles' worth (the memory the forgetting keeps), so a perturbation is followed within
    about that many cycles.
    """

    TRACE_LIMIT = 10.0

    def __init__(self, encode: Callable[[Mapping[str, np.ndarray]], np.ndarray], signals: frozenset[str], tau: int,
                 forgetting: float = 0.99):
        if not 0 < forgetting <= 1:
            raise ValueError(f"the forgetting factor must lie in (0, 1], got {forgetting}")
        if int(tau) < 1:
            raise ValueError(f"the prediction delay must be ≥ 1 cycle (a prediction meets its error later), got {tau}")
        self.encode, self.signals, self.tau, self.forgetting = encode, frozenset(signals), int(tau), float(forgetting)
        self.weights: np.ndarray | None = None
        self._pending: list[tuple[np.ndarray, np.ndarray]] = []

    def fit(self, inputs: np.ndarray, sensed: np.ndarray, ridge: float = 1e-3) -> dict:
        """Start from the batch least-squares fit to (inputs, sensed), its precision scaled to the
        forgetting's memory."""
        phi = quadratic_features(inputs)
        if len(phi) == 0:
            raise ValueError("no training samples to fit the ideal forward model to")
        gram = phi.T @ phi / len(phi) + ridge * np.eye(phi.shape[1])
        self.weights = np.linalg.solve(gram, phi.T @ np.asarray(sensed, float) / len(phi))
        memory = 1.0 / (1.0 - self.forgetting) if self.forgetting < 1 else float(len(phi))
        self.P = np.linalg.inv(gram) / memory
        self._trace0 = float(np.trace(self.P))
        return {"samples": len(phi), "memory_cycles": memory}

    def update(self, phi: np.ndarray, y: np.ndarray) -> None:
        """One RLS step with forgetting on the pair (features φ, target y). Forgetting is suspended
        while the covariance's trace exceeds `TRACE_LIMIT` × its start: in the directions of
        feature space a reach does not excite, dividing by λ every cycle would grow P without
        bound (estimator windup) and the next reach that excites them would be fitted to a
        single cycle."""
        lam = self.forgetting if np.trace(self.P) < self.TRACE_LIMIT * self._trace0 else 1.0
        Pphi = self.P @ phi
        gain = Pphi / (lam + phi @ Pphi)
        self.weights = self.weights + np.outer(gain, y - phi @ self.weights)
        self.P = (self.P - np.outer(gain, Pphi)) / lam

    def step(self, signals, error=None, *, learn: bool = True) -> np.ndarray:
        if self.weights is None:
            raise RuntimeError("the adaptive ideal model has not been fitted")
        if learn and error is not None and len(self._pending) == self.tau:
            phi, made = self._pending.pop(0)
            self.update(phi, made + np.asarray(error, float))
        phi = quadratic_features(self.encode(signals))[0]
        predicted = phi @ self.weights
        self._pending.append((phi, predicted))
        if len(self._pending) > self.tau:
            self._pending.pop(0)
        return predicted

    def reset_state(self) -> None:
        """A new reach from rest: no prediction waits for its error (the weights are kept)."""
        self._pending.clear()


class LookupModel:
    """ṽ = the mean velocity of the `k` training cycles nearest to the inputs (each input scaled by
    its spread in the training data, so joint angles and command weigh alike; fewer when there
    are fewer cycles); nothing learnt while it runs."""

    def __init__(self, encode: Callable[[Mapping[str, np.ndarray]], np.ndarray], signals: frozenset[str],
                 k: int = 8):
        self.encode, self.signals, self.k = encode, frozenset(signals), int(k)
        self._tree: cKDTree | None = None

    def fit(self, inputs: np.ndarray, sensed: np.ndarray) -> dict:
        inputs, self.sensed = np.asarray(inputs, float), np.asarray(sensed, float)
        if len(inputs) == 0:
            raise ValueError("no training samples to fit the ideal forward model to")
        self.inputs = inputs
        self._k = min(self.k, len(inputs))
        self.scale = np.where(inputs.std(axis=0) > 0, inputs.std(axis=0), 1.0)
        self._tree = cKDTree(inputs / self.scale)
        return {"samples": len(inputs)}

    def predict(self, inputs: np.ndarray) -> np.ndarray:
        """ṽ for each row of inputs."""
        if self._tree is None:
            raise RuntimeError("the ideal forward model has not been fitted")
        _, idx = self._tree.query(np.atleast_2d(inputs) / self.scale, k=self._k)
        return self.sensed[np.asarray(idx).reshape(len(np.atleast_2d(inputs)), -1)].mean(axis=1)

    def step(self, signals, error=None, *, learn: bool = True) -> np.ndarray:
        return self.predict(self.encode(signals))[0]

    def reset_state(self) -> None:
        pass

    def save(self, path: str | Path) -> None:
        np.savez(path, kind="lookup", k=self.k, inputs=self.inputs, sensed=self.sensed)

    def load(self, path: str | Path) -> None:
        with np.load(path) as data:
            self.k = int(data["k"])
            self.fit(data["inputs"], data["sensed"])


def load_ideal(path: str | Path, encode, signals):
    """The ideal model saved at `path`, of whichever kind `fit_ideal` chose."""
    with np.load(path) as data:
        kind = str(data["kind"])
    model = LookupModel(encode, signals) if kind == "lookup" else LeastSquaresModel(encode, signals)
    model.load(path)
    return model


def _rms(predicted: np.ndarray, sensed: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(predicted) - np.asarray(sensed)) ** 2)))


def fit_ideal(encode, signals, inputs: list[np.ndarray], sensed: list[np.ndarray], folds: int = 3):
    """Fit both kinds, score each by its RMS error on whole reaches held out of its fit (`folds`
    interleaved folds over the reaches), and return the better one refitted on every reach, with
    the scores."""
    n = len(inputs)
    if n == 0:
        raise IdealFitError("no CB training reach lasted longer than the prediction delay, so there is nothing "
                            "to fit the ideal forward model to: lengthen reach.timeout_s")
    scores: dict[str, float | None] = {"least_squares": None, "lookup": None}
    if n < 2:
        model = LeastSquaresModel(encode, signals)
        model.fit(np.concatenate(inputs), np.concatenate(sensed))
        return model, {"kind": "least_squares", "held_out_rms": scores, "samples": int(len(inputs[0])),
                       "note": "one training reach: nothing to hold out, least squares by default"}
    makers = {"least_squares": lambda: LeastSquaresModel(encode, signals), "lookup": lambda: LookupModel(encode, signals)}
    for kind, make in makers.items():
        errors = []
        for f in range(min(folds, n)):
            train = [i for i in range(n) if i % folds != f]
            test = [i for i in range(n) if i % folds == f]
            model = make()
            model.fit(np.concatenate([inputs[i] for i in train]), np.concatenate([sensed[i] for i in train]))
            errors.append(_rms(model.predict(np.concatenate([inputs[i] for i in test])),
                               np.concatenate([sensed[i] for i in test])))
        scores[kind] = float(np.mean(errors))
    best = min(scores, key=scores.get)
    silent = _rms(0.0, np.concatenate(sensed))
    model = makers[best]()
    model.fit(np.concatenate(inputs), np.concatenate(sensed))
    return model, {"kind": best, "held_out_rms": scores, "samples": int(sum(len(x) for x in inputs)),
                   "silent_rms": silent, "well_posed": bool(scores[best] < silent)}


def ill_posed_warning(fit: Mapping) -> str | None:
    """A warning for a fit (`fit_ideal`'s record) that predicts held-out training reaches worse
    than predicting nothing, ṽ ≡ 0: the training data do not pose it, and the ideal condition
    is then no reference (nor the share of its gain a measure); None for a well-posed fit."""
    if fit.get("well_posed", True):
        return None
    return (f"warning: the ideal forward model predicts held-out training reaches worse than predicting nothing "
            f"(RMS {min(v for v in fit['held_out_rms'].values() if v is not None):.3g} against "
            f"{fit['silent_rms']:.3g}): it is no reference; train on more reaches (radial.train_repetitions, "
            "deformable.train_passes)")


def matured_pairs(inputs: np.ndarray, sensed: np.ndarray, tau: int) -> tuple[np.ndarray, np.ndarray]:
    """Within one reach: the inputs of cycle t paired with the velocity sensed at t + τ, when the
    prediction made at t is compared (`SmithPredictor`)."""
    inputs, sensed = np.asarray(inputs, float), np.asarray(sensed, float)
    n = min(len(inputs), len(sensed)) - tau
    if n <= 0:
        return np.zeros((0, inputs.shape[1] if inputs.ndim == 2 else 0)), np.zeros((0, 2))
    return inputs[:n], sensed[tau:tau + n]
