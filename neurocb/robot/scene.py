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
    """A slack 1-D flex clamped in a post at one end and in the tool's gripper at the other.

    Points 0 and 1 are pinned (the cord leaves the post horizontally); the last two points are
    held at the tool by ``connect`` constraints (``cable_grip`` on the last point, ``cable_clamp``
    on the one before), so the cord leaves the gripper along the tool's axis. Between them it
    hangs under gravity, longer than any distance from post to grip (docs/robot.md, "Geometry").

    Parameters
    ----------
    model : mujoco.MjModel
        The scene.  Its connect constraints are re-anchored here: MuJoCo computes the cable-side
        anchors from ``qpos0``, where the arm is not at the grip, so each is set to its cable
        point itself.
    flex : str
        Flex name (flexcomp bodies are ``<flex>_<i>``).
    grip, clamp : str
        The ``connect`` equalities holding the last point and the one before it at the tool.
    """

    def __init__(self, model: mujoco.MjModel, flex: str = "cable", grip: str = "cable_grip",
                 clamp: str = "cable_clamp") -> None:
        self.model = model
        fid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, flex)
        if fid < 0:
            raise KeyError(f"no flex named {flex!r} in the scene")
        self.vert_adr = int(model.flex_vertadr[fid])
        self.n_vert = int(model.flex_vertnum[fid])
        self.bodies = model.flex_vertbodyid[self.vert_adr:self.vert_adr + self.n_vert].copy()
        self.pinned = int(np.sum(self.bodies == 0))
        if self.bodies[0] != 0:
            raise ValueError(f"flex {flex!r} must be pinned to the world at point 0")
        edges = slice(int(model.flex_edgeadr[fid]), int(model.flex_edgeadr[fid] + model.flex_edgenum[fid]))
        self.length_m = float(model.flexedge_length0[edges].sum())
        self.held = []
        for name, point in ((grip, self.n_vert - 1), (clamp, self.n_vert - 2)):
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name) < 0:
                continue
            eq = model.equality(name)
            if int(model.eq_obj2id[eq.id]) != self.bodies[point]:
                raise ValueError(f"equality {name!r} must connect body1 (tool) to point {point} of {flex!r}")
            model.eq_data[eq.id, 3:6] = 0.0
            self.held.append((point, int(model.eq_obj1id[eq.id]), model.eq_data[eq.id, 0:3].copy()))
        if not self.held or self.held[0][0] != self.n_vert - 1:
            raise ValueError(f"equality {grip!r} must hold the last point of {flex!r} at the tool")
        self.grip_body, self.grip_local = self.held[0][1], self.held[0][2]
        self.mean_fraction = float(np.mean(np.linspace(0.0, 1.0, self.n_vert)))

    def anchor(self, data: mujoco.MjData) -> np.ndarray:
        """World position of the pinned end (3-D, metres)."""
        return data.flexvert_xpos[self.vert_adr].copy()

    def grip_point(self, data: mujoco.MjData) -> np.ndarray:
        """World position of the grip on the tool (needs kinematics of `data`)."""
        return self._on_tool(data, self.grip_body, self.grip_local)

    @staticmethod
    def _on_tool(data: mujoco.MjData, body: int, local: np.ndarray) -> np.ndarray:
        return data.xpos[body] + data.xmat[body].reshape(3, 3) @ local

    def place(self, data: mujoco.MjData) -> None:
        """Lay the cable at rest along a smooth hanging curve from the post's clamp to the tool's
        (after moving the arm): a cubic leaving each clamp along its direction, sagged until its
        length is the cable's, so that a short settle brings it to equilibrium."""
        mujoco.mj_kinematics(self.model, data)
        fixed = {k: data.xpos[0] + self.model.flex_vert[self.vert_adr + k] for k in range(self.pinned)}
        fixed.update({k: self._on_tool(data, body, local) for k, body, local in self.held})
        first, last = self.pinned - 1, min(k for k, _, _ in self.held)
        p0, p1 = fixed[first], fixed[last]
        t0 = p0 - fixed[first - 1] if first > 0 else p1 - p0
        t1 = fixed[last + 1] - p1 if last + 1 < self.n_vert else p1 - p0
        span = np.linalg.norm(p1 - p0)
        t0, t1 = (t / np.linalg.norm(t) * span for t in (t0, t1))
        s = np.linspace(0.0, 1.0, 401)[:, None]
        h = ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * t0 + (-2 * s**3 + 3 * s**2) * p1
             + (s**3 - s**2) * t1)
        seg = self.length_m / (self.n_vert - 1)
        want = seg * (last - first)

        def curve(sag: float) -> np.ndarray:
            return h - sag * 4 * s * (1 - s) * np.array([0.0, 0.0, 1.0])

        def length(points: np.ndarray) -> float:
            return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())

        lo, hi = 0.0, self.length_m
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if length(curve(mid)) < want else (lo, mid)
        points = curve(lo)
        arc = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))))
        for k in range(first + 1, self.n_vert):
            if k in fixed:
                target = fixed[k]
            else:
                target = np.array([np.interp(arc[-1] * (k - first) / (last - first), arc, points[:, i]) for i in range(3)])
            body = self.bodies[k]
            jnt = int(self.model.body_jntadr[body])
            qadr = int(self.model.jnt_qposadr[jnt])
            dadr = int(self.model.jnt_dofadr[jnt])
            data.qpos[qadr:qadr + 3] = target - self.model.body_pos[body]
            data.qvel[dadr:dadr + 3] = 0.0

    def centroid(self, data: mujoco.MjData) -> np.ndarray:
        """Mean of the cable's points (3-D, metres): the ground truth of the tracked centroid."""
        return data.flexvert_xpos[self.vert_adr:self.vert_adr + self.n_vert].mean(axis=0)
