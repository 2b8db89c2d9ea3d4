"""Camera pipeline: render, colour threshold, image moments, pinhole back-projection, as the paper's overhead camera.

The camera reports the tracked point the way the paper's overhead camera does: pixels whose HSV
colour lies in the configured boxes form a mask; its moments give the centroid
``C = (M10/M00, M01/M00)``; the pinhole model turns it into metres in the motion plane,
``x1 = (Cx - Px)·x3/F``, ``x2 = (Cy - Py)·x3/F`` at the plane's depth x3.  Intrinsics come from
the MuJoCo camera: ``F = (H/2)/tan(fovy/2)``, ``P = (W/2, H/2)``.  Pixel (i, j) covers
[i, i+1) × [j, j+1), so the centroid of pixel indices is shifted by +0.5 px before use (without
it the estimate is biased by half a pixel, 1-3 mm).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Sequence

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from .render import Offscreen, Window  # noqa: E402

__all__ = ["Camera", "Intrinsics", "MarkerNotSeen", "back_project", "centroid_px", "segment"]


class MarkerNotSeen(RuntimeError):
    """The target is not (fully) in the image: too few pixels, or the blob touches the border.

    Attributes
    ----------
    reason : str
        ``"no pixels"``, ``"too small"`` or ``"touches border"``.
    t_s : float or None
        Simulated capture time of the frame, when known.
    """

    def __init__(self, reason: str, detail: str = "", t_s: float | None = None) -> None:
        self.reason = reason
        self.t_s = t_s
        when = f" in the frame captured at t = {t_s:.3f} s" if t_s is not None else ""
        super().__init__(f"target not seen{when}: {reason}" + (f" ({detail})" if detail else ""))


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels (square pixels, principal point at the image centre)."""

    width_px: int
    height_px: int
    focal_px: float
    cx_px: float
    cy_px: float

    @classmethod
    def from_mujoco(cls, model: mujoco.MjModel, camera: str, width_px: int, height_px: int) -> Intrinsics:
        """Intrinsics of MJCF camera `camera` rendered at `width_px` × `height_px`.

        MuJoCo's fovy is the vertical field of view; a camera given by sensor size and focal
        length instead is not supported.
        """
        cam = model.camera(camera)
        if np.any(model.cam_sensorsize[cam.id] > 0) or int(model.cam_projection[cam.id]) != 0:
            raise ValueError(f"camera {camera!r} must be a perspective camera given by fovy")
        focal = (height_px / 2.0) / np.tan(np.deg2rad(float(cam.fovy[0])) / 2.0)
        return cls(width_px, height_px, float(focal), width_px / 2.0, height_px / 2.0)


def segment(rgb: np.ndarray, hsv_ranges: Sequence[tuple[Sequence[int], Sequence[int]]]) -> np.ndarray:
    """Binary mask (uint8, 0/255) of the pixels of an RGB image inside any HSV box.

    OpenCV's HSV: H in [0, 180], S and V in [0, 255]; red needs two boxes (hue wraps at 0/180).
    """
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    mask = np.zeros(rgb.shape[:2], np.uint8)
    for low, high in hsv_ranges:
        mask |= cv2.inRange(hsv, np.asarray(low, np.uint8), np.asarray(high, np.uint8))
    return mask


def centroid_px(mask: np.ndarray, min_area_px: int = 1, t_s: float | None = None,
                origin: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Centroid of a mask in continuous pixel coordinates (x right, y down), the paper's image moments M10/M00, M01/M00.

    `origin` is the frame pixel at the mask's corner, for a mask of a window of the frame: the
    frame's moments are the window's shifted by it, M10 = M10_w + x0·M00, sums of integers and so
    exact in doubles, so a window holding the frame's pixels gives the frame's centroid bit for bit.

    Raises
    ------
    MarkerNotSeen
        If the mask has fewer than `min_area_px` pixels or any of them lies on its border (the
        target may be cut off, so its centroid would be wrong).
    """
    m = cv2.moments(mask, binaryImage=True)
    area = m["m00"]
    if area == 0:
        raise MarkerNotSeen("no pixels", t_s=t_s)
    if area < min_area_px:
        raise MarkerNotSeen("too small", f"{int(area)} < {min_area_px} px", t_s=t_s)
    if mask[0, :].any() or mask[-1, :].any() or mask[:, 0].any() or mask[:, -1].any():
        raise MarkerNotSeen("touches border", t_s=t_s)
    x0, y0 = origin
    return np.array([(m["m10"] + x0 * area) / area + 0.5, (m["m01"] + y0 * area) / area + 0.5])


def back_project(c_px: np.ndarray, intr: Intrinsics, depth_m: float,
                 cam_pos: np.ndarray, cam_mat: np.ndarray) -> np.ndarray:
    """World point (3-D, metres) seen at pixel `c_px` on the plane `depth_m` ahead of the camera.

    Implements the paper's ``x1 = (Cx - Px)·x3/F``, ``x2 = (Cy - Py)·x3/F``; the camera frame is
    MuJoCo's (looking along -z, image y down = camera -y).  `cam_pos`, `cam_mat` are the camera's
    world pose (``data.cam_xpos``, ``data.cam_xmat`` reshaped to 3 × 3).
    """
    x1 = (c_px[0] - intr.cx_px) * depth_m / intr.focal_px
    x2 = (c_px[1] - intr.cy_px) * depth_m / intr.focal_px
    return cam_pos + cam_mat @ np.array([x1, -x2, -depth_m])


class Camera:
    """One MuJoCo camera with its renderer and colour pipeline.

    The renderer is created once and reused; call :meth:`capture` only at capture instants.

    Parameters
    ----------
    model : mujoco.MjModel
        The scene; its offscreen buffer is enlarged if smaller than the resolution.
    name : str
        MJCF camera name.
    width_px, height_px : int
        Resolution.
    hsv_ranges : sequence of (low, high)
        Colour boxes of the target (OpenCV HSV).
    min_area_px : int
        Minimum target area in pixels.
    depth_m : float
        Distance from the camera to the motion plane along the optical axis (the paper's x3),
        known from the scene's geometry as a calibrated rig would know it.
    hidden_geom_groups : sequence of int
        Geom groups left out of the frames the pipeline measures (see
        :attr:`neurocb.config.robot.CameraConfig.hidden_geom_groups`: scenery that can neither
        colour nor hide the target costs render time and changes no target pixel).
    window_margin_px : int or None
        Tracking window (:attr:`neurocb.config.robot.CameraConfig.window_margin_px`): a capture
        renders and measures only the last target's bounding box grown by this margin, and the
        whole frame when that window does not hold the whole target; None: always the whole frame.
    """

    def __init__(self, model: mujoco.MjModel, name: str, width_px: int, height_px: int,
                 hsv_ranges: Sequence[tuple[Sequence[int], Sequence[int]]], min_area_px: int,
                 depth_m: float, hidden_geom_groups: Sequence[int] = (), window_margin_px: int | None = None) -> None:
        self.name = name
        self.cam_id = model.camera(name).id
        self.intrinsics = Intrinsics.from_mujoco(model, name, width_px, height_px)
        self.hsv_ranges = [(tuple(lo), tuple(hi)) for lo, hi in hsv_ranges]
        self.min_area_px = min_area_px
        self.depth_m = float(depth_m)
        self.window_margin_px = window_margin_px
        self._window: Window | None = None
        self._renderer = Offscreen(model, self.cam_id, width_px, height_px)
        self._full_scene = mujoco.MjvOption()
        self._measured_scene = mujoco.MjvOption()
        for g in hidden_geom_groups:
            self._measured_scene.geomgroup[g] = 0

    def render(self, data: mujoco.MjData, scenery: bool = False) -> np.ndarray:
        """RGB image (height × width × 3, uint8, row 0 at the top) of the current state.

        By default the frame the pipeline measures (hidden geom groups left out); with
        `scenery` every default-visible group, for pictures.
        """
        return self._renderer.render(data, self._full_scene if scenery else self._measured_scene)

    def locate(self, rgb: np.ndarray, data: mujoco.MjData, t_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Centroid in pixels and its world position (3-D) in image `rgb` taken in state `data`.

        Raises
        ------
        MarkerNotSeen
            See :func:`centroid_px`.
        """
        return self._placed(centroid_px(segment(rgb, self.hsv_ranges), self.min_area_px, t_s), data)

    def capture(self, data: mujoco.MjData, t_s: float | None = None) -> np.ndarray:
        """Render now and return the target's world position (3-D, metres).

        With a tracking window, the window is tried first, and used when the target lies inside
        it without touching its edge: its centroid is then the whole frame's exactly wherever
        the window's pixels equal the frame's (the moments are shifted by the window's corner),
        and within 0.1 px where the cut frustum rasterised an edge pixel differently. Otherwise
        the whole frame is measured.  Either way the window then moves to the target just seen.
        """
        if self._window is not None:
            try:
                return self._measure(data, self._window, t_s)
            except MarkerNotSeen:
                pass
        return self._measure(data, None, t_s)

    @property
    def window(self) -> Window | None:
        """Where the next capture looks first (None: the whole frame)."""
        return self._window

    def forget(self) -> None:
        """Drop the tracking window: the next capture measures the whole frame (after a reset)."""
        self._window = None

    def project(self, point: np.ndarray, data: mujoco.MjData) -> np.ndarray:
        """Pixel (continuous, x right, y down) at which a world point appears (for drawing)."""
        rel = data.cam_xmat[self.cam_id].reshape(3, 3).T @ (np.asarray(point) - data.cam_xpos[self.cam_id])
        f, cx, cy = self.intrinsics.focal_px, self.intrinsics.cx_px, self.intrinsics.cy_px
        return np.array([cx + f * rel[0] / -rel[2], cy - f * rel[1] / -rel[2]])

    def close(self) -> None:
        """Free the renderer's GL context."""
        self._renderer.close()

    def _placed(self, c_px: np.ndarray, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        pos = back_project(c_px, self.intrinsics, self.depth_m, data.cam_xpos[self.cam_id],
                           data.cam_xmat[self.cam_id].reshape(3, 3))
        return c_px, pos

    def _measure(self, data: mujoco.MjData, window: Window | None, t_s: float | None) -> np.ndarray:
        """Render `window` (None: the whole frame), find the target whole in it, move the window
        there; the target's world position."""
        mask = segment(self._renderer.render(data, self._measured_scene, window), self.hsv_ranges)
        origin = (0, 0) if window is None else (window.x0, window.y0)
        c = centroid_px(mask, self.min_area_px, t_s, origin)
        if self.window_margin_px is not None:
            x, y, w, h = cv2.boundingRect(mask)
            frame = (self.intrinsics.width_px, self.intrinsics.height_px)
            self._window = Window.around(x + origin[0], y + origin[1], w, h, self.window_margin_px, frame)
        return self._placed(c, data)[1]
