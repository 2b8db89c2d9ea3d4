"""Camera pipeline against the simulator's true point, and its typed failures (SPEC §9)."""

import numpy as np
import pytest
from _robot_cfg import load_robot, with_camera

from neurocb.robot import MarkerNotSeen, World
from neurocb.robot.camera import back_project, centroid_px, segment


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


def test_deformable_centroid_estimate_is_close():
    world = World.from_config(load_robot("ur3_deformable", noise_std_m=0.0, dead_time_cycles=0))
    (a0, a1), (b0, b1) = world.ranges_rad
    errors = [np.linalg.norm(world.reset(np.array([qa, qb])).x - world.true_point())
              for qa in (a0, a1) for qb in (b0, b1)]
    assert max(errors) < 5e-3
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
