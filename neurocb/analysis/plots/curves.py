"""Curves against one x: a figure over trials or time (e.g. e_pred over training) and a
sweep's conditions against the swept value."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from .style import EXTRA_COLOURS, REACH_COLOURS, new_figure


def series(
    x: np.ndarray,
    ys: Mapping[str, np.ndarray],
    xlabel: str,
    ylabel: str,
    *,
    title: str | None = None,
    colours: Mapping[str, str] | None = None,
    marker: str | None = None,
    logy: bool = False,
) -> Figure:
    """Curves over a shared x, e.g. e_pred over trials or distance to target over time.

    Parameters
    ----------
    x
        ``(T,)`` x values.
    ys
        ``{label: (T,) values}``, or ``(R, T)`` for R repetitions, drawn as their mean with a
        ±1 sd band.
    xlabel, ylabel
        Axis labels; include units, e.g. ``"distance to target (mm)"``.
    colours
        ``{label: colour}``; the paper's reaching colours (DM black, DM + CB red) by default.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; line ``k`` holds ``(x, ys[label])`` (or the mean over repetitions).
    """
    x = np.asarray(x, dtype=np.float64).ravel()
    colours = {**REACH_COLOURS, **(colours or {})}
    fig = new_figure(6.4, 3.8)
    ax = fig.subplots()
    for j, (label, y) in enumerate(ys.items()):
        y = np.asarray(y, dtype=np.float64)
        colour = colours.get(label, f"C{j}")
        if y.ndim == 2:
            if y.shape[1] != x.size:
                raise ValueError(f"series: {label} has {y.shape[1]} columns for {x.size} x values")
            mean, sd = np.nanmean(y, axis=0), np.nanstd(y, axis=0)
            ax.fill_between(x, mean - sd, mean + sd, color=colour, alpha=0.18, lw=0)
            ax.plot(x, mean, color=colour, marker=marker, label=f"{label} (mean ± sd, n={y.shape[0]})",
                    gid=label)
        else:
            if y.size != x.size:
                raise ValueError(f"series: {label} has {y.size} values for {x.size} x values")
            ax.plot(x, y, color=colour, marker=marker, label=label, gid=label)
    if logy:
        ax.set_yscale("log")
    if x.size and np.all(np.isfinite(x)) and np.all(x == np.round(x)):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # trials, repetitions
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(color="0.92", lw=0.6)
    if len(ys) > 1 or any(np.asarray(v).ndim == 2 for v in ys.values()):
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return fig


def sweep(field: str, rows: Sequence[Mapping[str, Any]]) -> Figure:
    """Mean max deviation and mean execution time of every condition against a swept config
    value (one marker per point; a point a condition never reached is left out of its time panel
    and marked with a cross on its deviation panel)."""
    fig = new_figure(9.0, 3.6)
    axes = fig.subplots(1, 2)
    labels = list(rows[0]["conditions"])
    x = np.array([float(r["value"]) for r in rows])
    for k, label in enumerate(labels):
        colour = REACH_COLOURS.get(label, EXTRA_COLOURS[k % len(EXTRA_COLOURS)])
        cells = [r["conditions"].get(label) for r in rows]
        dev = np.array([np.nan if c is None or c["max_deviation_m"] is None else 1e3 * c["max_deviation_m"] for c in cells])
        time = np.array([np.nan if c is None or c["execution_time_s"] is None else c["execution_time_s"] for c in cells])
        axes[0].plot(x, dev, "o-", color=colour, label=label)
        axes[1].plot(x, time, "o-", color=colour, label=label)
        missed = [c is not None and c["success"] is not None and c["success"] < 1 for c in cells]
        if any(missed):
            axes[0].plot(x[missed], dev[missed], "x", color=colour, markersize=9)
    axes[0].set(xlabel=field, ylabel="mean max deviation (mm)", title="straightness")
    axes[1].set(xlabel=field, ylabel="mean execution time (s)", title="speed (reached reaches)")
    axes[0].legend(fontsize=7, frameon=False)
    fig.supxlabel("× : some reaches of that condition never reached the target", fontsize=8)
    return fig


def optimiser_progress(stages: Mapping[str, tuple[Sequence[int], Sequence[float | None]]]) -> Figure:
    """An optimiser study per stage (docs/model.md §8): each trial's loss (a dot; a failed trial,
    loss None, a cross on the panel's floor) and the best loss so far (a step line), on a log axis.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per stage; the line ``gid`` ``"<stage>:best"`` holds the running minimum.
    """
    if not stages:
        raise ValueError("optimiser_progress: no stages to plot")
    fig = new_figure(4.2 * len(stages) + 0.4, 3.6)
    axes = fig.subplots(1, len(stages), squeeze=False)[0]
    failed_any = False
    for ax, (stage, (trials, losses)) in zip(axes, stages.items()):
        t = np.asarray(trials, dtype=np.float64)
        loss = np.array([np.nan if v is None else float(v) for v in losses])
        ok = np.isfinite(loss)
        ax.plot(t[ok], loss[ok], "o", color="tab:blue", ms=3.5, alpha=0.7, gid=f"{stage}:trials")
        best = np.fmin.accumulate(np.where(ok, loss, np.inf)) if loss.size else loss
        best = np.where(np.isfinite(best), best, np.nan)
        ax.step(t, best, where="post", color="tab:red", lw=1.5, gid=f"{stage}:best")
        if (~ok).any() and ok.any():
            ax.plot(t[~ok], np.full((~ok).sum(), np.nanmin(loss)), "x", color="0.4", ms=5)
            failed_any = True
        if ok.any() and np.nanmin(loss[ok]) > 0:
            ax.set_yscale("log")
        ax.set_title(f"{stage} ({len(t)} trials)", fontsize=9)
        ax.set_xlabel("trial")
        ax.grid(color="0.92", lw=0.6)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0].set_ylabel("objective (loss, dimensionless)")
    handles = [Line2D([], [], marker="o", ls="", color="tab:blue", ms=4, label="a trial's loss"),
               Line2D([], [], color="tab:red", lw=1.5, label="best so far")]
    if failed_any:
        handles.append(Line2D([], [], marker="x", ls="", color="0.4", label="failed trial (no loss)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle("Optimiser progress per stage")
    return fig


def learning_curves(curves: Mapping[str, np.ndarray], blocks: Sequence[Mapping[str, Any]], *,
                    title: str | None = None, ylabel: str = "max deviation (mm)") -> Figure:
    """Deviation reach by reach across an adaptation experiment's blocks, one curve per condition
    (`curves`: ``{label: (R,) values}``, drawn as given), the perturbed blocks shaded and every
    block named above the axes (`blocks`: each ``name``, ``first``, ``last`` reach index)."""
    fig = new_figure(9.0, 4.2)
    ax = fig.add_subplot()
    for b in blocks:
        if b["name"] in ("perturbation", "reexposure"):
            ax.axvspan(b["first"] - 0.5, b["last"] + 0.5, color="0.9", zorder=0)
        ax.text((b["first"] + b["last"]) / 2, 1.01, b["name"], transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=8)
    palette = {**REACH_COLOURS, "ideal adaptive": REACH_COLOURS["ideal model"]}
    extra = iter(("tab:blue", "tab:orange", "tab:purple", *EXTRA_COLOURS))
    for label, y in curves.items():
        colour = palette.get(label) or next(extra)
        ax.plot(np.arange(len(y)), y, marker=".", markersize=3, linewidth=1.0, color=colour, label=label)
    ax.set_xlabel("reach")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8, frameon=False, ncol=3)
    if title:
        ax.set_title(title, pad=18)
    return fig
