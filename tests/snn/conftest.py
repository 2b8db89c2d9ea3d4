"""Fixtures for neurocb.snn tests: a per-test seed derived from the test's name."""

from __future__ import annotations

import hashlib
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))  # for snnref (independent reference code)


@pytest.fixture
def seed(request: pytest.FixtureRequest) -> int:
    """A 31-bit seed from the test's name (parameters included), so a failure reproduces."""
    digest = hashlib.sha256(request.node.name.encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


@pytest.fixture
def rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)
