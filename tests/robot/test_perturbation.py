"""Perturbations of the camera's report (`robot.perturbation`, docs/adaptation.md): the rotated
motion against rotations written out by hand, and the `World.perturbation` hook against the true point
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
def test_rotation_turns_each_displacement_counter_clockwise_from_where_the_report_starts(degrees, offset, expected):
    rot = Rotation(degrees)
    np.testing.assert_allclose(rot(CENTRE, np.zeros(2)), CENTRE, atol=1e-15)
    out = rot(CENTRE + np.array(offset), np.zeros(2))
    np.testing.assert_allclose(out, CENTRE + np.array(expected), atol=1e-12)


def test_a_uniform_rotation_reports_the_path_rotated_about_its_start_and_ignores_the_pose(rng):
    rot = Rotation(37.0)
    start = CENTRE + rng.normal(0, 0.01, 2)
    points = start + np.cumsum(rng.normal(0, 0.01, (20, 2)), axis=0)
    points[0] = start
    q = rng.uniform(-3, 0, (20, 2))
    online = np.array([rot(p, qk) for p, qk in zip(points, q)])
    by_hand = np.array([_by_hand(p, start, 37.0) for p in points])
    np.testing.assert_allclose(online, by_hand, atol=1e-12)
    np.testing.assert_allclose(rot.path(points, q), by_hand, atol=1e-12)
    assert rot.angle_rad(q[3]) == pytest.approx(np.deg2rad(37.0))
    rot.restart()
    np.testing.assert_allclose(rot(points[5], q[5]), points[5], atol=0), "a restart reports the point as it is"


def test_pose_rotation_runs_from_minus_to_plus_phi_over_the_elbow_range_and_is_clipped_beyond():
    lo, hi, phi = -0.9, -0.2, 40.0
    rot = PoseRotation(phi, (lo, hi))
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


def test_pose_rotation_turns_each_step_by_the_angle_of_the_pose_it_ends_in(rng):
    """Step k of the reported path is step k of the true path rotated by φ(q_k), written out."""
    lo, hi, phi = -0.9, -0.3, 40.0
    rot = PoseRotation(phi, (lo, hi))
    points = CENTRE + np.cumsum(rng.normal(0, 0.01, (15, 2)), axis=0)
    q = np.stack((np.full(15, -2.5), np.linspace(-1.0, -0.2, 15)), axis=1)
    expected = [points[0]]
    for k in range(1, 15):
        s = np.clip((2 * q[k, 1] - lo - hi) / (hi - lo), -1, 1)
        expected.append(expected[-1] + _by_hand(points[k] - points[k - 1], np.zeros(2), phi * s))
    online = np.array([rot(p, qk) for p, qk in zip(points, q)])
    np.testing.assert_allclose(online, expected, atol=1e-12)
    np.testing.assert_allclose(rot.path(points, q), expected, atol=1e-12)


def test_pose_rotation_reads_the_joint_it_is_given_and_needs_a_range():
    rot = PoseRotation(30.0, (0.0, 1.0), joint=0)
    assert np.rad2deg(rot.angle_rad(np.array([1.0, -5.0]))) == pytest.approx(30.0)
    for bad in ((0.5, 0.5), (1.0, 0.0)):
        with pytest.raises(ValueError, match="hi > lo"):
            PoseRotation(30.0, bad)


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
    perturbed.perturbation = Rotation(30.0)
    perturbed.reset(), plain.reset()
    start = plain.true_point()
    for u in COMMANDS[:8]:
        a, b = perturbed.step(u), plain.step(u)
        np.testing.assert_array_equal(a.q, b.q)
        truth = perturbed.true_point()
        np.testing.assert_allclose(truth, plain.true_point(), atol=1e-15)
        np.testing.assert_allclose(b.x, truth, atol=1e-12)
        np.testing.assert_allclose(a.x, _by_hand(truth, start, 30.0), atol=1e-12)
        np.testing.assert_allclose(a.v, _by_hand(b.v, np.zeros(2), 30.0), atol=1e-9)
    assert np.linalg.norm(b.v) > 0.01 and np.linalg.norm(a.x - b.x) > 0.001, "the arm must have moved"
    perturbed.perturbation = None
    for k, u in enumerate(COMMANDS[8:]):
        a, b = perturbed.step(u), plain.step(u)
        np.testing.assert_allclose(a.x, perturbed.true_point(), atol=1e-12)
        if k >= frames:
            np.testing.assert_allclose(a.v, b.v, atol=1e-9)
    perturbed.close(), plain.close()


def test_a_pose_rotation_in_the_world_turns_the_sensed_velocity_by_the_angle_of_the_capture():
    """One-frame velocity, no dead time: the reported v is the twin's v rotated by φ(q) of the
    capture, exactly (the sensed motion rotated, which is what the forward model must learn)."""
    lo, hi = -0.9, -0.3
    world, plain = _world(velocity_frames=1), _world(velocity_frames=1)
    world.perturbation = PoseRotation(40.0, (lo, hi))
    world.reset(), plain.reset()
    angles = []
    for u in COMMANDS:
        obs, twin = world.step(u), plain.step(u)
        s = np.clip((2 * obs.q[1] - lo - hi) / (hi - lo), -1, 1)
        angles.append(40.0 * s)
        np.testing.assert_allclose(obs.v, _by_hand(twin.v, np.zeros(2), 40.0 * s), atol=1e-9)
    plain.close()
    assert np.ptp(angles) > 1.0, "the elbow must have moved enough to change the rotation"
    world.close()


def test_the_noise_is_added_after_the_perturbation():
    """Same noise stream: the perturbed report minus the rotated truth is the twin's report minus
    the truth, draw for draw (the noise itself is not rotated)."""
    perturbed, plain = _world(noise_std_m=0.001), _world(noise_std_m=0.001)
    perturbed.perturbation = Rotation(60.0)
    perturbed.reset(), plain.reset()
    start = plain.true_point()
    for u in COMMANDS[:6]:
        a, b = perturbed.step(u), plain.step(u)
        truth = plain.true_point()
        np.testing.assert_allclose(a.x - _by_hand(truth, start, 60.0), b.x - truth, atol=1e-12)
        assert np.linalg.norm(b.x - truth) > 1e-5
    perturbed.close(), plain.close()
