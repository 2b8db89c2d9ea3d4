"""The shipped robot configs validate; bad ones fail with a clear message."""

import pytest
from _robot_cfg import CONFIGS, load_robot
from pydantic import ValidationError

from neurocb.config.robot import RobotConfig


@pytest.mark.parametrize("name", ["ur3_reach", "ur3_deformable"])
def test_shipped_configs_load(name):
    cfg = load_robot(name)
    assert cfg.kind == "robot" and cfg.cycle_ms == 33
    assert (CONFIGS / f"{name}.yaml").read_text().startswith("kind: robot")


@pytest.mark.parametrize("change, message", [
    (lambda d: d.update(extra=1), "extra"),
    (lambda d: d["joints"].update(range_deg=[[-135.0, -170.0], [-60.0, 0.0]]), "lo < hi"),
    (lambda d: d["joints"].update(controlled=["elbow", "shoulder_lift"]), "proximal"),
    (lambda d: d["joints"]["pose_deg"].update(elbow=10.0), "outside"),
    (lambda d: d["physics"].update(timestep_ms=2.0), "divide"),
])
def test_bad_configs_are_rejected(change, message):
    data = load_robot("ur3_reach").model_dump(mode="json")
    change(data)
    with pytest.raises(ValidationError, match=message):
        RobotConfig.model_validate(data)
