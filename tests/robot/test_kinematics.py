"""MJCF kinematics against the DH chain (docs/model.md §9); IK, Jacobian and the radial star (docs/model.md §10)."""

import mujoco
import numpy as np
import pytest
from matplotlib.path import Path as Polygon

from neurocb.robot import UnreachableError, World
from neurocb.robot.arm import ARM_JOINTS
from neurocb.robot.scene import load_model

from _robot_cfg import load_robot, with_camera

# Universal Robots' published UR3 (CB3) standard-DH parameters, docs/model.md §9.
D = [0.1519, 0.0, 0.0, 0.11235, 0.08535, 0.0819]
A = [0.0, -0.24365, -0.21325, 0.0, 0.0, 0.0]
ALPHA = [np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0]
FRAME_BODIES = ["upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link", "flange"]


def dh_frames(q):
    """Standard DH: T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i); returns frames 1..6 in the base."""
    frames, t = [], np.eye(4)
    for qi, d, a, al in zip(q, D, A, ALPHA):
        c, s, ca, sa = np.cos(qi), np.sin(qi), np.cos(al), np.sin(al)
        t = t @ np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s], [0, sa, ca, d], [0, 0, 0, 1]])
        frames.append(t)
    return frames


def test_mjcf_matches_dh_chain(rng):
    model = load_model("reach", 0.001)
    data = mujoco.MjData(model)
    base = model.body("base").id
    worst = 0.0
    for _ in range(200):
        q = rng.uniform(-2 * np.pi, 2 * np.pi, 6)
        for name, qi in zip(ARM_JOINTS, q):
            data.qpos[model.joint(name).qposadr[0]] = qi
        mujoco.mj_kinematics(model, data)
        r0, p0 = data.xmat[base].reshape(3, 3), data.xpos[base]
        for frame, body in zip(dh_frames(q), FRAME_BODIES):
            b = model.body(body).id
            worst = max(worst, np.abs(r0.T @ (data.xpos[b] - p0) - frame[:3, 3]).max())
        flange = data.site("flange")
        assert np.allclose(r0.T @ flange.xmat.reshape(3, 3), frame[:3, :3], atol=1e-12)
        assert np.abs(r0.T @ (flange.xpos - p0) - frame[:3, 3]).max() < 1e-9
    assert worst < 1e-9


@pytest.mark.parametrize("name", ["ur3_reach", "ur3_deformable"])
def test_planar_fk_ik_and_jacobian(name, rng):
    cfg = load_robot(name, noise_std_m=0.0)
    world = World.from_config(with_camera(cfg, mode="ideal"))
    lo, hi = world.ranges_rad.T
    for q in rng.uniform(lo, hi, (12, 2)):
        x = world.fk(q)
        assert np.allclose(world.ik(x), q, atol=1e-9)
        if world.cable is None:
            world.reset(q)
            assert np.abs(world.true_point() - x).max() < 1e-9
            j = world.jacobian()
            eps = 1e-6
            fd = np.column_stack([(world.fk(q + eps * e) - world.fk(q - eps * e)) / (2 * eps) for e in np.eye(2)])
            assert np.allclose(j, fd, atol=1e-8)
    far = world.fk(world.ranges_rad.mean(axis=1)) + np.array([1.0, 1.0])
    with pytest.raises(UnreachableError):
        world.ik(far)


def test_radial_star_inside_reachable_set():
    """All 8 targets (45 deg apart, 7 cm from the configured centre) and the straight paths to
    them lie inside the image of the joint-range rectangle, at least MARGIN_M from its edge."""
    margin_m = 0.007
    cfg = load_robot("ur3_reach")
    world = World.from_config(with_camera(cfg, mode="ideal"))
    (a0, a1), (b0, b1) = world.ranges_rad
    n = 200
    edge = ([(a, b0) for a in np.linspace(a0, a1, n)] + [(a1, b) for b in np.linspace(b0, b1, n)]
            + [(a, b1) for a in np.linspace(a1, a0, n)] + [(a0, b) for b in np.linspace(b1, b0, n)])
    boundary = np.array([world.fk(np.array(q)) for q in edge])
    dets = []
    for q in np.stack(np.meshgrid(np.linspace(a0, a1, 6), np.linspace(b0, b1, 6)), -1).reshape(-1, 2):
        world.reset(q)
        dets.append(np.linalg.det(world.jacobian()))
    assert np.all(np.sign(dets) == np.sign(dets[0])), "singular inside the ranges: edge image is not the boundary"

    centre = np.array(cfg.workspace.centre_m)
    angles = np.deg2rad(45.0 * np.arange(8))
    targets = centre + 0.07 * np.column_stack([np.cos(angles), np.sin(angles)])
    path_pts = np.array([centre + s * (t - centre) for t in targets for s in np.linspace(0, 1, 15)])
    inside = Polygon(boundary).contains_points(path_pts)
    assert inside.all()
    a, b = boundary, np.roll(boundary, -1, axis=0)
    ab = b - a
    dist = [np.min(np.linalg.norm(a + np.clip(((p - a) * ab).sum(1) / (ab * ab).sum(1).clip(1e-30), 0, 1)[:, None] * ab - p,
                                  axis=1)) for p in path_pts]
    assert min(dist) > margin_m, f"star margin {min(dist) * 1000:.2f} mm"
    for t in targets:
        q = world.ik(t)
        assert np.all(q >= world.ranges_rad[:, 0]) and np.all(q <= world.ranges_rad[:, 1])
