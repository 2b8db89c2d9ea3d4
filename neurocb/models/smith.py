"""The Smith predictor around DM (SPEC §1): the cerebellum's forward prediction corrects what
DM is fed, making up for the loop's dead time.

Per control cycle, with velocities in units of DM's reference speed s_ref:
  e(t)  = v(t) − ṽ(t)          sensed velocity minus the prediction made τ cycles ago for now
  ṽ(t+τ) = CB(q, v*)           the prediction for the present command, IO taught by e(t)
  v̌ = ṽ(t+τ) + e(t),   v̂ = 2·v* − v̌    what DM is fed
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .cerebellum import Cerebellum


def e_pred_deg(predicted: np.ndarray, sensed: np.ndarray) -> float:
    """e_pred = |arccos(ṽ·v / (‖ṽ‖‖v‖))| in degrees (SPEC §8); NaN if either is zero."""
    n = np.linalg.norm(predicted) * np.linalg.norm(sensed)
    if n == 0:
        return float("nan")
    return float(np.degrees(np.arccos(np.clip(predicted @ sensed / n, -1.0, 1.0))))


class SmithPredictor:
    """Feeds DM v̂ instead of v*; keeps the predictions in flight and the per-cycle e_pred."""

    def __init__(self, cerebellum: Cerebellum, dead_time_cycles: int, reference_speed_m_s: float,
                 learn: bool = True):
        self.cb, self.tau, self.s_ref, self.learn = cerebellum, int(dead_time_cycles), reference_speed_m_s, learn
        self.reset()

    def reset(self) -> None:
        """A new reach from rest: no predictions in flight, nothing moving."""
        self._in_flight = deque([np.zeros(2)] * self.tau, maxlen=self.tau + 1)
        self._last = np.zeros(2)
        self.cb.reset_state()
        self.e_pred: list[float] = []
        self.errors: list[np.ndarray] = []

    def correct(self, obs, v_star: np.ndarray) -> np.ndarray:
        """v̂ for this cycle from the observation (q, sensed v) and the desired direction v*."""
        sensed = np.asarray(obs.v, float) / self.s_ref
        due = self._in_flight[0] if self.tau else self._last
        error = sensed - due
        predicted = self.cb.step(obs.q, v_star, error, learn=self.learn)
        self._in_flight.append(predicted)
        if len(self._in_flight) > self.tau:
            self._in_flight.popleft()
        self._last = predicted
        self.e_pred.append(e_pred_deg(due, sensed))
        self.errors.append(error)
        return 2.0 * np.asarray(v_star, float) - (predicted + error)
