"""The deformable test's figures (docs/model.md §10): the centroid's distance to each target over
time, per condition (the paper's figure), and the centroid's paths over the camera image."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from .style import CONDITION_NAMES, PAPER_STYLE, REACH_COLOURS, new_figure


def centroid_distances(panels: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]], tolerance_m: float) -> Figure:
    """Per condition, the centroid's distance to each target (mm) over the time since that target
    was set, one line per target, the success tolerance dashed."""
    fig = new_figure(3.2 * len(panels), 3.0)
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
    cmap = colormaps["viridis"]
    for ax, (label, curves) in zip(axes, panels.items()):
        for k, (t, d) in enumerate(curves):
            ax.plot(t, 1e3 * np.asarray(d), color=cmap(k / max(1, len(curves) - 1)), lw=1.0, label=f"{k}")
        ax.axhline(1e3 * tolerance_m, **PAPER_STYLE, label="success tolerance")
        ax.set_title(CONDITION_NAMES.get(label, label))
        ax.set_xlabel("time since the target was set (s)")
    axes[0].set_ylabel("centroid distance to target (mm)")
    handles, labels = axes[-1].get_legend_handles_labels()
    fig.legend(handles, labels, title="target", loc="outside right center", fontsize="x-small",
               title_fontsize="x-small")
    return fig


def centroid_paths(rgb: np.ndarray, targets_px: np.ndarray, paths: Mapping[str, Sequence[np.ndarray]],
                   reachable_px: np.ndarray | None = None) -> Figure:
    """The targets (numbered circles), each condition's centroid path as the camera saw it and,
    if given, the reachable set's points the targets were drawn from (white dots), over the
    camera's image, in its pixels."""
    fig = new_figure(6.0, 4.6)
    ax = fig.subplots()
    ax.imshow(rgb)
    if reachable_px is not None and len(reachable_px):
        ax.plot(reachable_px[:, 0], reachable_px[:, 1], ".", color="white", ms=1.5, alpha=0.6,
                label="reachable (babbling)")
    for label, per_target in paths.items():
        for k, px in enumerate(per_target):
            px = np.asarray(px)
            ax.plot(px[:, 0], px[:, 1], color=REACH_COLOURS.get(label), lw=1.0,
                    label=CONDITION_NAMES.get(label, label) if k == 0 else None)
    for k, (x, y) in enumerate(np.asarray(targets_px)):
        ax.plot(x, y, "o", mfc="none", mec="yellow", ms=8, label="target" if k == 0 else None)
        ax.annotate(str(k), (x, y), xytext=(4, 4), textcoords="offset points", color="yellow", fontsize="small")
    shown = np.concatenate([np.asarray(targets_px), *(np.asarray(px) for per in paths.values() for px in per)])
    lo, hi = shown.min(axis=0) - 25, shown.max(axis=0) + 25
    ax.set_xlim(max(0, lo[0]), min(rgb.shape[1], hi[0]))
    ax.set_ylim(min(rgb.shape[0], hi[1]), max(0, lo[1]))
    ax.set_title("centroid paths over the camera image (pixels)")
    fig.legend(loc="outside lower center", ncol=4, fontsize="small", facecolor="0.8")
    ax.set_axis_off()
    return fig
