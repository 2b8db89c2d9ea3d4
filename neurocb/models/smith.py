"""The Smith predictor around DM (SPEC §1): the cerebellum's forward prediction corrects what
DM is fed, making up for the loop's dead time.

Per control cycle, with velocities in units of DM's reference speed s_ref:
  e(t)  = v(t) − ṽ(t)          sensed velocity minus the prediction made τ cycles ago for now
  ṽ(t+τ) = CB(q, v*)           the prediction for the present command, IO taught by e(t)
  v̌ = ṽ(t+τ) + F(e)(t),   v̂ = 2·v* − v̌    what DM is fed

F is an optional first-order low-pass filter on the error's way into v̌ (not on its way to the
olive, which is taught with the raw e): the robustness filter of the "filtered Smith predictor"
(Normey-Rico & Camacho). Without it (F = 1, SPEC §1 literally) e closes a unit-gain feedback loop
around DM with the loop's whole latency in it and the camera's velocity noise on it: DM + CB then
zig-zags across the path wherever the prediction lags, worst near the workspace edge. See
docs/cerebellum.md for the measurements.
"""

from __future__ import annotations

from collections import deque
from typing import Protocol

import numpy as np


class ForwardModel(Protocol):
    """What the predictor needs of a cerebellum (`models.cerebellum.Cerebellum`, or the
    `LesionedCerebellum` control): one prediction per cycle, taught by the error, and a reset."""

    def step(self, q: np.ndarray, v_star: np.ndarray, error: np.ndarray | None = None, *,
             learn: bool = True) -> np.ndarray: ...

    def reset_state(self) -> None: ...


def e_pred_deg(predicted: np.ndarray, sensed: np.ndarray) -> float:
    """e_pred = |arccos(ṽ·v / (‖ṽ‖‖v‖))| in degrees (SPEC §8); NaN if either is zero."""
    n = np.linalg.norm(predicted) * np.linalg.norm(sensed)
    if n == 0:
        return float("nan")
    return float(np.degrees(np.arccos(np.clip(predicted @ sensed / n, -1.0, 1.0))))


def error_loop_pole_radius(gain: float, latency_cycles: int, error_filter_cycles: float = 1.0) -> float:
    """Largest pole modulus of the error path's loop, linearised: how fast its transients die.

    With the prediction steady (or the cerebellum lesioned), the sensed velocity is DM's gain A
    times v̂ a latency L earlier, F moves 1/N of the way towards e each cycle, and v̂ = 2v* − F:
    F(t) = (1 − 1/N)·F(t−1) − (A/N)·F(t−L), whose characteristic polynomial is
    z^L − (1 − 1/N)·z^(L−1) + A/N. Modulus ≥ 1: the loop oscillates without decaying; without the
    filter (N = 1) the poles lie at |z| = A^(1/L), next to the unit circle (docs/cerebellum.md).
    The loop's real latency is smeared (servo, a 4-frame camera velocity), so L as a pure delay
    is an approximation: read the result to about two decimals.
    """
    if int(latency_cycles) < 1:
        raise ValueError(f"the loop latency must be at least 1 cycle, got {latency_cycles}")
    g = 1.0 / max(float(error_filter_cycles), 1.0)
    coeffs = np.zeros(int(latency_cycles) + 1)
    coeffs[0], coeffs[1] = 1.0, -(1.0 - g)
    coeffs[-1] += g * gain
    return float(np.abs(np.roots(coeffs)).max())


class SmithPredictor:
    """Feeds DM v̂ instead of v*; keeps the predictions in flight and the per-cycle e_pred.

    `error_filter_cycles` is the time constant of F in control cycles (1: no filter): each cycle
    F(e) moves 1/error_filter_cycles of the way towards e.
    """

    def __init__(self, cerebellum: ForwardModel, dead_time_cycles: int, reference_speed_m_s: float,
                 learn: bool = True, error_filter_cycles: float = 1.0):
        self.cb, self.tau, self.s_ref, self.learn = cerebellum, int(dead_time_cycles), reference_speed_m_s, learn
        self._alpha = 1.0 / max(float(error_filter_cycles), 1.0)
        self.reset()

    def reset(self) -> None:
        """A new reach from rest: no predictions in flight, nothing moving."""
        self._in_flight = deque([np.zeros(2)] * self.tau, maxlen=self.tau + 1)
        self._last = np.zeros(2)
        self._filtered = np.zeros(2)
        self.cb.reset_state()
        self.e_pred: list[float] = []
        self.errors: list[np.ndarray] = []

    def correct(self, obs, v_star: np.ndarray) -> np.ndarray:
        """v̂ for this cycle from the observation (q, sensed v) and the desired direction v*."""
        sensed = np.asarray(obs.v, float) / self.s_ref
        due = self._in_flight[0] if self.tau else self._last
        error = sensed - due
        self._filtered = self._filtered + self._alpha * (error - self._filtered)
        predicted = self.cb.step(obs.q, v_star, error, learn=self.learn)
        self._in_flight.append(predicted)
        if len(self._in_flight) > self.tau:
            self._in_flight.popleft()
        self._last = predicted
        self.e_pred.append(e_pred_deg(due, sensed))
        self.errors.append(error)
        return 2.0 * np.asarray(v_star, float) - (predicted + self._filtered)
