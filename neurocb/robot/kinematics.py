"""Analytic kinematics of the tracked point for the controlled joint pair (docs/model.md §9, §10).

The two controlled joints have parallel vertical axes, so the tracked point moves in a
horizontal plane as the tip of a two-link arm: joint a at ``o``, joint b at ``o + R(s·Δa)·u1``,
the point at ``o + R(s·Δa)·(u1 + R(s·Δb)·u2)``, where Δ are angle changes from a reference pose
and ``s = ±1`` is the axes' direction along world z.  The link vectors ``u1``, ``u2`` (tool
offset included) are measured on the MuJoCo model at the reference pose, so the geometry has
one source, the MJCF.  For a taut cable the tracked centroid is taken quasi-statically as
``A + f·(g − A)``: anchor A, grip point g, f the mean fraction of the cable's points along it.
"""

from __future__ import annotations

import os
from typing import Callable, Mapping, Sequence

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["PlanarPair", "UnreachableError"]


class UnreachableError(ValueError):
    """No joint pair within the task ranges puts the tracked point at the requested target."""


def _rot(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def _wrap_into(q: float, lo: float, hi: float, tol: float = 1e-9) -> float | None:
    """The representative q + 2πk inside [lo - tol, hi + tol], or None."""
    k = np.ceil((lo - tol - q) / (2 * np.pi))
    q = q + 2 * np.pi * k
    return float(min(max(q, lo), hi)) if q <= hi + tol else None


class PlanarPair:
    """Forward and inverse kinematics of the tracked point in world (x, y), metres / radians.

    Use :meth:`from_model`; the constructor takes the measured geometry.
    """

    def __init__(self, joints: tuple[str, str], origin: np.ndarray, u1: np.ndarray, u2: np.ndarray,
                 q_ref: np.ndarray, sign: float, ranges_rad: np.ndarray,
                 anchor: np.ndarray | None = None, fraction: float = 1.0) -> None:
        self.joints = joints
        self.origin, self.u1, self.u2 = (np.asarray(v, float) for v in (origin, u1, u2))
        self.q_ref = np.asarray(q_ref, float)
        self.sign = float(sign)
        self.ranges_rad = np.asarray(ranges_rad, float)
        self.anchor = None if anchor is None else np.asarray(anchor, float)
        self.fraction = float(fraction)

    @classmethod
    def from_model(cls, model: mujoco.MjModel, pose_rad: Mapping[str, float], joints: Sequence[str],
                   point: Callable[[mujoco.MjData], np.ndarray], ranges_rad: np.ndarray,
                   anchor: np.ndarray | None = None, fraction: float = 1.0) -> PlanarPair:
        """Measure the link vectors on `model` at `pose_rad`.

        Parameters
        ----------
        point : callable
            World position (3-D) of the point carried by the distal link (a site, or the grip).
        anchor, fraction
            Quasi-static cable model (see module docstring); None for a rigid point.
        """
        data = mujoco.MjData(model)
        for name, q in pose_rad.items():
            data.qpos[model.joint(name).qposadr[0]] = q
        mujoco.mj_kinematics(model, data)
        a, b = (data.joint(n) for n in joints)
        if abs(abs(a.xaxis[2]) - 1) > 1e-9 or abs(abs(b.xaxis[2]) - 1) > 1e-9:
            raise ValueError(f"joints {tuple(joints)} must have vertical axes in the scene")
        if a.xaxis[2] * b.xaxis[2] < 0:
            raise ValueError(f"joints {tuple(joints)} must turn the same way")
        pa, pb, p = a.xanchor[:2].copy(), b.xanchor[:2].copy(), np.asarray(point(data))[:2].copy()
        q_ref = np.array([pose_rad[n] for n in joints])
        return cls(tuple(joints), pa, pb - pa, p - pb, q_ref, np.sign(a.xaxis[2]), ranges_rad,
                   None if anchor is None else np.asarray(anchor)[:2], fraction)

    @property
    def link_lengths_m(self) -> tuple[float, float]:
        """|u1| (joint a to joint b) and |u2| (joint b to the carried point)."""
        return float(np.linalg.norm(self.u1)), float(np.linalg.norm(self.u2))

    def carried(self, q: np.ndarray) -> np.ndarray:
        """World (x, y) of the point carried by the distal link at joint angles `q`."""
        d = self.sign * (np.asarray(q, float) - self.q_ref)
        return self.origin + _rot(d[0]) @ (self.u1 + _rot(d[1]) @ self.u2)

    def fk(self, q: np.ndarray) -> np.ndarray:
        """World (x, y) of the tracked point at joint angles `q` (rad)."""
        g = self.carried(q)
        return g if self.anchor is None else self.anchor + self.fraction * (g - self.anchor)

    def ik(self, x: np.ndarray) -> np.ndarray:
        """Joint angles (rad) within the task ranges that put the tracked point at `x`.

        Of the two elbow branches the one inside the ranges is returned (the one nearer the
        ranges' centre if both are).

        Raises
        ------
        UnreachableError
            If neither branch lies within the ranges.
        """
        x = np.asarray(x, float)
        g = x if self.anchor is None else self.anchor + (x - self.anchor) / self.fraction
        r = g - self.origin
        l1, l2 = self.link_lengths_m
        c = (r @ r - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        if abs(c) > 1 + 1e-12:
            raise UnreachableError(f"target {x.tolist()} m is {np.linalg.norm(r):.4f} m from joint "
                                   f"{self.joints[0]}, outside [{abs(l1 - l2):.4f}, {l1 + l2:.4f}] m")
        gamma = np.arctan2(self.u2[1], self.u2[0]) - np.arctan2(self.u1[1], self.u1[0])
        found = []
        for branch in (1.0, -1.0):
            beta = branch * np.arccos(np.clip(c, -1.0, 1.0)) - gamma
            w = self.u1 + _rot(beta) @ self.u2
            alpha = np.arctan2(r[1], r[0]) - np.arctan2(w[1], w[0])
            q = self.q_ref + self.sign * np.array([alpha, beta])
            wrapped = [_wrap_into(qi, lo, hi) for qi, (lo, hi) in zip(q, self.ranges_rad)]
            if None not in wrapped:
                found.append(np.array(wrapped))
        if not found:
            lo_hi = [f"{n} in [{np.rad2deg(lo):.1f}, {np.rad2deg(hi):.1f}] deg"
                     for n, (lo, hi) in zip(self.joints, self.ranges_rad)]
            raise UnreachableError(f"target {x.tolist()} m is not reachable with {', '.join(lo_hi)}")
        centre = self.ranges_rad.mean(axis=1)
        return min(found, key=lambda q: float(np.sum((q - centre) ** 2)))
