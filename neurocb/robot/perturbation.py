"""Perturbations of what the camera reports, for adaptation experiments (docs/adaptation.md).

A perturbation maps the true tracked point p (world x, y) and the controlled joint angles q at
the moment of capture to the point the camera reports, before the sensor noise is added and the
velocity is estimated from consecutive captures: the controller, and the cerebellum through the
sensed velocity, see a distorted world while the arm moves as it always has, as behind prisms
or a rotated cursor in human adaptation studies.

- `Rotation`: the point rotated about a centre (the star's) by a fixed angle: the visuomotor
  rotation (prism) experiment. A forward model linear in the command can absorb it.
- `PoseRotation`: the same rotation by an angle that varies with the elbow angle, linearly from
  −φ at one end of its range over the star to +φ at the other (0 at its middle): the sensed
  velocity is then a product of the pose and the command, which only a state-dependent (granule
  × Purkinje) code can hold.
"""

from __future__ import annotations

import numpy as np


def rotate(x: np.ndarray, centre: np.ndarray, angle_rad: float) -> np.ndarray:
    """`x` rotated counter-clockwise by `angle_rad` about `centre`."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    d = np.asarray(x, float) - centre
    return centre + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])


class Rotation:
    """The reported point rotated about `centre` (m) by `degrees`, counter-clockwise positive."""

    def __init__(self, centre, degrees: float):
        self.centre = np.asarray(centre, float)
        self.degrees = float(degrees)

    def angle_rad(self, q: np.ndarray) -> float:
        """The rotation at joint angles `q` (rad): the same everywhere."""
        return np.deg2rad(self.degrees)

    def __call__(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        return rotate(p, self.centre, self.angle_rad(q))


class PoseRotation(Rotation):
    """`Rotation` by φ(q) = `degrees` · clip((2·q_e − lo − hi) / (hi − lo), −1, 1), q_e the joint
    `joint` (the elbow, the second controlled joint) and [lo, hi] its range (rad) over the task."""

    def __init__(self, centre, degrees: float, joint_range_rad, joint: int = 1):
        super().__init__(centre, degrees)
        self.lo, self.hi = (float(v) for v in joint_range_rad)
        if not self.hi > self.lo:
            raise ValueError(f"a pose-dependent rotation needs a joint range with hi > lo, got {joint_range_rad}")
        self.joint = int(joint)

    def angle_rad(self, q: np.ndarray) -> float:
        s = (2.0 * float(q[self.joint]) - self.lo - self.hi) / (self.hi - self.lo)
        return np.deg2rad(self.degrees) * float(np.clip(s, -1.0, 1.0))
