"""One reach (docs/model.md §10): from rest at a start pose, servo the tracked point to a target.

The reach ends when the camera's (delayed, noisy) estimate is within `tolerance_m` of the target
or at `timeout_s`. What the simulator knows (the true point) is recorded beside what the
controller saw, and the metrics use the true path.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class Shifted:
    """A logger seen through a clock offset: each reach restarts the world's time at 0, the log's
    time keeps running so reaches follow one another in Foxglove."""

    def __init__(self, logger, offset_s: float):
        self.logger, self.offset_s = logger, offset_s

    def joints(self, t_s, *args, **kw):
        self.logger.joints(t_s + self.offset_s, *args, **kw)

    def pose(self, topic, t_s, *args, **kw):
        self.logger.pose(topic, t_s + self.offset_s, *args, **kw)

    def event(self, topic, t_s, payload):
        self.logger.event(topic, t_s + self.offset_s, payload)

    def transforms(self, t_s, *args, **kw):
        self.logger.transforms(t_s + self.offset_s, *args, **kw)

    def scene(self, t_s, *args, **kw):
        self.logger.scene(t_s + self.offset_s, *args, **kw)

    def image(self, topic, t_s, *args, **kw):
        self.logger.image(topic, t_s + self.offset_s, *args, **kw)

    def segment(self, start_s, stop_s, *args, **kw):
        self.logger.segment(start_s + self.offset_s, stop_s + self.offset_s, *args, **kw)


CAMERA_TOPIC = "/camera/image"


def log_state(logger, world, obs, cycle: int, t_s: float | None = None) -> None:
    """Log one control cycle at time `t_s` (default the observation's own): joint states, the
    seen point (``/arm/ee``, at the height of the tracked point's plane), the arm's bodies
    (``/tf``) and, every ``camera.log_every_cycles`` cycles from the segment's first (`cycle` 0),
    the camera's frame."""
    t = obs.t_s if t_s is None else t_s
    logger.joints(t, list(world.joints), obs.q, obs.qdot)
    logger.pose("/arm/ee", t, (*obs.x, world.plane_z_m))
    logger.transforms(t, *world.link_poses())
    cam = world.cfg.camera
    if cam.mode == "render" and cam.log_every_cycles and cycle % cam.log_every_cycles == 0:
        logger.image(CAMERA_TOPIC, t, world.encoded_frame(), cam.log_format, frame_id=cam.name)


def log_scene(logger, world, t_s: float, target=None, start=None) -> None:
    """Log what Foxglove's 3-D panel draws the arm with (``/scene``): each body's shapes in its
    frame (following ``/tf``), and, if given, the target (a blue sphere) and the straight path
    from `start` to it, in the tracked point's plane."""
    entities = [{"id": f"arm/{body}", "frame_id": body, "shapes": shapes}
                for body, shapes in world.link_shapes().items() if shapes]
    if target is not None:
        z = world.plane_z_m
        shapes = [{"kind": "sphere", "pos": [*target, z], "quat_xyzw": [0, 0, 0, 1], "size": [0.012] * 3,
                   "rgba": [0.1, 0.3, 1.0, 0.9]}]
        if start is not None:
            shapes.append({"kind": "line", "points": [[*start, z], [*target, z]], "thickness": 0.002,
                           "rgba": [0.1, 0.3, 1.0, 0.6]})
        entities.append({"id": "target", "frame_id": "world", "shapes": shapes, "frame_locked": False})
    logger.scene(t_s, entities)


@dataclass
class Reach:
    """A reach's record, one row per control cycle (row 0: the start)."""

    start: np.ndarray
    target: np.ndarray
    t_s: np.ndarray
    x_seen: np.ndarray
    x_true: np.ndarray
    q: np.ndarray
    u: np.ndarray
    reached: bool
    trace: dict = field(default_factory=dict)
    """Per-cycle prediction and sensed velocity of a Smith predictor, if one ran (`Controller.trace`)."""
    end: object = field(default=None, repr=False, compare=False)
    """The last observation, for a reach that goes on from where this one ended (not saved)."""

    @property
    def duration_s(self) -> float:
        """Execution time: until the target was (seen to be) reached; NaN if it never was."""
        return float(self.t_s[-1]) if self.reached else float("nan")

    def signed_deviation_m(self) -> np.ndarray:
        """Signed perpendicular distance of each true point from the straight start → target line
        (m), positive to the left of the direction of travel."""
        d = self.target - self.start
        rel = self.x_true - self.start
        return (d[0] * rel[:, 1] - d[1] * rel[:, 0]) / np.linalg.norm(d)

    def deviation_m(self) -> np.ndarray:
        """Perpendicular distance of each true point from the straight start → target line (m)."""
        return np.abs(self.signed_deviation_m())

    def max_deviation_m(self) -> float:
        return float(self.deviation_m().max())

    def signed_max_deviation_m(self) -> float:
        """The signed deviation (`signed_deviation_m`) where its magnitude is largest: which side
        of the path the reach bowed to, and how far."""
        signed = self.signed_deviation_m()
        return float(signed[int(np.argmax(np.abs(signed)))])

    def where_max_deviation(self) -> float:
        """How far along the path (0 at the start, 1 at the target) the largest deviation lies."""
        d = self.target - self.start
        k = int(np.argmax(self.deviation_m()))
        return float(np.clip((self.x_true[k] - self.start) @ d / (d @ d), 0.0, 1.0))


def reach_arrays(prefix: str, rec: Reach) -> dict[str, np.ndarray]:
    """A reach's recorded series (time, seen and true point, joints, commands) and its
    controller's trace, keyed ``<prefix>/<field>``: how the tests' artefacts store reaches."""
    arrays = {f"{prefix}/{field}": getattr(rec, field) for field in ("t_s", "x_seen", "x_true", "q", "u")}
    arrays.update({f"{prefix}/{field}": values for field, values in rec.trace.items()})
    return arrays


def task_reach(world, controller, start_q: np.ndarray | None, target: np.ndarray, phase: dict, *, tolerance_m: float,
               timeout_s: float, logger=None, after: Reach | None = None) -> Reach:
    """One reach of a task as its log shows it: the phase event (the condition, with `phase`'s
    fields, e.g. direction and repetition), the target pose and the 3-D scene at the reach's time
    0, then the reach (`reach`: from rest at `start_q`, or on from `after`), logged in its own time
    (a caller shifts `logger` to place it in the run's log), and its segment at its end."""
    if logger is not None:
        start = world.fk(start_q) if start_q is not None else after.x_true[-1]
        logger.event("/protocol/phase", 0.0, {"phase": controller.label, **phase,
                                              "target_m": np.asarray(target).tolist()})
        logger.pose("/target", 0.0, (*target, world.plane_z_m))
        log_scene(logger, world, 0.0, target, start)
    done = reach(world, controller, start_q, target, tolerance_m=tolerance_m, timeout_s=timeout_s, logger=logger,
                 after=after)
    if logger is not None:
        logger.segment(0.0, float(done.t_s[-1]), "reach", {
            "condition": controller.label, **phase, "target_m": done.target.tolist(),
            "start_m": done.start.tolist(), "reached": done.reached, "duration_s": done.duration_s,
            "max_deviation_m": done.max_deviation_m()})
    return done


def reach(world, controller, start_q: np.ndarray | None, target: np.ndarray, *, tolerance_m: float,
          timeout_s: float, logger=None, after: Reach | None = None) -> Reach:
    """Run one reach of `controller` in `world` from rest at joint pose `start_q` to point
    `target`; with `start_q` None, from wherever reach `after` left the world (the arm and the
    object as they are, possibly moving: targets visited one after another), the controller
    going on as it was (`Controller.go_on`). The reach's time runs from 0 at its start."""
    target = np.asarray(target, float)
    if start_q is not None:
        obs, t0 = world.reset(start_q), 0.0
    elif after is None or after.end is None:
        raise ValueError("a reach with no start pose goes on from an earlier reach: pass `after`")
    else:
        obs = after.end
        t0 = obs.t_s
    (controller.reset if start_q is not None else controller.go_on)()
    start = world.true_point()
    rows = {"t_s": [obs.t_s - t0], "x_seen": [obs.x], "x_true": [start], "q": [obs.q], "u": [np.zeros(2)]}
    if logger is not None:
        log_state(logger, world, obs, 0, obs.t_s - t0)
    reached = False
    while obs.t_s - t0 < timeout_s:
        if np.linalg.norm(obs.x - target) < tolerance_m:
            reached = True
            break
        u = controller.command(obs, target)
        obs = world.step(u)
        t = obs.t_s - t0
        for key, value in (("t_s", t), ("x_seen", obs.x), ("x_true", world.true_point()), ("q", obs.q), ("u", u)):
            rows[key].append(value)
        if logger is not None:
            log_state(logger, world, obs, len(rows["t_s"]) - 1, t)
    if not reached and np.linalg.norm(obs.x - target) < tolerance_m:
        reached = True
    return Reach(start=start, target=target, reached=reached, trace=controller.trace(), end=obs,
                 **{k: np.asarray(v, float) for k, v in rows.items()})
