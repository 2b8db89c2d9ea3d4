"""Fixtures shared across test packages."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "protocols"))

from budget import TINY  # noqa: E402

RENDERED = [o for o in TINY if not o.startswith("robot.camera.mode")] + ["robot.camera.mode=render",
                                                                        "robot.camera.log_every_cycles=5"]
"""The tiny radial budget with the camera pipeline rendering, so that logs hold camera frames."""


@pytest.fixture(scope="session")
def rendered_radial_run(tmp_path_factory) -> Path:
    """The radial stage's run directory of the tiny radial experiment run end to end (every stage),
    the camera rendering and a frame logged every 5 cycles."""
    from neurocb.config import load_config
    from neurocb.protocols.evaluate import radial_stage
    from neurocb.protocols.stages import Pipeline

    root = tmp_path_factory.mktemp("rendered-runs")
    exp = load_config(ROOT / "experiments" / "radial.yaml", RENDERED)
    return radial_stage(Pipeline(exp, root=root, jobs=1))
