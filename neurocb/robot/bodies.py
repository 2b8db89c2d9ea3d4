"""The arm's bodies as a viewer needs them: where each is now, and the shapes it is made of.

MuJoCo knows every body's world pose after each step (``data.xpos``, ``data.xquat``) and every
geom's shape, size and pose in its body's frame (model constants). A log that carries the poses
every cycle and the shapes once draws the arm as it moved (Foxglove's 3-D panel, through
``neurocb.runs.McapLogger.transforms`` and ``scene``). Shapes are plain mappings in the form
``McapLogger.scene`` takes: ``kind`` (sphere, cylinder, cube), ``pos`` and
``quat_xyzw`` in the body's frame, ``size`` (m: diameters and length, or a box's edges), ``rgba``.
"""

from __future__ import annotations

import mujoco
import numpy as np

SCENERY_GROUP = 0
"""Geom group of the scenery (floor, wall mount), left out of the arm's bodies."""


def arm_bodies(model: mujoco.MjModel) -> tuple[int, ...]:
    """Ids of the bodies of the arm: every body but the world that holds a geom outside the
    scenery group or a site (the flange, the tool and its marker), in model order."""
    keep = set()
    for g in range(model.ngeom):
        if model.geom_group[g] != SCENERY_GROUP and model.geom_bodyid[g] != 0:
            keep.add(int(model.geom_bodyid[g]))
    keep.update(int(model.site_bodyid[s]) for s in range(model.nsite) if model.site_bodyid[s] != 0)
    return tuple(sorted(keep))


def body_poses(model: mujoco.MjModel, data: mujoco.MjData, ids: tuple[int, ...]) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Names, world positions (n × 3, m) and orientations (n × 4 quaternions x, y, z, w) of
    bodies `ids` in state `data` (after ``mj_forward`` or a step)."""
    index = list(ids)
    quat_wxyz = data.xquat[index]
    return ([model.body(i).name for i in index], data.xpos[index].copy(),
            np.concatenate((quat_wxyz[:, 1:], quat_wxyz[:, :1]), axis=1))


def _rgba(model: mujoco.MjModel, matid: int, rgba: np.ndarray) -> list[float]:
    return (model.mat_rgba[matid] if matid >= 0 else rgba).tolist()


def _xyzw(quat_wxyz: np.ndarray) -> list[float]:
    w, x, y, z = (float(v) for v in quat_wxyz)
    return [x, y, z, w]


def geom_shapes(model: mujoco.MjModel, body: int) -> list[dict]:
    """The shapes of `body`'s geoms outside the scenery group, in the body's frame. A capsule is a
    cylinder with a sphere at each end; meshes, planes and other kinds are left out."""
    shapes = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body or model.geom_group[g] == SCENERY_GROUP:
            continue
        kind, size = mujoco.mjtGeom(int(model.geom_type[g])), model.geom_size[g]
        pos, quat = model.geom_pos[g], model.geom_quat[g]
        rgba = _rgba(model, int(model.geom_matid[g]), model.geom_rgba[g])
        base = {"pos": pos.tolist(), "quat_xyzw": _xyzw(quat), "rgba": rgba}
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            shapes.append({**base, "kind": "sphere", "size": [2 * size[0]] * 3})
        elif kind == mujoco.mjtGeom.mjGEOM_BOX:
            shapes.append({**base, "kind": "cube", "size": (2 * size[:3]).tolist()})
        elif kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
            r, half = float(size[0]), float(size[1])
            shapes.append({**base, "kind": "cylinder", "size": [2 * r, 2 * r, 2 * half]})
            if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                axis = np.zeros(3)
                mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, half]), quat)
                for end in (pos + axis, pos - axis):
                    shapes.append({**base, "kind": "sphere", "pos": end.tolist(), "size": [2 * r] * 3})
    return shapes


def site_shape(model: mujoco.MjModel, name: str) -> tuple[str, dict]:
    """The body name and the shape (a sphere of the site's size and colour, in the body's frame)
    of site `name`, e.g. the tracked marker."""
    s = model.site(name)
    rgba = _rgba(model, int(s.matid[0]), s.rgba)
    return model.body(int(s.bodyid[0])).name, {"kind": "sphere", "pos": s.pos.tolist(), "quat_xyzw": _xyzw(s.quat),
                                              "size": [2 * float(s.size[0])] * 3, "rgba": rgba}
