"""The UR3 arm in a MuJoCo scene: joints by name, pose, integrated-velocity servos (docs/model.md §9)."""

from __future__ import annotations

import os
from typing import Mapping, Sequence

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["ARM_JOINTS", "Arm"]

ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
"""Joint names in the MJCF, base to flange; actuator of joint j is ``servo_<j>``."""


class Arm:
    """Joint addressing and servo commands of the UR3 in `model`.

    Each joint is driven by an ``intvelocity`` actuator: its control is the speed of a position
    setpoint (the actuator's activation), clamped by ``ctrlrange`` to UR3's joint speed limits
    (180 deg/s base/shoulder/elbow, 360 deg/s wrists) and by ``actrange`` to the joint's task
    range, so joints track commanded velocities, hold their pose and stop at a range bound.

    Parameters
    ----------
    model : mujoco.MjModel
        The scene.
    controlled : sequence of str
        Names of the commanded joints.
    ranges_rad : array (n_controlled, 2), optional
        Task ranges of the controlled joints; the servo setpoint is clamped to them.
    """

    def __init__(self, model: mujoco.MjModel, controlled: Sequence[str],
                 ranges_rad: np.ndarray | None = None) -> None:
        self.model = model
        self.controlled = tuple(controlled)
        joints = [model.joint(n) for n in ARM_JOINTS]
        self.qpos_adr = np.array([int(j.qposadr[0]) for j in joints])
        self.dof_adr = np.array([int(j.dofadr[0]) for j in joints])
        self.act_id = np.array([model.actuator(f"servo_{n}").id for n in ARM_JOINTS])
        self.act_adr = np.array([int(model.actuator_actadr[i]) for i in self.act_id])
        self.ctrl_idx = np.array([ARM_JOINTS.index(n) for n in self.controlled])
        self.speed_limit_rad_s = model.actuator_ctrlrange[self.act_id[self.ctrl_idx], 1].copy()
        if ranges_rad is not None:
            model.actuator_actrange[self.act_id[self.ctrl_idx]] = np.asarray(ranges_rad, float)

    @property
    def controlled_dofs(self) -> np.ndarray:
        """DoF indices of the controlled joints (columns of a MuJoCo Jacobian)."""
        return self.dof_adr[self.ctrl_idx]

    def set_pose(self, data: mujoco.MjData, pose_rad: Mapping[str, float]) -> None:
        """Teleport: joint angles (all joints named in `pose_rad`), zero velocity, setpoints there."""
        for name, q in pose_rad.items():
            i = ARM_JOINTS.index(name)
            data.qpos[self.qpos_adr[i]] = q
            data.qvel[self.dof_adr[i]] = 0.0
            data.act[self.act_adr[i]] = q
        data.ctrl[self.act_id] = 0.0

    def command(self, data: mujoco.MjData, u_rad_s: np.ndarray) -> np.ndarray:
        """Set controlled joints' velocity commands; others hold. Returns the clipped command."""
        u = np.clip(np.asarray(u_rad_s, float), -self.speed_limit_rad_s, self.speed_limit_rad_s)
        data.ctrl[self.act_id] = 0.0
        data.ctrl[self.act_id[self.ctrl_idx]] = u
        return u

    def q(self, data: mujoco.MjData) -> np.ndarray:
        """Controlled joint angles (rad), as the encoders read them."""
        return data.qpos[self.qpos_adr[self.ctrl_idx]].copy()

    def qdot(self, data: mujoco.MjData) -> np.ndarray:
        """Controlled joint velocities (rad/s)."""
        return data.qvel[self.dof_adr[self.ctrl_idx]].copy()
