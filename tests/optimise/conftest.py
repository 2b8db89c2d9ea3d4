"""Small experiments for the study tests: the shipped robot and cerebellum, tiny budgets."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

MF = """
  mf:
    space:
      cerebellum.populations.MF.d:   [uniform, 2, 20]
      cerebellum.inputs.mossy.i_max: [loguniform, 4, 60]
    n_trials: {n}
    n_test: 3
    settle_ms: 20
    window_ms: 100
    algorithm: {algorithm}
"""
GC = """
  gc:
    space:
      cerebellum.projections.MF_GC.w_init:  [uniform, 1, 12]
      cerebellum.projections.GgC_GC.w_init: [uniform, -15, -0.5]
    ggc_desired_hz: 230
    phi: 1500
    n_trials: 3
    n_test: 3
    settle_ms: 20
    window_ms: 100
"""
PC = """
  pc:
    space:
      cerebellum.projections.BC_PC.w_init: [uniform, -60, -5]
    n_trials: 2
    n_test: 2
    settle_ms: 20
    window_ms: 100
"""

DCN = """
  dcn:
    space:
      cerebellum.projections.MF_DCN.w_init: [uniform, 1.5, 8]
      cb.dcn_max_hz:                        [uniform, 40, 200]
    n_trials: 2
    n_test: 2
    window_ms: 100
    settle_ms: 0
"""
# The reach loop at its cheapest (the DCN stage): 6 babbling targets, a 2-direction star, reaches
# cut at 0.5 s, the camera replaced by the simulator's point.
TINY_REACH = ["babble.n_targets=6", "radial.directions=2", "reach.timeout_s=0.5", "robot.camera.mode=ideal"]


def write_experiment(folder: Path, n: int = 12, algorithm: str = "atpe", stages: str = "mf", extra: str = "") -> Path:
    """An experiment file in `folder` including the shipped configs, with an `optimise` section."""
    text = (f"kind: experiment\nname: tiny\nseed: 3\n"
            f"robot: !include {ROOT / 'configs/robot/ur3_reach.yaml'}\n"
            f"dm: !include {ROOT / 'configs/network/dm.yaml'}\n"
            f"cerebellum: !include {ROOT / 'configs/network/cerebellum.yaml'}\n"
            "optimise:" + "".join({"mf": MF.format(n=n, algorithm=algorithm), "gc": GC, "pc": PC, "dcn": DCN}[s]
                                  for s in stages.split(",")) + extra)
    path = folder / "tiny.yaml"
    path.write_text(text)
    return path


@pytest.fixture
def experiment(tmp_path: Path) -> Path:
    return write_experiment(tmp_path)
