"""Writes docs/foxglove/neurocb.json, the Foxglove layout for neurocb's run logs.

Made with Foxglove's own layout classes (``pip install foxglove-sdk``, 0.30; not a neurocb
dependency), so the file is in the format Foxglove imports. Run: ``python docs/foxglove/make_layout.py``.
Which topics feed which panel: README, "Viewing a run in Foxglove"; tests/test_run_log.py checks
that a real run's log carries every topic and field the layout reads.
"""

from __future__ import annotations

import json
from pathlib import Path

from foxglove.layouts import (BaseRendererPoseTopicSettings, BaseRendererSceneUpdateTopicSettings, ImageConfig,
                              ImageModeConfig, ImagePanel, Layout, PlotConfig, PlotPanel, PlotSeries, PlotXAxisPath,
                              SplitContainer, SplitItem, StateTransitionsConfig, StateTransitionsPanel,
                              StateTransitionsSeries, TabContainer, TabItem, ThreeDeeCameraState, ThreeDeeConfig,
                              ThreeDeePanel)

OUT = Path(__file__).with_name("neurocb.json")

JOINTS = ("shoulder_lift", "elbow")
"""The joints the shipped robot configs control."""

POPULATIONS = {"DCN": ("x+", "x-", "y+", "y-"), "PC": ("x+", "x-", "y+", "y-"), "IO": ("x+", "x-", "y+", "y-"),
               "MF": ("q1", "q2", "v_hat_x", "v_hat_y"), "GC": ()}
"""Rate plots: each population and the assemblies the shipped cerebellum gives it."""


def _series(value: str, label: str, **kw) -> PlotSeries:
    return PlotSeries(value=value, label=label, enabled=True, timestamp_method="receiveTime", **kw)


def _rates(pop: str, assemblies: tuple[str, ...]) -> PlotPanel:
    """One batch message holds many 10 ms windows: plot its arrays against its window times."""
    topic = f"/snn/{pop}/rate"
    series = [_series(f"{topic}.mean_hz[:]", f"{pop} mean (Hz)")]
    series += [_series(f'{topic}.assemblies[:]{{name=="{a}"}}.mean_hz[:]', f"{pop} {a} (Hz)") for a in assemblies]
    return PlotPanel(title=f"{pop} rate", config=PlotConfig(
        paths=series, x_axis_val="custom", x_axis_path=PlotXAxisPath(value=f"{topic}.t[:]", enabled=True),
        x_axis_label="simulated time (s)", y_axis_label="Hz", show_legend=True, legend_display="floating",
        is_synced=True))


def layout() -> Layout:
    three_d = ThreeDeePanel(title="arm, marker and target", config=ThreeDeeConfig(
        follow_tf="world", follow_mode="follow-none",
        camera_state=ThreeDeeCameraState(distance=0.9, perspective=True, phi=35.0, theta_offset=-60.0,
                                         target=(0.3, 0.0, 0.45)),
        topics={"/scene": BaseRendererSceneUpdateTopicSettings(visible=True),
                "/arm/ee": BaseRendererPoseTopicSettings(visible=True, type="axis", axis_scale=0.3),
                "/target": BaseRendererPoseTopicSettings(visible=True, type="arrow", color="#1a4dff")}))
    camera = ImagePanel(title="camera (what the pipeline measures)",
                        config=ImageConfig(image_mode=ImageModeConfig(image_topic="/camera/image")))
    reach = PlotPanel(title="target vs end-effector (seen), m", config=PlotConfig(
        paths=[_series("/arm/ee.pose.position.x", "seen x"), _series("/arm/ee.pose.position.y", "seen y"),
               _series("/target.pose.position.x", "target x", line_interpolation="step"),
               _series("/target.pose.position.y", "target y", line_interpolation="step")],
        x_axis_val="timestamp", y_axis_label="m", show_legend=True, legend_display="floating", is_synced=True))
    joints = PlotPanel(title="joints, rad and rad/s", config=PlotConfig(
        paths=[_series(f'/arm/joints.joints[:]{{name=="{j}"}}.{field}', f"{j} {field}")
               for j in JOINTS for field in ("position", "velocity")],
        x_axis_val="timestamp", show_legend=True, legend_display="floating", is_synced=True))
    phases = StateTransitionsPanel(title="condition of each reach", config=StateTransitionsConfig(
        paths=[StateTransitionsSeries(value="/protocol/phase.phase", label="condition", enabled=True,
                                      timestamp_method="receiveTime")], is_synced=True))
    robot_side = SplitContainer(direction="column", items=[
        SplitItem(proportion=3, content=three_d), SplitItem(proportion=2, content=camera)])
    plots = SplitContainer(direction="column", items=[
        SplitItem(proportion=1, content=phases), SplitItem(proportion=3, content=reach),
        SplitItem(proportion=3, content=joints)])
    rates = TabContainer(selected_tab_index=0, tabs=[TabItem(title=pop, content=_rates(pop, a))
                                                     for pop, a in POPULATIONS.items()])
    right = SplitContainer(direction="column", items=[SplitItem(proportion=1, content=plots),
                                                      SplitItem(proportion=1, content=rates)])
    return Layout(content=SplitContainer(direction="row", items=[SplitItem(proportion=1, content=robot_side),
                                                                 SplitItem(proportion=1, content=right)]))


if __name__ == "__main__":
    OUT.write_text(json.dumps(json.loads(layout().to_json()), indent=2) + "\n")
    print(OUT)
