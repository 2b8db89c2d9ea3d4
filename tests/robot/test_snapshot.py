"""``render_snapshot`` writes the camera's view and reports the detection."""

import cv2
import pytest
from _robot_cfg import load_robot

from neurocb.robot import render_snapshot


@pytest.mark.parametrize("name", ["ur3_reach", "ur3_deformable"])
def test_snapshot_written_with_detection(name, tmp_path):
    cfg = load_robot(name)
    out = tmp_path / "snap.png"
    summary = render_snapshot(cfg, out)
    img = cv2.imread(str(out))
    assert img.shape == (cfg.camera.height_px, cfg.camera.width_px, 3)
    assert summary["seen"] and summary["error_m"] < 5e-3
