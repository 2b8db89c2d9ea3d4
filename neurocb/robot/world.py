"""The robot world of the control loop: one call = one control cycle (docs/model.md §1, §9).

``World.step(u)`` applies a joint-velocity command for one cycle and returns what the sensors
report.  Timing, in simulated time only (cycle k spans ``[k·T, (k+1)·T)``, T = one camera frame
period rounded to whole ms, a whole number of MuJoCo steps):

- the command issued at cycle k drives the servos during cycle ``k + d`` (command delay d);
- encoders (q, q̇) are read at the end of the cycle, without delay;
- the camera captures at the end of every cycle; a frame is released to the controller τ
  cycles later (dead time), and the observation carries the latest released frame;
- Gaussian noise (``noise_std_m``) is added to each coordinate at capture; the velocity
  estimate is the difference of consecutive captures over T.

A released frame in which the target was not seen raises :class:`MarkerNotSeen`
(``on_marker_lost: raise``, the default) or is reported with ``seen=False`` while x and v hold the
last seen values (``on_marker_lost: hold``); a wrong position is never reported silently.
"""

from __future__ import annotations

from collections import deque

import os
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from neurocb.config.robot import RobotConfig  # noqa: E402
from neurocb.robot.arm import ARM_JOINTS, Arm  # noqa: E402
from neurocb.robot.bodies import arm_bodies, body_poses, geom_shapes, site_shape  # noqa: E402
from neurocb.robot.camera import Camera, MarkerNotSeen  # noqa: E402
from neurocb.robot.kinematics import PlanarPair  # noqa: E402
from neurocb.robot.scene import Cable, load_model  # noqa: E402
from neurocb.robot.sensors import DelayLine  # noqa: E402

__all__ = ["Observation", "SimulationError", "World"]


class SimulationError(RuntimeError):
    """MuJoCo raised a warning, the state became non-finite, or a command did (a diverging loop)."""


@dataclass(frozen=True)
class Observation:
    """What the sensors report at the end of a control cycle.

    Attributes
    ----------
    t_s : float
        Simulated time at the end of the cycle (0 at reset).
    q, qdot : ndarray (2,)
        Controlled joint angles (rad) and velocities (rad/s) from the encoders (true values).
    x, v : ndarray (2,)
        Camera estimate of the tracked point in the motion plane (world x, y, metres) and its
        velocity (m/s), from the latest released frame.
    seen : bool
        False when the latest released frame did not see the target (x, v then hold the last
        seen values; only with ``on_marker_lost: hold``).
    x_age_s : float
        How long before `t_s` the frame behind `x` was captured (τ·T when fresh).
    u_applied : ndarray (2,)
        The joint-velocity command (rad/s) that drove this cycle: delayed and speed-limited.
    """

    t_s: float
    q: np.ndarray
    qdot: np.ndarray
    x: np.ndarray
    v: np.ndarray
    seen: bool
    x_age_s: float
    u_applied: np.ndarray


SETTLE_CHUNK_STEPS = 1000
"""Physics steps per MuJoCo call while a scene settles: Python runs a pending signal's handler
only between calls, so a long settle in one call would hold off Ctrl-C and SIGTERM until it ends
(the cord's 3 s settle is 3 calls; the steps and so the state are the same as in one)."""


@dataclass(frozen=True)
class _Frame:
    t_s: float
    x: np.ndarray | None
    v: np.ndarray | None
    error: MarkerNotSeen | None = None


class World:
    """A MuJoCo UR3 scene with its camera, dead time and noise.

    Build with :meth:`from_config`.  Angles are radians and lengths metres throughout.

    Attributes
    ----------
    cycle_s : float
        Control cycle (camera frame period).
    steps_per_cycle : int
        MuJoCo steps per cycle.
    joints : tuple of str
        The controlled joints.
    ranges_rad : ndarray (2, 2)
        Their task ranges.
    plane_z_m : float
        World height of the horizontal plane the tracked point moves in (at the config's pose),
        where a viewer draws the seen point and the targets.
    """

    def __init__(self, cfg: RobotConfig, rng: np.random.Generator | None = None) -> None:
        self.cfg = cfg
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.perturbation = None
        """A map (true point, joint angles) → reported point applied at every capture before the
        noise (`robot.perturbation`; restarted at every reset), or None: the camera reports what
        is there."""
        dt = cfg.physics.timestep_ms / 1000.0
        self.model = load_model(cfg.scene, dt)
        self.data = mujoco.MjData(self.model)
        self.joints = tuple(cfg.joints.controlled)
        self.ranges_rad = np.deg2rad(np.asarray(cfg.joints.range_deg, float))
        self.pose_rad = {j: float(np.deg2rad(cfg.joints.pose_deg[j])) for j in ARM_JOINTS}
        self.arm = Arm(self.model, self.joints, self.ranges_rad if cfg.joints.clamp_to_range else None)
        self.steps_per_cycle = round(cfg.cycle_ms / cfg.physics.timestep_ms)
        self.cycle_s = self.steps_per_cycle * dt
        self._settle_steps = round(cfg.physics.settle_ms / cfg.physics.timestep_ms)

        self.cable: Cable | None = None
        if cfg.tracking.target == "flex":
            self.cable = Cable(self.model, cfg.tracking.name)
        else:
            self._site_id = self.model.site(cfg.tracking.name).id
        self._place(self.pose_rad)
        self._arm_bodies = arm_bodies(self.model)
        self.planar = self._measure_planar()
        self._settle()
        self.plane_z_m = float(self._true_point3()[2])
        self._camera: Camera | None = None
        self._depth_m = self._plane_depth()
        if cfg.camera.mode == "render":
            self.camera  # noqa: B018 (create the renderer now, not mid-run)
            if self.cable is not None:
                self.camera.depth_m = self._calibrated_depth()
        self.reset()

    @classmethod
    def from_config(cls, cfg: RobotConfig, rng: np.random.Generator | None = None) -> World:
        """Build the world of `cfg`; `rng` draws the sensor noise (default: seed 0)."""
        return cls(cfg, rng)

    # ---------------------------------------------------------------- geometry
    def _place(self, pose_rad: dict[str, float]) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.arm.set_pose(self.data, pose_rad)
        if self.cable is not None:
            self.cable.place(self.data)
        mujoco.mj_forward(self.model, self.data)

    def _settle(self) -> None:
        """Hold the arm for `physics.settle_ms` so a deformable object comes to rest (a hanging
        cord's depth below the camera is where it settles, not where it was laid)."""
        if self._settle_steps:
            self.arm.command(self.data, np.zeros(2))
            for start in range(0, self._settle_steps, SETTLE_CHUNK_STEPS):
                mujoco.mj_step(self.model, self.data, nstep=min(SETTLE_CHUNK_STEPS, self._settle_steps - start))

    def _measure_planar(self) -> PlanarPair:
        if self.cable is None:
            sid = self._site_id
            return PlanarPair.from_model(self.model, self.pose_rad, self.joints,
                                         lambda d: d.site_xpos[sid], self.ranges_rad)
        cable = self.cable
        return PlanarPair.from_model(self.model, self.pose_rad, self.joints, cable.grip_point,
                                     self.ranges_rad, cable.anchor(self.data), cable.mean_fraction)

    def _true_point3(self) -> np.ndarray:
        if self.cable is not None:
            return self.cable.centroid(self.data)
        return self.data.site_xpos[self._site_id].copy()

    def _plane_depth(self) -> float:
        cam = self.model.camera(self.cfg.camera.name).id
        rel = self.data.cam_xmat[cam].reshape(3, 3).T @ (self._true_point3() - self.data.cam_xpos[cam])
        return float(-rel[2])

    def _calibrated_depth(self) -> float:
        """The plane depth at which the camera's centroid of the settled object at the reference
        pose back-projects onto the mean of its points, as a rig is calibrated against the object
        it tracks: a hanging cord is seen by its pixels, which weigh its high ends (near the
        camera, seen large) above its low middle, so no single geometric depth fits it
        (docs/robot.md, "Deformable object")."""
        from neurocb.robot.camera import back_project

        cam = self.camera
        c, _ = cam.locate(cam.render(self.data), self.data)
        origin, mat = self.data.cam_xpos[cam.cam_id], self.data.cam_xmat[cam.cam_id].reshape(3, 3)
        p0, p1 = (back_project(c, cam.intrinsics, d, origin, mat)[:2] for d in (0.0, 1.0))
        slope = p1 - p0
        return float((self.true_point() - p0) @ slope / (slope @ slope))

    @property
    def camera(self) -> Camera:
        """The scene's camera pipeline (created on first use)."""
        if self._camera is None:
            c = self.cfg.camera
            self._camera = Camera(self.model, c.name, c.width_px, c.height_px,
                                  [(r.low, r.high) for r in c.hsv_ranges], c.min_area_px, self._depth_m,
                                  c.hidden_geom_groups, c.window_margin_px)
        return self._camera

    def true_point(self) -> np.ndarray:
        """Simulator's tracked point now, world (x, y) in metres (for tests and metrics only)."""
        return self._true_point3()[:2]

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Tracked point (x, y) at controlled joint angles `q` (analytic, quasi-static for a cable)."""
        return self.planar.fk(q)

    def ik(self, x_target: np.ndarray) -> np.ndarray:
        """Controlled joint angles (rad) inside the task ranges that put the tracked point at
        `x_target` (world x, y, metres).  Raises :class:`UnreachableError` otherwise."""
        return self.planar.ik(x_target)

    def jacobian(self) -> np.ndarray:
        """d(x, y)/d(q_a, q_b) of the tracked point at the current state (2 × 2, m/rad).

        From MuJoCo (``mj_jacSite`` for the marker; for the cable, the grip point's Jacobian
        times the mean fraction of the cable's points along it, the taut-string model).
        """
        jacp = np.zeros((3, self.model.nv))
        if self.cable is None:
            mujoco.mj_jacSite(self.model, self.data, jacp, None, self._site_id)
            scale = 1.0
        else:
            mujoco.mj_jac(self.model, self.data, jacp, None, self.cable.grip_point(self.data),
                          self.cable.grip_body)
            scale = self.cable.mean_fraction
        return scale * jacp[:2, self.arm.controlled_dofs]

    # ---------------------------------------------------------------- loop
    def reset(self, q: np.ndarray | None = None) -> Observation:
        """Teleport the controlled joints to `q` (rad; default: the config's pose), hold the
        others, let the scene settle, restart time at 0 and return the first observation.

        The delay lines are filled as if the arm had rested here for ever: zero commands, and
        τ copies of the first frame (velocity 0).
        """
        q = np.asarray(self.planar.q_ref if q is None else q, float)
        if q.shape != (2,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q must be 2 finite joint angles (rad), got {q!r}")
        lo, hi = self.ranges_rad[:, 0] - 1e-9, self.ranges_rad[:, 1] + 1e-9
        if np.any(q < lo) or np.any(q > hi):
            raise ValueError(f"reset pose {np.rad2deg(q).round(3).tolist()} deg lies outside the task "
                             f"ranges {np.rad2deg(self.ranges_rad).tolist()} deg of {self.joints}")
        pose = dict(self.pose_rad)
        pose.update(zip(self.joints, q))
        self._place(pose)
        self._settle()
        self.data.time = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._warnings = np.zeros_like(self.data.warning.number)
        self._check_health()
        self._warnings = self._warning_counts()
        self._last_capture: _Frame | None = None
        self._seen_frames: deque = deque(maxlen=self.cfg.sensors.velocity_frames + 1)
        if self._camera is not None:
            self._camera.forget()
        if self.perturbation is not None:
            self.perturbation.restart()
        first = self._capture()
        if first.x is not None:
            first = _Frame(first.t_s, first.x, np.zeros(2))
        self._last_capture = first
        self._commands = DelayLine(self.cfg.sensors.command_delay_cycles, np.zeros(2))
        self._frames = DelayLine(self.cfg.sensors.dead_time_cycles, first)
        self._held = first if first.x is not None else None
        return self._observe(first, np.zeros(2))

    def step(self, u: np.ndarray) -> Observation:
        """Issue joint-velocity command `u` (rad/s, controlled joints) and run one control cycle.

        Raises
        ------
        MarkerNotSeen
            A released frame did not see the target and ``on_marker_lost`` is ``raise``.
        SimulationError
            MuJoCo warned (instability, constraint overflow) or the state became non-finite.
        """
        u = np.asarray(u, float)
        if u.shape != (2,):
            raise ValueError(f"u must be 2 joint velocities (rad/s), got {u!r}")
        if not np.all(np.isfinite(u)):
            raise SimulationError(f"the command is not finite ({u[0]}, {u[1]} rad/s): the controller's loop "
                                  "diverged")
        applied = self.arm.command(self.data, self._commands.push(u.copy()))
        mujoco.mj_step(self.model, self.data, nstep=self.steps_per_cycle)
        self._check_health()
        frame = self._capture()
        return self._observe(self._frames.push(frame), applied)

    def render(self, scenery: bool = True) -> np.ndarray:
        """What the camera sees now (RGB, uint8): the full scene, or with `scenery` False the
        frame the pipeline measures (``camera.hidden_geom_groups`` left out)."""
        return self.camera.render(self.data, scenery)

    def link_poses(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """The arm's bodies now: names, world positions (m) and orientations (x, y, z, w)."""
        return body_poses(self.model, self.data, self._arm_bodies)

    def link_shapes(self) -> dict[str, list[dict]]:
        """What each of the arm's bodies is drawn with (`robot.bodies`), by body name; the
        tracked marker among its body's shapes."""
        shapes = {self.model.body(b).name: geom_shapes(self.model, b) for b in self._arm_bodies}
        if self.cable is None:
            body, marker = site_shape(self.model, self.cfg.tracking.name)
            shapes.setdefault(body, []).append(marker)
        return shapes

    def encoded_frame(self) -> bytes:
        """The frame the pipeline measures now, encoded as ``camera.log_format`` (for a log)."""
        rgb = self.render(scenery=False)
        ok, buf = cv2.imencode(".jpg" if self.cfg.camera.log_format == "jpeg" else ".png", rgb[:, :, ::-1])
        if not ok:
            raise RuntimeError(f"OpenCV could not encode a {rgb.shape} frame as {self.cfg.camera.log_format}")
        return buf.tobytes()

    def close(self) -> None:
        """Release the renderer."""
        if self._camera is not None:
            self._camera.close()
            self._camera = None

    # ---------------------------------------------------------------- sensors
    def _capture(self) -> _Frame:
        t = float(self.data.time)
        try:
            if self.cfg.camera.mode == "render":
                p = self.camera.capture(self.data, t)
            else:
                p = self._true_point3()
        except MarkerNotSeen as err:
            self._last_capture = _Frame(t, None, None, err)
            return self._last_capture
        x = p[:2] if self.perturbation is None else self.perturbation(p[:2], self.arm.q(self.data))
        x = x + self.rng.normal(0.0, self.cfg.sensors.noise_std_m, 2)
        if self._last_capture is None or self._last_capture.x is None:
            self._seen_frames.clear()
        self._seen_frames.append((t, x))
        t0, x0 = self._seen_frames[0]
        v = (x - x0) / (t - t0) if t > t0 else None
        self._last_capture = _Frame(t, x, v)
        return self._last_capture

    def _observe(self, frame: _Frame, applied: np.ndarray) -> Observation:
        seen = frame.x is not None
        if seen:
            if frame.v is None and self._held is not None:
                frame = _Frame(frame.t_s, frame.x, self._held.v)
            self._held = frame
        elif self.cfg.sensors.on_marker_lost == "raise" or self._held is None:
            raise frame.error
        held = self._held
        return Observation(t_s=float(self.data.time), q=self.arm.q(self.data), qdot=self.arm.qdot(self.data),
                           x=held.x.copy(), v=(held.v if held.v is not None else np.zeros(2)).copy(),
                           seen=seen, x_age_s=float(self.data.time) - (frame.t_s if seen else held.t_s),
                           u_applied=np.asarray(applied, float).copy())

    def _warning_counts(self) -> np.ndarray:
        """How often each MuJoCo warning fired (one int per ``mjtWarning``), copied.

        ``data.warning.number`` is a live int array over MuJoCo's warning structs; reading it
        whole costs under a microsecond, where iterating the structs cost ~70-130 µs a cycle.
        """
        return self.data.warning.number.copy()

    def _check_health(self) -> None:
        counts = self._warning_counts()
        new = np.flatnonzero(counts > self._warnings)
        if new.size:
            names = [mujoco.mjtWarning(int(i)).name for i in new]
            raise SimulationError(f"MuJoCo warned at t = {self.data.time:.3f} s: {names}")
        if not (np.all(np.isfinite(self.data.qpos)) and np.all(np.isfinite(self.data.qvel))):
            raise SimulationError(f"non-finite state at t = {self.data.time:.3f} s")
