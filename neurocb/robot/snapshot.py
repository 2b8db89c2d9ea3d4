"""``neurocb render CONFIG --out snapshot.png``: what the camera sees, at a glance (issue 3)."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from neurocb.config.robot import RobotConfig  # noqa: E402
from neurocb.runs.atomic import atomic_path  # noqa: E402

__all__ = ["render_snapshot"]


def render_snapshot(cfg: RobotConfig, out_path: str | os.PathLike[str], scale: int = 1) -> dict:
    """Render the scene of `cfg` at its reset pose and write the camera image as PNG.

    The detected centroid is drawn as a green cross and the simulator's true point as a small
    yellow circle.

    Parameters
    ----------
    cfg : RobotConfig
        The robot world.
    out_path : path
        PNG to write (parent folders are created).
    scale : int
        Upscale factor of the written image (nearest neighbour), for readability.

    Returns
    -------
    dict
        ``scene``, ``q_deg`` (controlled joints), ``true_m`` and ``estimated_m`` (world x, y),
        ``error_m`` (their distance; None when not seen), ``centroid_px``, ``seen``,
        ``not_seen_reason`` and ``path``.
    """
    from neurocb.robot.camera import MarkerNotSeen
    from neurocb.robot.world import World

    world = World.from_config(cfg.model_copy(update={"sensors": cfg.sensors.model_copy(
        update={"noise_std_m": 0.0, "on_marker_lost": "hold"})}), np.random.default_rng(0))
    try:
        rgb = world.render()
        true = world.true_point()
        bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
        if scale > 1:
            bgr = cv2.resize(bgr, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
        t_px = world.camera.project(world._true_point3(), world.data) * scale
        cv2.circle(bgr, tuple(int(round(v)) for v in t_px), 3 * scale, (0, 255, 255), 1, cv2.LINE_AA)
        summary: dict = {"scene": cfg.scene, "q_deg": np.rad2deg(world.arm.q(world.data)).round(4).tolist(),
                         "true_m": true.round(6).tolist(), "path": str(out_path)}
        try:
            c_px, est = world.camera.locate(rgb, world.data)
            e = est[:2]
            summary.update(seen=True, estimated_m=e.round(6).tolist(), centroid_px=c_px.round(3).tolist(),
                           error_m=float(np.linalg.norm(e - true)), not_seen_reason=None)
            c = tuple(int(round(v)) for v in c_px * scale)
            cv2.drawMarker(bgr, c, (0, 255, 0), cv2.MARKER_CROSS, 8 * scale, max(1, scale))
        except MarkerNotSeen as err:
            summary.update(seen=False, estimated_m=None, centroid_px=None, error_m=None,
                           not_seen_reason=err.reason)
        out = Path(out_path)
        out.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(out) as tmp:
            if not cv2.imwrite(str(tmp), bgr):
                raise OSError(f"could not write {out}")
        return summary
    finally:
        world.close()
