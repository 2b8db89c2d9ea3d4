"""Motor babbling (docs/model.md §6): random joint targets, linear joint-space moves, every cycle sensed.

The arm starts at the config pose and moves toward each target q_d in turn at a constant joint
speed along the straight line in joint space, until within `tolerance` or `max_cycles` control
cycles. Every cycle records what the sensors report (encoders q, q̇; camera x, v) and the command.
The data set is what DM learns from and what the cerebellum's SOA places its mossy-fibre
centres with.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .reach import log_scene, log_state

FIELDS = ("t_s", "q", "qdot", "x", "v", "seen", "u", "target")


@dataclass
class BabbleData:
    """Per control cycle: time (s), joint angles (rad), joint velocities (rad/s), camera point
    (m) and velocity (m/s), whether the camera saw the point, the command (rad/s), target index;
    plus the joint targets themselves (rad)."""

    t_s: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    x: np.ndarray
    v: np.ndarray
    seen: np.ndarray
    u: np.ndarray
    target: np.ndarray
    targets: np.ndarray

    def __len__(self) -> int:
        return len(self.t_s)

    def save(self, path: str | Path) -> None:
        np.savez_compressed(path, targets=self.targets, **{f: getattr(self, f) for f in FIELDS})

    @classmethod
    def load(cls, path: str | Path) -> "BabbleData":
        with np.load(path) as data:
            return cls(**{f: data[f] for f in (*FIELDS, "targets")})


def joint_targets(ranges_rad: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """n joint targets drawn uniformly inside the task ranges (rad)."""
    lo, hi = ranges_rad[:, 0], ranges_rad[:, 1]
    return lo + (hi - lo) * rng.random((n, len(lo)))


def babble(world, targets: np.ndarray, *, joint_speed_rad_s: float, tolerance_rad: float,
           max_cycles: int, logger=None, progress: Callable[[int], None] | None = None) -> BabbleData:
    """Visit `targets` in order (rad); returns every cycle's sensor readings.

    `world` is a `neurocb.robot.World`; `logger`, if given, receives joint states, camera poses,
    the arm's bodies and camera frames (`reach.log_state`), the current target (`event`) and each
    move as a segment (`segment`).
    """
    obs = world.reset()
    step_rad = joint_speed_rad_s * world.cycle_s
    rows: dict[str, list] = {f: [] for f in FIELDS}
    cycle = 0
    if logger is not None:
        log_scene(logger, world, obs.t_s)
        log_state(logger, world, obs, cycle)
    for k, q_d in enumerate(targets):
        start_s = obs.t_s
        if logger is not None:
            logger.event("/protocol/phase", obs.t_s, {"phase": "babble", "target": k, "q_d_rad": q_d.tolist()})
        for _ in range(max_cycles):
            error = q_d - obs.q
            distance = float(np.linalg.norm(error))
            if distance < tolerance_rad:
                break
            u = error / distance * (joint_speed_rad_s if distance > step_rad else distance / world.cycle_s)
            obs = world.step(u)
            for f, value in (("t_s", obs.t_s), ("q", obs.q), ("qdot", obs.qdot), ("x", obs.x), ("v", obs.v),
                             ("seen", obs.seen), ("u", u), ("target", k)):
                rows[f].append(value)
            cycle += 1
            if logger is not None:
                log_state(logger, world, obs, cycle)
        if logger is not None:
            logger.segment(start_s, obs.t_s, "babble", {"target": k, "q_d_rad": q_d.tolist()})
        if progress is not None:
            progress(1)
    return BabbleData(targets=np.asarray(targets, float), **{f: np.asarray(v) for f, v in rows.items()})
