"""The control-cycle world: latency, noise, velocity servo, determinism, deformable scene (docs/model.md §1, §9)."""

import numpy as np
import pytest
from _robot_cfg import load_robot, with_camera

from neurocb.robot import World


def _ideal(name, **sensors):
    return with_camera(load_robot(name, **sensors), mode="ideal")


@pytest.mark.parametrize("mode", ["ideal", "render"])
def test_step_change_appears_exactly_dead_time_later(mode):
    tau, delay = 3, 2
    cfg = with_camera(load_robot("ur3_reach", dead_time_cycles=tau, command_delay_cycles=delay, noise_std_m=0.0),
                      mode=mode)
    world = World.from_config(cfg)
    first = world.reset()
    u = [np.array([2.0, -2.0])] + [np.zeros(2)] * 12
    obs, truth = [], []
    for ui in u:
        obs.append(world.step(ui))
        truth.append(world.true_point())
    moved_q = [not np.array_equal(o.q, first.q) for o in obs]
    assert moved_q.index(True) == delay
    moved_x = [not np.array_equal(o.x, first.x) for o in obs]
    assert moved_x.index(True) == delay + tau
    tol = 0.0 if mode == "ideal" else 2e-3
    for s in range(tau, len(obs)):
        assert np.abs(obs[s].x - truth[s - tau]).max() <= tol
        assert obs[s].x_age_s == pytest.approx(tau * world.cycle_s)
    assert np.linalg.norm(truth[delay] - first.x) > 0.005
    world.close()


def test_noise_is_gaussian_with_configured_std(rng):
    world = World.from_config(_ideal("ur3_reach", noise_std_m=0.001, dead_time_cycles=0), rng)
    world.reset()
    x = np.array([world.step(np.zeros(2)).x for _ in range(400)])
    err = x - world.true_point()
    assert np.abs(err.mean(axis=0)).max() < 2.5e-4
    assert np.allclose(err.std(axis=0), 0.001, rtol=0.15)


def test_joints_track_velocity_and_stop_at_range():
    world = World.from_config(_ideal("ur3_reach", command_delay_cycles=0, dead_time_cycles=0, noise_std_m=0.0))
    world.reset()
    u = np.array([0.5, -0.4])
    for _ in range(6):
        obs = world.step(u)
    assert np.allclose(obs.qdot, u, atol=0.01)
    assert np.allclose(obs.v, world.jacobian() @ u, rtol=0.05, atol=0.003)
    for _ in range(60):
        obs = world.step(np.array([3.0, -3.0]))
    hi_a, lo_b = world.ranges_rad[0, 1], world.ranges_rad[1, 0]
    assert obs.q[0] <= hi_a + 1e-3 and obs.q[1] >= lo_b - 1e-3
    assert np.abs(obs.qdot).max() < 0.01


def test_same_seed_same_trajectory_and_reset_rerun_identity():
    cmds = [np.array([np.sin(0.2 * k), np.cos(0.3 * k)]) * 0.5 for k in range(40)]

    def run(world):
        world.reset()
        return np.array([np.r_[o.q, o.x, o.v] for o in (world.step(u) for u in cmds)])

    cfg = _ideal("ur3_reach", noise_std_m=0.0005)
    a = World.from_config(cfg, np.random.default_rng(7))
    first = run(a)
    assert np.array_equal(first, run(World.from_config(cfg, np.random.default_rng(7))))
    other = run(World.from_config(cfg, np.random.default_rng(8)))
    assert np.array_equal(other[:, :2], first[:, :2]) and not np.array_equal(other[:, 2:4], first[:, 2:4])
    a.reset()
    assert not np.array_equal(run(a), first), "the noise stream continues across resets"
    b = World.from_config(cfg, np.random.default_rng(7))
    assert np.array_equal(run(b)[:, :2], first[:, :2])


def test_deformable_runs_10s_smoothly_and_repeatably():
    """10 s of both joints swept sinusoidally: finite, the centroid moving centimetres, smoothly,
    and the same twice. Smooth is judged on the cord itself (the second difference of its points'
    mean, a measure of the physics: 0.64 mm a cycle, under MuJoCo 3 and 4 alike) and, more
    loosely, on what the camera sees, which adds the pixels' quantisation and the arm crossing
    the cord (1.75 px under MuJoCo 3, 2.09 px under MuJoCo 4's smooth flex rendering)."""
    world = World.from_config(load_robot("ur3_deformable", noise_std_m=0.0))
    (a0, a1), (b0, b1) = world.ranges_rad
    n = int(round(10.0 / world.cycle_s))
    t = np.arange(n) * world.cycle_s
    centre, half = world.ranges_rad.mean(axis=1), 0.45 * np.diff(world.ranges_rad, axis=1)[:, 0]
    w = 2 * np.pi / np.array([5.0, 3.3])
    q_ref = centre - half * np.cos(np.outer(t, w))
    u_ref = half * w * np.sin(np.outer(t, w))

    def run():
        obs = world.reset(q_ref[0])
        xs, truth = [obs.x], [world.true_point()]
        for k in range(1, n):
            obs = world.step(u_ref[k - 1])
            xs.append(obs.x)
            truth.append(world.true_point())
        return np.array(xs), np.array(truth)

    xs, truth = run()
    assert np.all(np.isfinite(xs)) and np.all(np.isfinite(world.data.qpos))
    assert np.ptp(xs, axis=0).min() > 0.02, f"centroid range {np.ptp(xs, axis=0)} m"
    steps = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    assert steps.max() < 0.01
    px_m = world.camera.depth_m / world.camera.intrinsics.focal_px
    jerk_true = np.abs(np.diff(truth, 2, axis=0)).max()
    assert jerk_true < 1e-3, f"the cord's points' mean jerks by {jerk_true * 1e3:.2f} mm between cycles"
    jerk = np.abs(np.diff(xs, 2, axis=0)).max()
    assert jerk < 2.5 * px_m, f"centroid jerks by {jerk / px_m:.2f} px between cycles"
    tau = world.cfg.sensors.dead_time_cycles
    assert np.abs(xs[tau:] - truth[:-tau]).max() < 14.5e-3  # the camera's bound on a hanging cord (test_camera)
    again, _ = run()
    assert np.array_equal(xs, again)
    world.close()


def test_deformable_centroid_spans_centimetres_over_ranges():
    world = World.from_config(load_robot("ur3_deformable", noise_std_m=0.0))
    (a0, a1), (b0, b1) = world.ranges_rad
    corners = np.array([world.reset(np.array([qa, qb])).x for qa in (a0, a1) for qb in (b0, b1)])
    d = np.linalg.norm(corners[:, None] - corners[None], axis=-1)
    assert d[d > 0].min() > 0.02
    world.close()


def test_the_motion_plane_is_the_height_of_the_settled_cord():
    """`plane_z_m`, where the seen centroid and the targets are drawn, is the height of the
    cord's own mean point at rest at the config pose (not where it was laid before it settled)."""
    world = World.from_config(with_camera(load_robot("ur3_deformable", noise_std_m=0.0), mode="ideal"))
    world.reset()
    points = world.data.flexvert_xpos[world.cable.vert_adr:world.cable.vert_adr + world.cable.n_vert]
    assert abs(world.plane_z_m - points[:, 2].mean()) < 1e-4
    world.close()


@pytest.mark.parametrize("frames", [1, 3])
def test_velocity_is_the_finite_difference_over_velocity_frames(frames):
    """v released at cycle k is (x_c − x_{c−n}) / (n·T) of the true points c = k − τ (noise off)."""
    cfg = _ideal("ur3_reach", noise_std_m=0.0, dead_time_cycles=1, velocity_frames=frames)
    world = World.from_config(cfg)
    world.reset()
    truth, obs = [world.true_point()], []
    for k in range(10):
        obs.append(world.step(np.array([0.5, -0.3 + 0.05 * k])))
        truth.append(world.true_point())
    for k in range(frames + 1, 10):
        captured = k  # obs[k] ends cycle k + 1 and releases the frame of cycle k + 1 − τ
        expected = (truth[captured] - truth[captured - frames]) / (frames * world.cycle_s)
        np.testing.assert_allclose(obs[k].v, expected, atol=1e-9)
    world.close()


def test_provoked_mujoco_warning_raises_simulation_error(tmp_path, monkeypatch):
    from neurocb.robot.world import SimulationError

    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warnings to ./MUJOCO_LOG.TXT
    world = World.from_config(_ideal("ur3_reach"))
    world.step(np.zeros(2))
    world.data.qvel[:] = np.nan  # MuJoCo warns (bad qvel) and resets the state to finite values
    with pytest.raises(SimulationError, match="mjWARN_BADQVEL"):
        world.step(np.zeros(2))
    world.reset()
    world.step(np.zeros(2))
    world.close()


def test_settling_is_chunked_the_same_and_a_signal_stops_it_within_a_chunk(monkeypatch):
    """Settling in calls of `SETTLE_CHUNK_STEPS` gives the state one call gives, bit for bit, and
    lets a signal's handler run between calls: an alarm 0.2 s into a 60 s settle of the cord
    interrupts it long before the settle would end (one MuJoCo call of every step held Ctrl-C
    and SIGTERM off until it finished)."""
    import signal
    import time

    from neurocb.robot import world as world_module

    base = with_camera(load_robot("ur3_deformable"), mode="ideal")
    cfg = base.model_copy(update={"physics": base.physics.model_copy(update={"settle_ms": 8000.0})})
    chunked = World(cfg)
    monkeypatch.setattr(world_module, "SETTLE_CHUNK_STEPS", 10**9)
    whole = World(cfg)
    np.testing.assert_array_equal(chunked.data.qpos, whole.data.qpos)
    np.testing.assert_array_equal(chunked.data.qvel, whole.data.qvel)
    whole.close()
    monkeypatch.undo()

    long = base.model_copy(update={"physics": base.physics.model_copy(update={"settle_ms": 60000.0})})
    world = World(base)
    world._settle_steps = round(long.physics.settle_ms / long.physics.timestep_ms)
    t0 = time.perf_counter()
    world._settle()
    full_s = time.perf_counter() - t0

    def alarm(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, alarm)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.2)
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            world._settle()
        stopped_s = time.perf_counter() - t0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        world.close()
    chunk_s = full_s * world_module.SETTLE_CHUNK_STEPS / world._settle_steps
    assert stopped_s < 0.2 + 5 * chunk_s + 0.1 < full_s, (stopped_s, chunk_s, full_s)
