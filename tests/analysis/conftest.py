"""A tiny radial experiment run once per session (babbling, DM, CB training, the test; seconds),
for the tests that read a real run's artefacts back: rates, `neurocb plot`, `neurocb report`."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

RADIAL = Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml"


@pytest.fixture(scope="session")
def tiny_radial(tmp_path_factory) -> Path:
    """The runs folder of a tiny radial experiment; its radial run is the newest `*-radial`."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "protocols"))
    from budget import TINY

    from neurocb.config import load_config
    from neurocb.protocols.evaluate import radial_stage
    from neurocb.protocols.stages import Pipeline

    root = tmp_path_factory.mktemp("runs")
    radial_stage(Pipeline(load_config(RADIAL, TINY), root=root))
    return root
