"""The controller of docs/model.md §1: the target generator's direction v*, then u = f(q, ·) by DM.

DM alone feeds DM with v* itself; with the cerebellum (a Smith predictor, `models.smith`) DM is
fed the corrected v̂. Both are this one controller, the cerebellum switched off or on.
"""

from __future__ import annotations

import numpy as np


def desired_direction(x: np.ndarray, x_target: np.ndarray) -> np.ndarray:
    """v* = (x* − x)/‖x* − x‖ (docs/model.md §1); zero at the target."""
    d = np.asarray(x_target, float) - np.asarray(x, float)
    n = float(np.linalg.norm(d))
    return d / n if n > 0 else np.zeros_like(d)


class Controller:
    """u = f(q, v*) (DM alone), or u = f(q, v̂) with v̂ from a Smith predictor."""

    def __init__(self, dm, smith=None, label: str | None = None):
        self.dm, self.smith = dm, smith
        self._label = label

    @property
    def label(self) -> str:
        """The condition's name in metrics and logs: "DM", "DM+CB", or the one given."""
        return self._label or ("DM" if self.smith is None else "DM+CB")

    def reset(self) -> None:
        """A new reach from rest: both networks back to rest (weights kept), nothing in flight."""
        self.dm.net.reset_state()
        if self.smith is not None:
            self.smith.reset()

    def go_on(self) -> None:
        """A new reach that goes on from the last one (targets visited one after another): the
        networks and the predictor's model of the arm carry on as the arm does; the reach's
        records and the predictor's integral start anew (`SmithPredictor.go_on`)."""
        if self.smith is not None:
            self.smith.go_on()

    def command(self, obs, x_target: np.ndarray) -> np.ndarray:
        """Joint-velocity command (rad/s) from an observation and the target point (m); the
        predictor is then told the command made (its efference copy)."""
        x = obs.x if self.smith is None else self.smith.present_point(obs)
        v_star = desired_direction(x, x_target)
        v_in = v_star if self.smith is None else self.smith.correct(obs, v_star)
        u = self.dm.command(obs.q, v_in)
        if self.smith is not None:
            self.smith.efference(obs.q, v_star, v_in, u)
        return u

    def trace(self) -> dict[str, np.ndarray]:
        """This reach's per-cycle prediction ṽ and sensed velocity v (units of s_ref), the pair
        whose cross-correlation shows how far the prediction leads, and the error the olive was
        taught, v − ṽ(t − τ); empty without a predictor."""
        if self.smith is None:
            return {}
        return {"v_pred": np.asarray(self.smith.predictions, float).reshape(-1, 2),
                "v_sensed": np.asarray(self.smith.sensed, float).reshape(-1, 2),
                "v_error": np.asarray(self.smith.errors, float).reshape(-1, 2)}
