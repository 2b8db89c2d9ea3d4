"""The arm's bodies as a viewer draws them: each shape, placed by its body's logged pose, lies
where MuJoCo itself puts the geom it stands for (``geom_xpos``/``geom_xmat``), in both scenes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from neurocb.config import load_config
from neurocb.robot import World
from neurocb.robot.bodies import SCENERY_GROUP

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "robot"


@pytest.fixture(scope="module", params=["ur3_reach.yaml", "ur3_deformable.yaml"])
def world(request):
    cfg = load_config(CONFIGS / request.param, ["camera.mode=ideal"])
    w = World.from_config(cfg)
    w.reset()
    for k in range(20):
        w.step(np.array([0.4, -0.3]))
    yield w
    w.close()


def _placed(body_pos, body_rot, shape):
    """A shape's centre and axes in the world, from its body's pose."""
    local = Rotation.from_quat(shape["quat_xyzw"])
    return body_pos + body_rot.apply(shape["pos"]), (body_rot * local).as_matrix()


def test_every_arm_geom_is_drawn_where_mujoco_puts_it(world):
    m, d = world.model, world.data
    names, pos, quat = world.link_poses()
    poses = {n: (p, Rotation.from_quat(q)) for n, p, q in zip(names, pos, quat)}
    shapes = world.link_shapes()
    for g in range(m.ngeom):
        body = m.body(int(m.geom_bodyid[g])).name
        if m.geom_group[g] == SCENERY_GROUP or m.geom_bodyid[g] == 0:
            continue
        size = m.geom_size[g]
        solids = [s for s in shapes[body] if s["kind"] == "cylinder" and s["size"][2] == pytest.approx(2 * size[1])
                  and s["size"][0] == pytest.approx(2 * size[0])]
        matches = []
        for s in solids:
            centre, axes = _placed(*poses[body], s)
            matches.append(np.allclose(centre, d.geom_xpos[g], atol=1e-9)
                           and np.allclose(axes[:, 2], d.geom_xmat[g].reshape(3, 3)[:, 2], atol=1e-9))
        assert any(matches), f"geom {g} of {body} is not drawn where MuJoCo has it"


def test_capsule_ends_and_the_marker(world):
    m, d = world.model, world.data
    names, pos, quat = world.link_poses()
    poses = {n: (p, Rotation.from_quat(q)) for n, p, q in zip(names, pos, quat)}
    spheres = {n: [_placed(*poses[n], s)[0] for s in shapes if s["kind"] == "sphere"]
               for n, shapes in world.link_shapes().items()}
    import mujoco

    for g in range(m.ngeom):
        if m.geom_type[g] != int(mujoco.mjtGeom.mjGEOM_CAPSULE) or m.geom_group[g] == SCENERY_GROUP:
            continue
        body = m.body(int(m.geom_bodyid[g])).name
        axis = d.geom_xmat[g].reshape(3, 3)[:, 2] * m.geom_size[g][1]
        for end in (d.geom_xpos[g] + axis, d.geom_xpos[g] - axis):
            assert min(np.linalg.norm(c - end) for c in spheres[body]) < 1e-9
    if world.cable is None:
        site = m.site(world.cfg.tracking.name)
        body = m.body(int(site.bodyid[0])).name
        assert min(np.linalg.norm(c - d.site_xpos[site.id]) for c in spheres[body]) < 1e-9
