"""Perturbations of the camera's report (`robot.perturbation`, docs/adaptation.md): the rotations
against rotations written out by hand, and the `World.perturbation` hook against the true point
of an unperturbed twin world driven by the same commands."""

from __future__ import annotations

import numpy as np
import pytest
from _robot_cfg import load_robot, with_camera

from neurocb.robot import World
from neurocb.robot.perturbation import PoseRotation, Rotation

CENTRE = np.array([0.313, 0.018])


def _by_hand(p, centre, degrees):
    """p rotated counter-clockwise about `centre`, the rotation matrix spelt out."""
    a = np.deg2rad(degrees)
    r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return centre + r @ (np.asarray(p, float) - centre)


@pytest.mark.parametrize(("degrees", "offset", "expected"), [
    (90, [1.0, 0.0], [0.0, 1.0]),
    (90, [0.0, 1.0], [-1.0, 0.0]),
    (-90, [1.0, 0.0], [0.0, -1.0]),
    (180, [0.3, -0.2], [-0.3, 0.2]),
    (0, [0.3, -0.2], [0.3, -0.2]),
])
def test_rotation_moves_points_as_a_counter_clockwise_rotation_about_the_centre(degrees, offset, expected):
    rot = Rotation(CENTRE, degrees)
    out = rot(CENTRE + np.array(offset), np.zeros(2))
    np.testing.assert_allclose(out, CENTRE + np.array(expected), atol=1e-12)
    np.testing.assert_allclose(rot(CENTRE, np.zeros(2)), CENTRE, atol=1e-15)


def test_rotation_keeps_distances_to_the_centre_and_ignores_the_pose(rng):
    rot = Rotation(CENTRE, 37.0)
    for _ in range(20):
        p = CENTRE + rng.normal(0, 0.05, 2)
        q = rng.uniform(-3, 0, 2)
        out = rot(p, q)
        assert np.linalg.norm(out - CENTRE) == pytest.approx(np.linalg.norm(p - CENTRE), rel=1e-12)
        np.testing.assert_allclose(out, _by_hand(p, CENTRE, 37.0), atol=1e-12)
        assert rot.angle_rad(q) == pytest.approx(np.deg2rad(37.0))


def test_pose_rotation_runs_from_minus_to_plus_phi_over_the_elbow_range_and_is_clipped_beyond():
    lo, hi, phi = -0.9, -0.2, 40.0
    rot = PoseRotation(CENTRE, phi, (lo, hi))
    shoulder = -2.6  # the first controlled joint: it must not matter

    def angle_deg(elbow):
        return np.rad2deg(rot.angle_rad(np.array([shoulder, elbow])))

    assert angle_deg(lo) == pytest.approx(-phi)
    assert angle_deg(hi) == pytest.approx(phi)
    assert angle_deg((lo + hi) / 2) == pytest.approx(0.0, abs=1e-12)
    assert angle_deg(lo + (hi - lo) / 4) == pytest.approx(-phi / 2)
    assert angle_deg(lo + 0.75 * (hi - lo)) == pytest.approx(phi / 2)
    assert angle_deg(lo - 0.5) == pytest.approx(-phi) and angle_deg(hi + 0.5) == pytest.approx(phi)
    assert rot.angle_rad(np.array([shoulder + 1.0, -0.3])) == rot.angle_rad(np.array([shoulder, -0.3]))
    q = np.array([shoulder, lo + 0.75 * (hi - lo)])
    p = CENTRE + np.array([0.05, 0.01])
    np.testing.assert_allclose(rot(p, q), _by_hand(p, CENTRE, phi / 2), atol=1e-12)


def test_pose_rotation_reads_the_joint_it_is_given_and_needs_a_range():
    rot = PoseRotation(CENTRE, 30.0, (0.0, 1.0), joint=0)
    assert np.rad2deg(rot.angle_rad(np.array([1.0, -5.0]))) == pytest.approx(30.0)
    for bad in ((0.5, 0.5), (1.0, 0.0)):
        with pytest.raises(ValueError, match="hi > lo"):
            PoseRotation(CENTRE, 30.0, bad)


# -- the World hook --------------------------------------------------------------------------

COMMANDS = [np.array([0.4, -0.3 + 0.04 * k]) for k in range(12)]


def _world(**sensors):
    cfg = with_camera(load_robot("ur3_reach", **{"dead_time_cycles": 0, "noise_std_m": 0.0, **sensors}), mode="ideal")
    return World.from_config(cfg, np.random.default_rng(7))


def test_the_world_reports_the_rotated_point_and_velocity_and_none_restores_the_truth():
    """Dead time 0, no noise: the perturbed world's x is the hand-rotated true point of the same
    cycle, its v the hand-rotated v of an unperturbed twin, its joints the twin's (the arm moves as
    it always has); with the perturbation removed x is the true point again at once and v the
    twin's once the velocity window holds no perturbed frame."""
    frames = 3
    perturbed, plain = _world(velocity_frames=frames), _world(velocity_frames=frames)
    perturbed.perturbation = Rotation(CENTRE, 30.0)
    perturbed.reset(), plain.reset()
    for u in COMMANDS[:8]:
        a, b = perturbed.step(u), plain.step(u)
        np.testing.assert_array_equal(a.q, b.q)
        truth = perturbed.true_point()
        np.testing.assert_allclose(truth, plain.true_point(), atol=1e-15)
        np.testing.assert_allclose(b.x, truth, atol=1e-12)
        np.testing.assert_allclose(a.x, _by_hand(truth, CENTRE, 30.0), atol=1e-12)
        np.testing.assert_allclose(a.v, _by_hand(b.v, np.zeros(2), 30.0), atol=1e-9)
    assert np.linalg.norm(b.v) > 0.01 and np.linalg.norm(a.x - b.x) > 0.001, "the arm must have moved"
    perturbed.perturbation = None
    for k, u in enumerate(COMMANDS[8:]):
        a, b = perturbed.step(u), plain.step(u)
        np.testing.assert_allclose(a.x, perturbed.true_point(), atol=1e-12)
        if k >= frames:
            np.testing.assert_allclose(a.v, b.v, atol=1e-9)
    perturbed.close(), plain.close()


def test_a_pose_rotation_in_the_world_uses_the_joint_angles_of_the_capture():
    lo, hi = -0.9, -0.3
    world = _world(velocity_frames=1)
    world.perturbation = PoseRotation(CENTRE, 40.0, (lo, hi))
    world.reset()
    angles = []
    for u in COMMANDS:
        obs = world.step(u)
        s = np.clip((2 * obs.q[1] - lo - hi) / (hi - lo), -1, 1)
        angles.append(40.0 * s)
        np.testing.assert_allclose(obs.x, _by_hand(world.true_point(), CENTRE, 40.0 * s), atol=1e-12)
    assert np.ptp(angles) > 1.0, "the elbow must have moved enough to change the rotation"
    world.close()


def test_the_noise_is_added_after_the_perturbation():
    """Same noise stream: the perturbed report minus the rotated truth is the twin's report minus
    the truth, draw for draw (the noise itself is not rotated)."""
    perturbed, plain = _world(noise_std_m=0.001), _world(noise_std_m=0.001)
    perturbed.perturbation = Rotation(CENTRE, 60.0)
    perturbed.reset(), plain.reset()
    for u in COMMANDS[:6]:
        a, b = perturbed.step(u), plain.step(u)
        truth = plain.true_point()
        np.testing.assert_allclose(a.x - _by_hand(truth, CENTRE, 60.0), b.x - truth, atol=1e-12)
        assert np.linalg.norm(b.x - truth) > 1e-5
    perturbed.close(), plain.close()
