"""Scene files and the deformable object (docs/model.md §9; docs/robot.md, "Geometry").

Scenes live in ``assets/ur3/scene_<name>.xml``; each includes the arm (``ur3.xml``).  The
deformable scene's cable is a 1-D ``flexcomp`` pinned to a post at point 0 and held at the tool's
grip by a ``connect`` constraint (``cable_grip``).
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from ..config.scenes import SCENE_DIR  # noqa: E402

__all__ = ["ASSETS", "Cable", "load_model"]

ASSETS = SCENE_DIR


def load_model(scene: str, timestep_s: float) -> mujoco.MjModel:
    """Compile ``scene_<scene>.xml`` with the physics step `timestep_s` (seconds)."""
    path = ASSETS / f"scene_{scene}.xml"
    if not path.is_file():
        known = sorted(p.stem.removeprefix("scene_") for p in ASSETS.glob("scene_*.xml"))
        raise FileNotFoundError(f"no scene {scene!r} in {ASSETS} (known: {known})")
    model = mujoco.MjModel.from_xml_path(str(path))
    model.opt.timestep = timestep_s
    return model


class Cable:
    """A taut 1-D flex between a pinned point and the tool's grip.

    Parameters
    ----------
    model : mujoco.MjModel
        The scene.  Its connect constraint is re-anchored here: MuJoCo computes the cable-side
        anchor from ``qpos0``, where the arm is not at the grip, so it is set to the last cable
        point itself.
    flex : str
        Flex name (flexcomp bodies are ``<flex>_<i>``).
    grip : str
        The ``connect`` equality holding the last point at the tool.
    """

    def __init__(self, model: mujoco.MjModel, flex: str = "cable", grip: str = "cable_grip") -> None:
        self.model = model
        fid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, flex)
        if fid < 0:
            raise KeyError(f"no flex named {flex!r} in the scene")
        self.vert_adr = int(model.flex_vertadr[fid])
        self.n_vert = int(model.flex_vertnum[fid])
        self.bodies = model.flex_vertbodyid[self.vert_adr:self.vert_adr + self.n_vert].copy()
        if self.bodies[0] != 0:
            raise ValueError(f"flex {flex!r} must be pinned to the world at point 0")
        eq = model.equality(grip)
        self.eq_id = eq.id
        self.grip_body = int(model.eq_obj1id[eq.id])
        self.grip_local = model.eq_data[eq.id, 0:3].copy()
        if int(model.eq_obj2id[eq.id]) != self.bodies[-1]:
            raise ValueError(f"equality {grip!r} must connect body1 (tool) to the last point of {flex!r}")
        model.eq_data[eq.id, 3:6] = 0.0
        self.mean_fraction = float(np.mean(np.linspace(0.0, 1.0, self.n_vert)))

    def anchor(self, data: mujoco.MjData) -> np.ndarray:
        """World position of the pinned end (3-D, metres)."""
        return data.flexvert_xpos[self.vert_adr].copy()

    def grip_point(self, data: mujoco.MjData) -> np.ndarray:
        """World position of the grip on the tool (needs kinematics of `data`)."""
        return data.xpos[self.grip_body] + data.xmat[self.grip_body].reshape(3, 3) @ self.grip_local

    def place(self, data: mujoco.MjData) -> None:
        """Lay the cable straight from its anchor to the grip, at rest (after moving the arm)."""
        mujoco.mj_kinematics(self.model, data)
        a = data.xpos[self.bodies[0]] + self.model.flex_vert[self.vert_adr]
        g = self.grip_point(data)
        for k, body in enumerate(self.bodies[1:], start=1):
            target = a + (g - a) * k / (self.n_vert - 1)
            jnt = int(self.model.body_jntadr[body])
            qadr = int(self.model.jnt_qposadr[jnt])
            dadr = int(self.model.jnt_dofadr[jnt])
            data.qpos[qadr:qadr + 3] = target - self.model.body_pos[body]
            data.qvel[dadr:dadr + 3] = 0.0

    def centroid(self, data: mujoco.MjData) -> np.ndarray:
        """Mean of the cable's points (3-D, metres): the ground truth of the tracked centroid."""
        return data.flexvert_xpos[self.vert_adr:self.vert_adr + self.n_vert].mean(axis=0)
