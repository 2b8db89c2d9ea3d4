"""Robot configuration: which scene, which joints move, the camera and the sensors (docs/model.md §1, §9).

Degrees, milliseconds and pixels live here, at the config boundary; :mod:`neurocb.robot`
converts them to SI once.  One control cycle is one camera frame period rounded to whole
milliseconds (:attr:`RobotConfig.cycle_ms`), so the SNN (1 ms steps) and the physics (a whole
number of MuJoCo steps) both fit a cycle exactly.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .scenes import scene_names

__all__ = [
    "ARM_JOINTS",
    "PLANAR_JOINTS",
    "CameraConfig",
    "HsvRange",
    "JointsConfig",
    "PhysicsConfig",
    "RobotConfig",
    "SensorsConfig",
    "TrackingConfig",
    "WorkspaceConfig",
]

ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
"""UR3 joint names, base to flange, as in the MJCF."""

PLANAR_JOINTS = ("shoulder_lift", "elbow", "wrist_1")
"""The joints with parallel axes: any two of them move the tracked point in one plane."""

JointName = Literal["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class PhysicsConfig(_Strict):
    """MuJoCo integration settings.

    Attributes
    ----------
    timestep_ms : float
        Physics step; must divide the control cycle (:attr:`RobotConfig.cycle_ms`).
    settle_ms : float
        Simulated time the scene runs with the arm held after a reset, before the first
        observation (lets a deformable object come to rest).  0 for a rigid scene; at most
        60 s (the cord settles in 3.3 s), since every reset runs it again.
    """

    timestep_ms: float = Field(1.0, gt=0.0, le=10.0)
    settle_ms: float = Field(0.0, ge=0.0, le=60_000.0)


class JointsConfig(_Strict):
    """The controlled joint pair, its task ranges and the pose of the held joints (docs/model.md §9).

    Attributes
    ----------
    controlled : (str, str)
        Two of :data:`PLANAR_JOINTS`, proximal first (end-effector task: shoulder_lift, elbow;
        deformable task: elbow, wrist_1).
    range_deg : ((lo, hi), (lo, hi))
        Task range of each controlled joint, in the order of `controlled`.
    pose_deg : dict
        Angle of every joint at reset.  Held joints stay there; the controlled joints' values
        are the default start pose.
    clamp_to_range : bool
        A software joint limit (like a UR safety limit): the servo reference never leaves
        `range_deg`, so a command pushing past a bound stops the joint there.
    """

    controlled: tuple[JointName, JointName]
    range_deg: tuple[tuple[float, float], tuple[float, float]]
    pose_deg: dict[JointName, float]
    clamp_to_range: bool = True

    @model_validator(mode="after")
    def _check(self) -> JointsConfig:
        a, b = self.controlled
        if a not in PLANAR_JOINTS or b not in PLANAR_JOINTS or a == b:
            raise ValueError(f"controlled must be two different joints of {PLANAR_JOINTS}, got {self.controlled}")
        if PLANAR_JOINTS.index(a) > PLANAR_JOINTS.index(b):
            raise ValueError(f"controlled must list the proximal joint first, got {self.controlled}")
        missing = [j for j in ARM_JOINTS if j not in self.pose_deg]
        if missing:
            raise ValueError(f"pose_deg must give every joint; missing {missing}")
        for name, (lo, hi) in zip(self.controlled, self.range_deg):
            if not lo < hi:
                raise ValueError(f"range_deg of {name} must have lo < hi, got [{lo}, {hi}]")
            if not lo <= self.pose_deg[name] <= hi:
                raise ValueError(f"pose_deg[{name}] = {self.pose_deg[name]} lies outside range_deg [{lo}, {hi}]")
        return self


class HsvRange(_Strict):
    """One inclusive OpenCV HSV box (H in [0, 180], S and V in [0, 255])."""

    low: tuple[int, int, int]
    high: tuple[int, int, int]

    @model_validator(mode="after")
    def _check(self) -> HsvRange:
        for lo, hi, top in zip(self.low, self.high, (180, 255, 255)):
            if not 0 <= lo <= hi <= top:
                raise ValueError(f"need 0 <= low <= high <= {top} per channel, got {self.low}..{self.high}")
        return self


class CameraConfig(_Strict):
    """The overhead camera and its colour filter (docs/model.md §9).

    Attributes
    ----------
    name : str
        MJCF camera name.
    mode : {"render", "ideal"}
        ``render``: render, threshold, moments, back-project (the real pipeline).  ``ideal``:
        skip rendering and report the simulator's tracked point (for speed only; noise,
        dead time and hold still apply).
    fps_hz : float
        Frame rate; one frame per control cycle.
    width_px, height_px : int
        Resolution.
    hsv_ranges : list of HsvRange
        Pixels inside any box are the target (red needs two: hue wraps at 0/180).
    min_area_px : int
        Fewer target pixels than this means "not seen".
    hidden_geom_groups : tuple of int
        MuJoCo geom groups (0-5) the camera's frames leave out.  The default hides group 0,
        the scenery (floor, wall mount, cable post): none of it has the target's colour or lies
        between the camera and the target, so the target's pixels are unchanged (the detected
        centroids match the full render within 0.1 px, tests/robot/test_camera.py), while a
        software-rendered (llvmpipe) frame costs less than half as much.  Flexes (the cable)
        follow MuJoCo's separate flex groups and are always drawn.  ``()`` renders everything.
        Pictures for people (``neurocb render``) always show the full scene.
    window_margin_px : int or None
        Tracking window, as a camera's region-of-interest readout: each capture renders and
        thresholds only the target's last bounding box grown by this many pixels on every side,
        and falls back to the whole frame at a reset or whenever the target is not seen whole
        inside the window (too few pixels, or any on its edge).  A target seen whole in the
        window has the whole frame's centroid exactly wherever the window's pixels equal the
        frame's, provided nothing else in the frame has its colour (true of both shipped
        scenes); the cut frustum rasterises a few edge pixels differently, which moves a
        centroid by < 0.1 px (tests/robot/test_camera.py).  The margin
        only has to exceed a frame's motion to keep the window in use: 8 px is 25 mm in the
        reach scene.  A software-rendered window costs about a third of a frame.  ``null``:
        always the whole frame.
    log_every_cycles : int
        A run's log (``/camera/image``, ``foxglove.CompressedImage``) gets the frame the pipeline
        measures every this many control cycles of a reach or babbling move, and at its start:
        10 is 3 frames per simulated second at 30 fps, about 2.4 ms of rendering and 0.7 ms of
        JPEG encoding each. 0: no frames. Only where ``mode`` is ``render``.
    log_format : {"jpeg", "png"}
        How logged frames are encoded (JPEG: ≈ 5 kB a frame; PNG: lossless, larger).
    """

    name: str = "overhead"
    mode: Literal["render", "ideal"] = "render"
    fps_hz: float = Field(30.0, gt=0.0, le=1000.0)
    width_px: int = Field(320, ge=16, le=4096)
    height_px: int = Field(240, ge=16, le=4096)
    hsv_ranges: tuple[HsvRange, ...] = Field(min_length=1)
    min_area_px: int = Field(20, ge=1)
    hidden_geom_groups: tuple[Annotated[int, Field(ge=0, le=5)], ...] = (0,)
    window_margin_px: int | None = Field(8, ge=1, le=4096)
    log_every_cycles: int = Field(10, ge=0)
    log_format: Literal["jpeg", "png"] = "jpeg"


class SensorsConfig(_Strict):
    """Latency and noise of the loop (docs/model.md §1).

    Attributes
    ----------
    dead_time_cycles : int
        τ of the camera: a frame captured at the end of cycle k is released to the controller at
        the end of cycle k + τ; until then the controller holds the latest released value.
    command_delay_cycles : int
        Actuation delay: a command issued at cycle k drives the joints during cycle k + d.
    noise_std_m : float
        Standard deviation of Gaussian noise added to each camera coordinate at capture.
    velocity_frames : int
        The camera velocity is the finite difference over this many frames,
        (x_k − x_{k−n}) / (t_k − t_{k−n}): n = 1 is the raw frame-to-frame difference, whose noise
        (√2·σ / T ≈ 21 mm/s for σ = 0.5 mm at 30 Hz) is as large as a slow reach; larger n trades
        noise (÷ n) for (n − 1)/2 frames of lag, as a camera pipeline's smoothing would.
    on_marker_lost : {"raise", "hold"}
        What a released frame in which the target was not seen does: raise
        :class:`neurocb.robot.MarkerNotSeen`, or report ``seen=False`` with the last seen
        position and velocity held.
    """

    dead_time_cycles: int = Field(2, ge=0)
    command_delay_cycles: int = Field(1, ge=0)
    noise_std_m: float = Field(0.0, ge=0.0)
    velocity_frames: int = Field(1, ge=1)
    on_marker_lost: Literal["raise", "hold"] = "raise"


class TrackingConfig(_Strict):
    """What the camera tracks: a site (the tool's marker) or a flex (the deformable object).

    The ground truth used by tests and metrics is the site's position or the mean of the
    flex's vertices.
    """

    target: Literal["site", "flex"]
    name: str


class WorkspaceConfig(_Strict):
    """Task geometry in the motion plane (world x, y in metres, docs/model.md §10).

    Attributes
    ----------
    centre_m : (x, y)
        The centre of the task: for reaching, the common start of the radial star.
    """

    centre_m: tuple[float, float]


class RobotConfig(_Strict):
    """A complete robot world: scene, joints, physics, camera, sensors, tracked point."""

    kind: Literal["robot"] = "robot"
    scene: Literal["reach", "deformable"]
    physics: PhysicsConfig = PhysicsConfig()
    joints: JointsConfig
    camera: CameraConfig
    sensors: SensorsConfig = SensorsConfig()
    tracking: TrackingConfig
    workspace: WorkspaceConfig

    @property
    def cycle_ms(self) -> int:
        """Control cycle (= camera frame period) in whole milliseconds."""
        return max(1, round(1000.0 / self.camera.fps_hz))

    def reference_issues(self):
        """Names the scene must define: the camera, the controlled and posed joints, the tracked
        site or flex (read from the MJCF, `config.scenes`)."""
        names = scene_names(self.scene)

        def missing(kind: str, name: str) -> str:
            plural = "flexes" if kind == "flex" else f"{kind}s"
            return (f"scene '{self.scene}' has no {kind} '{name}' (its {plural}: "
                    f"{', '.join(sorted(names[kind])) or 'none'})")

        if self.camera.name not in names["camera"]:
            yield ("camera", "name"), missing("camera", self.camera.name)
        for i, joint in enumerate(self.joints.controlled):
            if joint not in names["joint"]:
                yield ("joints", "controlled", i), missing("joint", joint)
        for joint in self.joints.pose_deg:
            if joint not in names["joint"]:
                yield ("joints", "pose_deg", joint), missing("joint", joint)
        if self.tracking.name not in names[self.tracking.target]:
            yield ("tracking", "name"), missing(self.tracking.target, self.tracking.name)

    @model_validator(mode="after")
    def _check(self) -> RobotConfig:
        steps = self.cycle_ms / self.physics.timestep_ms
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ValueError(
                f"physics.timestep_ms = {self.physics.timestep_ms} must divide the control cycle of "
                f"{self.cycle_ms} ms (camera.fps_hz = {self.camera.fps_hz})")
        return self
