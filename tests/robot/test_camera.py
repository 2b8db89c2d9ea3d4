"""Camera pipeline against the simulator's true point, and its typed failures (docs/model.md §9)."""

import mujoco
import numpy as np
import pytest
from _robot_cfg import load_robot, with_camera

from neurocb.robot import MarkerNotSeen, World
from neurocb.robot.camera import back_project, centroid_px, segment
from neurocb.robot.render import Offscreen, Window


def test_estimate_matches_true_marker_over_workspace_grid():
    world = World.from_config(load_robot("ur3_reach", noise_std_m=0.0, dead_time_cycles=0))
    (a0, a1), (b0, b1) = world.ranges_rad
    errors = []
    for qa in np.linspace(a0, a1, 8):
        for qb in np.linspace(b0, b1, 8):
            obs = world.reset(np.array([qa, qb]))
            errors.append(np.linalg.norm(obs.x - world.true_point()))
    errors = np.array(errors)
    assert errors.mean() < 1e-3, f"mean {errors.mean() * 1e3:.3f} mm"
    assert errors.max() < 2e-3, f"max {errors.max() * 1e3:.3f} mm"
    world.close()


def test_deformable_centroid_follows_the_mean_of_the_cords_points():
    """The colour-moment centroid of the hanging cord against the mean of its own points over a
    5 x 5 grid of settled poses: within the bound docs/robot.md reports (pixels weigh the cord's
    high, near ends above its low middle, so a single camera cannot see the points' mean
    exactly), and moving with it: the camera's displacements between poses are the points' to
    within 20 % (a fit through the grid; measured 0.89 and 0.85 on MuJoCo 4.2, 0.91 and 0.88 on
    3.17). The bound is MuJoCo 4's (mean 6.9, max 13.5 mm): its renderer draws the 1-D flex as a
    smooth tube, where MuJoCo 3 drew straight segments (mean 6.0, max 11.4 mm); the cord's points
    settle where they did to 0.05 mm (docs/robot.md, "Deformable object")."""
    world = World.from_config(load_robot("ur3_deformable", noise_std_m=0.0, dead_time_cycles=0))
    (a0, a1), (b0, b1) = world.ranges_rad
    seen, truth = [], []
    for qa in np.linspace(a0, a1, 5):
        for qb in np.linspace(b0, b1, 5):
            seen.append(world.reset(np.array([qa, qb])).x)
            truth.append(world.true_point())
    seen, truth = np.array(seen), np.array(truth)
    errors = np.linalg.norm(seen - truth, axis=1)
    assert errors.mean() < 7.5e-3 and errors.max() < 14.5e-3, f"mean {errors.mean() * 1e3:.1f}, max {errors.max() * 1e3:.1f} mm"
    d_seen, d_true = seen - seen.mean(axis=0), truth - truth.mean(axis=0)
    for i in range(2):
        slope = (d_seen[:, i] @ d_true[:, i]) / (d_true[:, i] @ d_true[:, i])
        assert 0.8 < slope < 1.2, f"axis {i}: camera moves {slope:.2f} x the points' mean"
    world.close()


def test_centroid_rejects_empty_small_and_border_blobs():
    mask = np.zeros((40, 50), np.uint8)
    with pytest.raises(MarkerNotSeen, match="no pixels"):
        centroid_px(mask)
    mask[10:12, 10:12] = 255
    with pytest.raises(MarkerNotSeen, match="too small"):
        centroid_px(mask, min_area_px=5)
    assert np.allclose(centroid_px(mask), [11.0, 11.0])  # pixels 10, 11 cover [10, 12)
    mask[20:25, 45:50] = 255
    with pytest.raises(MarkerNotSeen) as err:
        centroid_px(mask)
    assert err.value.reason == "touches border"


def test_back_project_inverts_projection(rng):
    world = World.from_config(load_robot("ur3_reach"))
    cam = world.camera
    centre = world.data.cam_xpos[cam.cam_id]
    mat = world.data.cam_xmat[cam.cam_id].reshape(3, 3)
    for _ in range(20):
        p = np.array([*rng.uniform(-0.1, 0.1, 2) + centre[:2], centre[2] - cam.depth_m])
        assert np.allclose(back_project(cam.project(p, world.data), cam.intrinsics, cam.depth_m, centre, mat), p,
                           atol=1e-12)
    world.close()


def test_target_out_of_view_raises_at_reset():
    cfg = with_camera(load_robot("ur3_reach"), hsv_ranges=load_robot("ur3_deformable").camera.hsv_ranges)
    with pytest.raises(MarkerNotSeen, match="no pixels"):
        World.from_config(cfg)


@pytest.mark.parametrize("policy", ["raise", "hold"])
def test_lost_target_surfaces_after_dead_time(policy):
    tau = 3
    world = World.from_config(load_robot("ur3_reach", dead_time_cycles=tau, noise_std_m=0.0,
                                         on_marker_lost=policy))
    first = world.reset()
    world.camera.hsv_ranges = [((60, 120, 70), (70, 255, 255))]
    for _ in range(tau):
        obs = world.step(np.zeros(2))
        assert obs.seen
    if policy == "raise":
        with pytest.raises(MarkerNotSeen):
            world.step(np.zeros(2))
    else:
        obs = world.step(np.zeros(2))
        assert not obs.seen and np.array_equal(obs.x, first.x)
        assert obs.x_age_s == pytest.approx((tau + 1) * world.cycle_s)
    world.close()


def _centroids_both_ways(world, poses):
    """Centroid (px) of each pose in the measured frame and in the full-scene render."""
    cam = world.camera
    out = []
    for q in poses:
        world.reset(np.asarray(q))
        fast, full = (centroid_px(segment(cam.render(world.data, scenery=s), cam.hsv_ranges), cam.min_area_px)
                      for s in (False, True))
        out.append((fast, full))
    return np.array(out)


@pytest.mark.parametrize("name, n", [("ur3_reach", 6), ("ur3_deformable", 4)])
def test_hiding_scenery_keeps_centroids_of_full_render(name, n):
    world = World.from_config(load_robot(name, noise_std_m=0.0, dead_time_cycles=0))
    assert world.cfg.camera.hidden_geom_groups == (0,)
    full_frame = world.camera.render(world.data, scenery=True)
    assert np.count_nonzero(world.camera.render(world.data) != full_frame) > full_frame.size // 4
    (a0, a1), (b0, b1) = world.ranges_rad
    poses = [(qa, qb) for qa in np.linspace(a0, a1, n) for qb in np.linspace(b0, b1, n)]
    c = _centroids_both_ways(world, poses)
    assert np.abs(c[:, 0] - c[:, 1]).max() < 0.1, np.abs(c[:, 0] - c[:, 1]).max()
    world.close()


def _px(world, p):
    return world.camera.project(p, world.data)


@pytest.mark.parametrize("name, n", [("ur3_reach", 7), ("ur3_deformable", 4)])
def test_tracking_window_centroids_match_whole_frame(name, n):
    """The window's centroid against the whole frame's over a grid of poses, each captured twice:
    once at the reset (whole frame), then again through the window that capture placed."""
    world = World.from_config(load_robot(name, noise_std_m=0.0, dead_time_cycles=0))
    cam = world.camera
    (a0, a1), (b0, b1) = world.ranges_rad
    diffs, windowed = [], 0
    for qa in np.linspace(a0, a1, n):
        for qb in np.linspace(b0, b1, n):
            world.reset(np.array([qa, qb]))
            window = cam.window
            assert window is not None and window.width * window.height < cam.intrinsics.width_px * cam.intrinsics.height_px
            p_window = cam.capture(world.data)
            windowed += cam.window == window
            whole = cam.locate(cam.render(world.data), world.data)[1]
            diffs.append(np.abs(_px(world, p_window) - _px(world, whole)).max())
    assert max(diffs) < 0.1, max(diffs)
    assert np.mean(np.array(diffs) == 0.0) > 0.8
    assert windowed == n * n  # a target at rest stays in its window
    world.close()


def test_tracking_window_falls_back_to_the_whole_frame_when_the_target_leaves_it():
    world = World.from_config(load_robot("ur3_reach", noise_std_m=0.0, dead_time_cycles=0))
    cam, data = world.camera, world.data
    (a0, a1), (b0, b1) = world.ranges_rad
    world.reset(np.array([a0, b0]))
    stale = cam.window
    world.arm.set_pose(data, {**world.pose_rad, world.joints[0]: a1, world.joints[1]: b1})
    mujoco.mj_forward(world.model, data)
    seen = []
    render = cam._renderer.render
    cam._renderer.render = lambda d, option, window=None: seen.append(window) or render(d, option, window)
    p = cam.capture(data)
    cam._renderer.render = render
    assert seen == [stale, None]  # the stale window was tried, then the whole frame
    c = cam.project(data.site_xpos[world.model.site("marker").id], data)
    assert not (stale.x0 <= c[0] < stale.x0 + stale.width and stale.y0 <= c[1] < stale.y0 + stale.height)
    assert np.array_equal(p, cam.locate(cam.render(data), data)[1])
    assert cam.window != stale and cam.window is not None
    world.close()


def test_window_around_clips_to_the_frame():
    assert Window.around(5, 7, 10, 4, 8, (320, 240)) == Window(0, 0, 23, 19)
    assert Window.around(300, 230, 15, 9, 8, (320, 240)) == Window(292, 222, 28, 18)
    assert Window.around(100, 100, 10, 10, 8, (320, 240)) == Window(92, 92, 26, 26)


def test_window_renders_the_frames_pixels_at_their_places():
    world = World.from_config(load_robot("ur3_reach", noise_std_m=0.0, dead_time_cycles=0))
    cam, option = world.camera, mujoco.MjvOption()
    renderer = Offscreen(world.model, cam.cam_id, cam.intrinsics.width_px, cam.intrinsics.height_px)
    frame = renderer.render(world.data, option)
    assert np.array_equal(frame, cam.render(world.data, scenery=True))
    for w in (Window(101, 57, 64, 48), Window(0, 0, 40, 30), Window(280, 190, 40, 50)):
        part = renderer.render(world.data, option, w)
        assert part.shape == (w.height, w.width, 3)
        same = np.all(part == frame[w.y0:w.y0 + w.height, w.x0:w.x0 + w.width], axis=2)
        assert same.mean() > 0.99, same.mean()
    renderer.close()
    world.close()
