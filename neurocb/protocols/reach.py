"""One reach (docs/model.md §10): from rest at a start pose, servo the tracked point to a target.

The reach ends when the camera's (delayed, noisy) estimate is within `tolerance_m` of the target
or at `timeout_s`. What the simulator knows (the true point) is recorded beside what the
controller saw, and the metrics use the true path.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class Shifted:
    """A logger seen through a clock offset: each reach restarts the world's time at 0, the log's
    time keeps running so reaches follow one another in Foxglove."""

    def __init__(self, logger, offset_s: float):
        self.logger, self.offset_s = logger, offset_s

    def joints(self, t_s, *args, **kw):
        self.logger.joints(t_s + self.offset_s, *args, **kw)

    def pose(self, topic, t_s, *args, **kw):
        self.logger.pose(topic, t_s + self.offset_s, *args, **kw)

    def event(self, topic, t_s, payload):
        self.logger.event(topic, t_s + self.offset_s, payload)


@dataclass
class Reach:
    """A reach's record, one row per control cycle (row 0: the start)."""

    start: np.ndarray
    target: np.ndarray
    t_s: np.ndarray
    x_seen: np.ndarray
    x_true: np.ndarray
    q: np.ndarray
    u: np.ndarray
    reached: bool
    trace: dict = field(default_factory=dict)
    """Per-cycle prediction and sensed velocity of a Smith predictor, if one ran (`Controller.trace`)."""
    end: object = field(default=None, repr=False, compare=False)
    """The last observation, for a reach that goes on from where this one ended (not saved)."""

    @property
    def duration_s(self) -> float:
        """Execution time: until the target was (seen to be) reached; NaN if it never was."""
        return float(self.t_s[-1]) if self.reached else float("nan")

    def deviation_m(self) -> np.ndarray:
        """Perpendicular distance of each true point from the straight start → target line (m)."""
        d = self.target - self.start
        rel = self.x_true - self.start
        return np.abs(d[0] * rel[:, 1] - d[1] * rel[:, 0]) / np.linalg.norm(d)

    def max_deviation_m(self) -> float:
        return float(self.deviation_m().max())

    def where_max_deviation(self) -> float:
        """How far along the path (0 at the start, 1 at the target) the largest deviation lies."""
        d = self.target - self.start
        k = int(np.argmax(self.deviation_m()))
        return float(np.clip((self.x_true[k] - self.start) @ d / (d @ d), 0.0, 1.0))


def reach(world, controller, start_q: np.ndarray | None, target: np.ndarray, *, tolerance_m: float,
          timeout_s: float, logger=None, after: Reach | None = None) -> Reach:
    """Run one reach of `controller` in `world` from rest at joint pose `start_q` to point
    `target`; with `start_q` None, from wherever reach `after` left the world (the arm and the
    object as they are, possibly moving: targets visited one after another). Either way the
    controller starts afresh and the reach's time runs from 0 at its start."""
    target = np.asarray(target, float)
    if start_q is not None:
        obs, t0 = world.reset(start_q), 0.0
    elif after is None or after.end is None:
        raise ValueError("a reach with no start pose goes on from an earlier reach: pass `after`")
    else:
        obs = after.end
        t0 = obs.t_s
    controller.reset()
    start = world.true_point()
    rows = {"t_s": [obs.t_s - t0], "x_seen": [obs.x], "x_true": [start], "q": [obs.q], "u": [np.zeros(2)]}
    reached = False
    while obs.t_s - t0 < timeout_s:
        if np.linalg.norm(obs.x - target) < tolerance_m:
            reached = True
            break
        u = controller.command(obs, target)
        obs = world.step(u)
        t = obs.t_s - t0
        for key, value in (("t_s", t), ("x_seen", obs.x), ("x_true", world.true_point()), ("q", obs.q), ("u", u)):
            rows[key].append(value)
        if logger is not None:
            logger.joints(t, list(world.joints), obs.q, obs.qdot)
            logger.pose("/arm/ee", t, (*obs.x, 0.0))
    if not reached and np.linalg.norm(obs.x - target) < tolerance_m:
        reached = True
    return Reach(start=start, target=target, reached=reached, trace=controller.trace(), end=obs,
                 **{k: np.asarray(v, float) for k, v in rows.items()})
