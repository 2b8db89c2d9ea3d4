"""Reaching: the paper's radial star, a tracked point's path and distance to target, and a
forward model's prediction against the sensed velocity (docs/model.md §10)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .style import CONDITION_NAMES, EXTRA_COLOURS, LAYER, REACH_COLOURS, as_xy, new_figure


def _draw_star(ax, centre, targets, trajectories, colours, adjustable="datalim") -> list[Any]:
    centre = as_xy(centre, "centre")
    targets = as_xy(targets, "targets").reshape(-1, 2)
    rel = (targets - centre) * 100.0
    handles: dict[str, Any] = {}
    if "desired" not in trajectories:
        for k, (x, y) in enumerate(rel):
            (line,) = ax.plot([0.0, x], [0.0, y], color=colours.get("desired", "tab:blue"),
                              lw=1.2, gid=f"desired:{k}", zorder=2)
            handles.setdefault("desired", line)
    for j, (label, paths) in enumerate(trajectories.items()):
        colour = colours.get(label, EXTRA_COLOURS[j % len(EXTRA_COLOURS)])
        for k, path in enumerate(paths):
            cm = (as_xy(path, f"trajectory {label}[{k}]") - centre) * 100.0
            (line,) = ax.plot(cm[:, 0], cm[:, 1], color=colour, lw=1.0,
                              alpha=0.85, gid=f"{label}:{k}", zorder=LAYER.get(label, 3))
            handles.setdefault(label, line)
    ax.plot(rel[:, 0], rel[:, 1], "o", mfc="none", mec="0.3", ms=8, zorder=4, gid="targets")
    ax.plot([0.0], [0.0], "+", color="0.1", ms=9, mew=1.5, zorder=4, gid="centre")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set_xlabel("x − x₀ (cm)")
    ax.set_ylabel("y − y₀ (cm)")
    ax.grid(color="0.92", lw=0.6)
    return [Line2D([], [], color=h.get_color(), lw=1.4, label=CONDITION_NAMES.get(k, k))
            for k, h in handles.items()] + [
        Line2D([], [], marker="o", ls="", mfc="none", mec="0.3", ms=8, label="target"),
        Line2D([], [], marker="+", ls="", color="0.1", ms=9, mew=1.5, label="start (centre)")]


def radial_star(
    centre: Sequence[float],
    targets: np.ndarray,
    trajectories: Mapping[str, Sequence[np.ndarray]],
    colours: Mapping[str, str] | None = None,
    *,
    title: str | None = "Radial reaching",
) -> Figure:
    """The paper's radial-reaching star (docs/model.md §10): 8 reaches from a common centre.

    Parameters
    ----------
    centre
        Start of every reach, ``(x, y)`` in m.
    targets
        ``(K, 2)`` target positions in m.
    trajectories
        ``{label: [(N_i, 2) paths in m, ...]}``, e.g. ``{"DM": [...], "DM+CB": [...]}``, any
        number of repetitions per label. Without a ``"desired"`` entry the straight
        centre→target paths are drawn as the desired ones.
    colours
        ``{label: colour}``; default the paper's: desired blue, DM alone black, DM + CB red.

    Returns
    -------
    matplotlib.figure.Figure
        One axes, equal aspect, in cm relative to ``centre``; each path is a line whose data is
        ``(path - centre) * 100`` and whose ``gid`` is ``"<label>:<index>"``.
    """
    colours = {**REACH_COLOURS, **(colours or {})}
    fig = new_figure(5.6, 5.4)
    ax = fig.subplots()
    handles = _draw_star(ax, centre, targets, trajectories, colours)
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=8, frameon=False)
    if title:
        ax.set_title(title)
    return fig


def radial_stars(
    centre: Sequence[float],
    targets: np.ndarray,
    stages: Mapping[str, Mapping[str, Sequence[np.ndarray]]],
    colours: Mapping[str, str] | None = None,
    *,
    title: str | None = "Radial reaching over training",
) -> Figure:
    """:func:`radial_star` side by side, one panel per stage (e.g. start / middle / end).

    ``stages`` is ``{panel title: trajectories}``; the panels share their axes.
    """
    if not stages:
        raise ValueError("radial_stars: no stages to plot")
    colours = {**REACH_COLOURS, **(colours or {})}
    fig = new_figure(4.0 * len(stages) + 0.6, 5.6)
    axes = fig.subplots(1, len(stages), sharex=True, sharey=True, squeeze=False)[0]
    handles: dict[str, Any] = {}
    for ax, (name, trajectories) in zip(axes, stages.items()):
        for h in _draw_star(ax, centre, targets, trajectories, colours, adjustable="box"):
            handles.setdefault(h.get_label(), h)
        ax.set_title(name, fontsize=10)
    for ax in axes[1:]:
        ax.set_ylabel("")
    fig.legend(handles=list(handles.values()), loc="outside lower center", ncol=min(len(handles), 7),
               fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def trajectory(
    times_s: np.ndarray,
    xy_m: np.ndarray,
    *,
    target_times_s: np.ndarray | None = None,
    targets_m: np.ndarray | None = None,
    title: str | None = "End-effector trajectory",
) -> Figure:
    """A tracked point's path in the motion plane and, with targets, its distance to target.

    Parameters
    ----------
    times_s, xy_m
        ``(N,)`` times in s and ``(N, 2)`` positions in m (world x, y: the arm's motion plane).
    target_times_s, targets_m
        ``(M,)`` times and ``(M, 2)`` positions of the target; each holds until the next.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: the path in cm (equal aspect; line data ``xy_m * 100``) and, with targets,
        the distance to the current target in cm over time; without, x and y over time.
    """
    t = np.asarray(times_s, dtype=np.float64).ravel()
    xy = as_xy(xy_m, "xy_m").reshape(-1, 2)
    if t.size != xy.shape[0]:
        raise ValueError(f"trajectory: {t.size} times for {xy.shape[0]} positions")
    fig = new_figure(10.0, 4.4)
    ax_path, ax_time = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.4]})
    cm = xy * 100.0
    ax_path.plot(cm[:, 0], cm[:, 1], color="tab:red", lw=1.2, gid="path", label="path")
    if cm.size:
        ax_path.plot(cm[0, 0], cm[0, 1], "o", color="tab:red", ms=5, label="start")
    have_targets = targets_m is not None and target_times_s is not None and np.size(targets_m)
    if have_targets:
        tt = np.asarray(target_times_s, dtype=np.float64).ravel()
        tg = as_xy(targets_m, "targets_m").reshape(-1, 2)
        ax_path.plot(tg[:, 0] * 100, tg[:, 1] * 100, "x", color="tab:blue", ms=8, mew=1.6,
                     label="target", gid="targets")
        idx = np.searchsorted(tt, t, side="right") - 1
        valid = idx >= 0
        dist = np.full(t.size, np.nan)
        dist[valid] = np.linalg.norm(xy[valid] - tg[idx[valid]], axis=1) * 100.0
        ax_time.plot(t, dist, color="tab:red", lw=1.2, gid="distance")
        ax_time.set_ylabel("distance to target (cm)")
        ax_time.set_ylim(bottom=0)
    else:
        ax_time.plot(t, cm[:, 0], lw=1.2, label="x", gid="x")
        ax_time.plot(t, cm[:, 1], lw=1.2, label="y", gid="y")
        ax_time.set_ylabel("position (cm)")
        ax_time.legend(fontsize=8)
    ax_time.set_xlabel("time (s)")
    ax_time.grid(color="0.92", lw=0.6)
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_path.set_xlabel("x (cm)")
    ax_path.set_ylabel("y (cm)")
    ax_path.grid(color="0.92", lw=0.6)
    ax_path.legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title)
    return fig


def predictions(panels: Mapping[str, Mapping[str, np.ndarray]], cycle_s: float, tau: int) -> Figure:
    """What a forward model predicted against what the camera then sensed: one row per panel
    (e.g. a condition and direction), x and y components; the prediction made at cycle t is
    drawn at t + τ, where it is compared, so a good model's curve lies on the sensed one."""
    fig = new_figure(9.0, 1.9 * max(len(panels), 1) + 0.4)
    axes = np.atleast_2d(fig.subplots(max(len(panels), 1), 2, sharex=True, squeeze=False))
    for row, (title, trace) in zip(axes, panels.items()):
        pred, sensed = np.asarray(trace["v_pred"], float), np.asarray(trace["v_sensed"], float)
        t = np.arange(len(sensed)) * cycle_s
        for j, (ax, name) in enumerate(zip(row, ("x", "y"))):
            ax.plot(t, sensed[:, j], color="black", lw=1.2, label="sensed v")
            ax.plot(t[tau:], pred[: len(t) - tau, j], color="tab:red", lw=1.2, label=f"ṽ made τ = {tau} cycles earlier")
            ax.set_ylabel(f"v{name} (s_ref)")
            ax.set_title(f"{title}: {name}", fontsize=9)
    fig.legend(handles=axes[0, 0].get_lines()[:2], loc="outside lower center", ncol=2, fontsize=8, frameon=False)
    for ax in axes[-1]:
        ax.set_xlabel("time in the reach (s)")
    return fig


def direction_colour(k: int, directions: int) -> Any:
    """One colour per direction of the star, around a cyclic colour map (0° red, like the compass)."""
    from matplotlib import colormaps

    return colormaps["hsv"](k / max(directions, 1) * 0.9)


def distance_to_target(
    panels: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray, int]]],
    directions: int,
    *,
    title: str | None = "Distance to target, per phase",
    numbered: bool = False,
) -> Figure:
    """Distance to target over each reach, one panel per phase (e.g. a test condition, or the start,
    middle and end of training), every reach of the phase a line coloured by its direction.

    Parameters
    ----------
    panels
        ``{phase: [(time in the reach (s), distance (m), direction index), ...]}``.
    directions
        Directions in the star (sets the colours and the legend); with `numbered`, targets visited
        one after another, labelled by their number.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per phase, sharing both axes; reach ``i`` of a panel is the line with ``gid``
        ``"<phase>:<i>"`` whose data are ``(t, distance × 100)`` (cm).
    """
    if not panels:
        raise ValueError("distance_to_target: no phases to plot")
    cols = min(len(panels), 4)
    rows = -(-len(panels) // cols)
    fig = new_figure(3.2 * cols + 0.6, 2.6 * rows + 0.9)
    axes = fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False).ravel()
    for ax, (phase, reaches) in zip(axes, panels.items()):
        for i, (t, d, k) in enumerate(reaches):
            ax.plot(np.asarray(t, float), np.asarray(d, float) * 100.0, color=direction_colour(k, directions),
                    lw=0.9, alpha=0.85, gid=f"{phase}:{i}")
        ax.set_title(f"{phase} ({len(reaches)} reaches)", fontsize=9)
        ax.grid(color="0.92", lw=0.6)
        ax.set_ylim(bottom=0)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    for ax in axes[(rows - 1) * cols:]:
        ax.set_xlabel("time in the reach (s)")
    for ax in axes[::cols]:
        ax.set_ylabel("distance to target (cm)")
    handles = [Line2D([], [], color=direction_colour(k, directions), lw=1.4,
                      label=str(k) if numbered else f"{360 * k / directions:g}°") for k in range(directions)]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(directions, 10 if numbered else 8), fontsize=8,
               frameon=False, title="target" if numbered else "direction of the target", title_fontsize=8)
    if title:
        fig.suptitle(title)
    return fig
