"""configs/network/cerebellum_cortex.yaml puts each cortical layer where its comments say.

The operating point is measured with `analysis.layer_checks` on the config's own network
(its seed, evenly spaced mossy centres, `random_signals`, the olive on `random_errors`), the
targets of the cortex issue: 5–20 % of granule cells active per cycle, a graded Purkinje layer
(monotonic, ≥ 5 Hz per mV/ms, < 3 Hz off its line) and Purkinje cells that move at least half of
the deep nuclei's range. The config's comments give the same checks on the seed-0 run's inputs.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from neurocb.analysis import layer_checks as lc
from neurocb.config import load_config
from neurocb.config.schema import NetworkConfig

CORTEX = Path(__file__).resolve().parents[2] / "configs" / "network" / "cerebellum_cortex.yaml"


@pytest.fixture(scope="module")
def checks() -> dict:
    return lc.layer_checks(load_config(CORTEX, expect=NetworkConfig))


def test_granule_layer_active_share(checks):
    assert 0.05 <= checks["gc_active_fraction"] <= 0.20


def test_purkinje_cells_graded(checks):
    assert checks["pc_rate_monotonic"]
    assert checks["pc_gain_hz_per_mv_ms"] >= 5.0
    assert checks["pc_gain_residual_hz"] < 3.0


def test_purkinje_cells_move_the_nuclei(checks):
    assert checks["dcn_modulation_by_pc"] >= 0.5


def test_extends_the_efference_network():
    cortex = load_config(CORTEX, expect=NetworkConfig)
    efference = load_config(CORTEX.parent / "cerebellum_efference.yaml", expect=NetworkConfig)
    assert cortex.populations["MF"] == efference.populations["MF"]
    assert cortex.plasticity == efference.plasticity
    assert cortex.inputs["mossy"].variables == efference.inputs["mossy"].variables
