"""The robot world: a MuJoCo UR3 seen through a camera pipeline, late and noisy (docs/model.md §1, §9).

Public surface::

    World.from_config(cfg, rng) -> World      # one control cycle per world.step(u)
    Observation                               # what the sensors report after a cycle
    MarkerNotSeen, UnreachableError,          # typed failures
    SimulationError                           # MuJoCo warned or the state went non-finite
    render_snapshot(cfg, out_path) -> dict    # the camera's view with the detected centroid

This package knows MuJoCo and OpenCV only.  ``MUJOCO_GL`` defaults to ``egl`` (headless) and is
set before MuJoCo is first imported.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from neurocb.robot.camera import MarkerNotSeen  # noqa: E402
from neurocb.robot.kinematics import UnreachableError  # noqa: E402
from neurocb.robot.snapshot import render_snapshot  # noqa: E402
from neurocb.robot.world import Observation, SimulationError, World  # noqa: E402

__all__ = ["MarkerNotSeen", "Observation", "SimulationError", "UnreachableError", "World", "render_snapshot"]
