"""Perturbations of what the camera reports, for adaptation experiments (docs/adaptation.md).

A perturbation rotates the tracked point's *motion* as the camera reports it: each capture's
displacement since the last capture is rotated by an angle φ(q) of the joint angles at that
capture, and the reported point moves by the rotated displacement, starting where the point is
at each reset (the start of a reach). The report's velocity is then exactly R(φ(q))·v, the
sensed motion rotated, before the sensor noise is added and the velocity estimated from
consecutive captures: the controller, and the cerebellum through the sensed velocity, see a
distorted world while the arm moves as it always has, as with a rotated cursor in human
visuomotor adaptation studies.

- `Rotation`: φ fixed, the prism (visuomotor rotation) experiment: the reported path is the true
  one rotated about its start. A forward model linear in the command can absorb it.
- `PoseRotation`: φ linear in the elbow angle, from −φ_max at one end of its range over the star
  to +φ_max at the other (0 at its middle): the sensed velocity is then a product of the pose and
  the command, which only a state-dependent (granule × Purkinje) code can hold.
"""

from __future__ import annotations

import numpy as np


def rotate(d: np.ndarray, angle_rad: float) -> np.ndarray:
    """Vector `d` rotated counter-clockwise by `angle_rad`."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])


class Rotation:
    """The reported motion rotated by `degrees`, counter-clockwise positive (module docstring)."""

    def __init__(self, degrees: float):
        self.degrees = float(degrees)
        self.restart()

    def angle_rad(self, q: np.ndarray) -> float:
        """The rotation at joint angles `q` (rad): the same everywhere."""
        return np.deg2rad(self.degrees)

    def restart(self) -> None:
        """Forget the path: the next point given is reported as it is (`World.reset` calls it)."""
        self._true: np.ndarray | None = None
        self._reported: np.ndarray | None = None

    def __call__(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The reported point for true point `p` at joint angles `q`, one capture after the last."""
        p = np.asarray(p, float)
        if self._true is None:
            self._true, self._reported = p.copy(), p.copy()
        else:
            self._reported = self._reported + rotate(p - self._true, self.angle_rad(q))
            self._true = p.copy()
        return self._reported.copy()

    def path(self, points: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The reported path of a whole reach (true points and joint angles, one row per
        capture, from its start), as the camera reports it without noise."""
        out = np.empty((len(points), 2))
        out[0] = points[0]
        for k in range(1, len(points)):
            out[k] = out[k - 1] + rotate(np.asarray(points[k], float) - points[k - 1], self.angle_rad(q[k]))
        return out


class PoseRotation(Rotation):
    """`Rotation` by φ(q) = `degrees` · clip((2·q_e − lo − hi) / (hi − lo), −1, 1), q_e the joint
    `joint` (the elbow, the second controlled joint) and [lo, hi] its range (rad) over the task."""

    def __init__(self, degrees: float, joint_range_rad, joint: int = 1):
        self.lo, self.hi = (float(v) for v in joint_range_rad)
        if not self.hi > self.lo:
            raise ValueError(f"a pose-dependent rotation needs a joint range with hi > lo, got {joint_range_rad}")
        self.joint = int(joint)
        super().__init__(degrees)

    def angle_rad(self, q: np.ndarray) -> float:
        s = (2.0 * float(q[self.joint]) - self.lo - self.hi) / (self.hi - self.lo)
        return np.deg2rad(self.degrees) * float(np.clip(s, -1.0, 1.0))
