"""Offscreen rendering of one MuJoCo camera, the whole frame or a window of it.

A window is a rectangle of the frame's pixels rendered on its own: the camera's frustum is cut
down to the rectangle (an off-axis frustum), so its pixels are the frame's pixels at the same
places (up to a few edge pixels the rasteriser rounds the other way), and only they are drawn,
thresholded and read back — a camera's region-of-interest readout.  Software rendering (Mesa's
llvmpipe, the headless default) pays per pixel, so a window around a small target costs a
fraction of a frame (docs/robot.md, the tracking window).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["Offscreen", "Window"]


@dataclass(frozen=True)
class Window:
    """Pixels [x0, x0 + width) × [y0, y0 + height) of a frame (x right, y down, row 0 at the top)."""

    x0: int
    y0: int
    width: int
    height: int

    @classmethod
    def around(cls, x: int, y: int, width: int, height: int, margin: int, frame: tuple[int, int]) -> Window:
        """The box (x, y, width, height) grown by `margin` pixels on every side, clipped to a
        frame of `frame` = (width, height) pixels."""
        x0, y0 = max(x - margin, 0), max(y - margin, 0)
        x1, y1 = min(x + width + margin, frame[0]), min(y + height + margin, frame[1])
        return cls(x0, y0, x1 - x0, y1 - y0)


class Offscreen:
    """MuJoCo's offscreen renderer for camera `camera_id` at `width` × `height` pixels.

    The same calls as `mujoco.Renderer` (a GL context, `mjv_updateScene`, `mjr_render`,
    `mjr_readPixels`), made here because that class renders and reads back only its whole frame.
    """

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int) -> None:
        self.width, self.height = width, height
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self._model = model
        self._gl = mujoco.GLContext(width, height)
        self._gl.make_current()
        self._scene = mujoco.MjvScene(model, maxgeom=10000)
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id

    def render(self, data: mujoco.MjData, option: mujoco.MjvOption, window: Window | None = None) -> np.ndarray:
        """RGB (rows × columns × 3, uint8, row 0 at the top) of the whole frame, or of `window`."""
        if self._context is None:
            raise RuntimeError("render called after close")
        mujoco.mjv_updateScene(self._model, data, option, None, self._camera, mujoco.mjtCatBit.mjCAT_ALL.value,
                               self._scene)
        w = window if window is not None else Window(0, 0, self.width, self.height)
        if window is not None:
            for eye in self._scene.camera:
                _cut_frustum(eye, w, self.width, self.height)
        self._gl.make_current()
        rect = mujoco.MjrRect(0, 0, w.width, w.height)
        mujoco.mjr_render(rect, self._scene, self._context)
        rgb = np.empty((w.height, w.width, 3), np.uint8)
        mujoco.mjr_readPixels(rgb, None, rect, self._context)
        return rgb[::-1]

    def close(self) -> None:
        """Free the GL context (and the MuJoCo context bound to it)."""
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
            self._gl.free()


def _cut_frustum(eye: mujoco.MjvGLCamera, w: Window, width: int, height: int) -> None:
    """Narrow `eye`'s frustum (at the near plane: centre ± half-width, bottom to top) from the
    whole frame to window `w`.  MuJoCo leaves the half-width 0 for a camera given by fovy, meaning
    the viewport's aspect, so it is made explicit first."""
    pixel = (eye.frustum_top - eye.frustum_bottom) / height
    half = eye.frustum_width if eye.frustum_width else 0.5 * width * pixel
    left = eye.frustum_center - half + w.x0 * pixel
    top = eye.frustum_top - w.y0 * pixel
    eye.frustum_center = left + 0.5 * w.width * pixel
    eye.frustum_width = 0.5 * w.width * pixel
    eye.frustum_top = top
    eye.frustum_bottom = top - w.height * pixel
