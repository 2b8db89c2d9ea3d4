"""Figures of what the cerebellum did: rasters, rates, trajectories (docs/model.md §10).

Every function here is pure: arrays in, a :class:`matplotlib.figure.Figure` out. Nothing reads
or writes files, and nothing touches ``pyplot`` or selects a backend: figures are built from
:class:`~matplotlib.figure.Figure` directly, so they are not registered with pyplot's global
state (no memory held between calls) and ``fig.savefig`` works headless with any backend.
:mod:`neurocb.analysis.report` reads run directories and writes the PNGs.

Units: time in s, rates in Hz, positions given in m and drawn in cm, membrane values in mV.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import blended_transform_factory

from .reference import PAPER_RATES, reference_for

#: One colour per population, shared by every figure.
POP_COLOURS: dict[str, str] = {
    "MF": "tab:blue",
    "GC": "tab:green",
    "GgC": "tab:olive",
    "PC": "tab:red",
    "BC": "tab:purple",
    "IO": "tab:orange",
    "DCN": "tab:brown",
}
_EXTRA_COLOURS = ("tab:gray", "tab:cyan", "tab:pink", "black")

#: Drawing order of the reaching figures' paths: desired and lesioned paths under the others.
_LAYER = {"desired": 2, "CB lesioned": 2.5}

#: The paper's colours for the reaching figures: desired path blue, DM alone black, DM + CB red.
REACH_COLOURS: dict[str, str] = {"desired": "tab:blue", "DM": "black", "DM+CB": "tab:red", "CB lesioned": "0.6",
                                 "ideal model": "tab:green"}

_PAPER_STYLE = {"color": "0.25", "linestyle": "--", "linewidth": 1.0}
_BIOLOGY_COLOUR = "tab:green"


def pop_colour(pop: str, index: int = 0) -> str:
    """The colour of population ``pop`` (a fixed one for the paper's populations)."""
    return POP_COLOURS.get(pop, _EXTRA_COLOURS[index % len(_EXTRA_COLOURS)])


def _new_figure(width_in: float, height_in: float, dpi: float = 120) -> Figure:
    return Figure(figsize=(width_in, height_in), dpi=dpi, layout="constrained")


def _time_range(t0: float | None, t1: float | None, times: Sequence[np.ndarray]) -> tuple[float, float]:
    nonempty = [np.asarray(t) for t in times if np.size(t)]
    lo = t0 if t0 is not None else (min(0.0, min(float(t.min()) for t in nonempty)) if nonempty else 0.0)
    hi = t1 if t1 is not None else (max(float(t.max()) for t in nonempty) if nonempty else lo + 1.0)
    if hi <= lo:
        hi = lo + 1e-3
    return float(lo), float(hi)


# --------------------------------------------------------------------------------------- raster
def raster(
    spikes: Mapping[str, tuple[np.ndarray, np.ndarray]],
    sizes: Mapping[str, int],
    t0: float | None = None,
    t1: float | None = None,
    *,
    assemblies: Mapping[str, Mapping[str, tuple[int, int]]] | None = None,
    populations: Sequence[str] | None = None,
    title: str | None = None,
    width_in: float = 10.0,
) -> Figure:
    """Stacked spike rasters, one panel per population.

    Parameters
    ----------
    spikes
        ``{pop: (times_s, neuron_ids)}``.
    sizes
        ``{pop: N}``: neurons per population; sets each panel's y range. A population missing
        here gets ``max(neuron_ids) + 1``.
    t0, t1
        Time window in s; spikes outside it are not drawn. Default: 0 (or the first spike, if
        earlier) to the last spike.
    assemblies
        ``{pop: {name: (start, stop)}}`` neuron index ranges (``stop`` exclusive); drawn as
        alternately shaded bands labelled on the right.
    populations
        Which populations, top to bottom; default the order of ``sizes`` then of ``spikes``.
    title
        Figure title; default "Spike raster, t0–t1 s".
    width_in
        Figure width in inches.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per population, sharing x. Each panel's spikes are its single
        :class:`~matplotlib.collections.PathCollection`, whose offsets are the ``(time, id)``
        pairs drawn. Panel heights grow as ``1 + log10(N)``, so a 1500-neuron GC panel is about
        twice as tall as a 12-neuron PC panel.

    Notes
    -----
    Drawn with one ``scatter`` per population (a single marker path, no per-point styling), so
    10⁶ spikes render in about 0.3 s with Agg.
    """
    assemblies = assemblies or {}
    order = list(populations) if populations is not None else list(
        dict.fromkeys([*sizes.keys(), *spikes.keys()])
    )
    if not order:
        raise ValueError("raster: no populations to plot")
    data: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for pop in order:
        t, n = spikes.get(pop, (np.empty(0), np.empty(0, np.int64)))
        t = np.asarray(t, dtype=np.float64).ravel()
        n = np.asarray(n).ravel()
        if t.shape != n.shape:
            raise ValueError(f"raster: {pop} has {t.size} times but {n.size} neuron ids")
        data[pop] = (t, n)
    lo, hi = _time_range(t0, t1, [t for t, _ in data.values()])
    counts: dict[str, int] = {}
    for pop in order:
        t, n = data[pop]
        keep = (t >= lo) & (t <= hi)
        data[pop] = (t[keep], n[keep])
        default_n = int(n.max()) + 1 if n.size else 1
        counts[pop] = int(sizes.get(pop, default_n))

    ratios = [1.0 + math.log10(max(counts[p], 1)) for p in order]
    height = 0.42 * sum(ratios) + 1.0
    fig = _new_figure(width_in, height)
    axes = fig.subplots(len(order), 1, sharex=True, squeeze=False,
                        gridspec_kw={"height_ratios": ratios})[:, 0]
    span = hi - lo
    for k, (ax, pop) in enumerate(zip(axes, order)):
        t, n = data[pop]
        size = counts[pop]
        panel_pts = 72.0 * 0.42 * ratios[k]
        row_pts = panel_pts / max(size, 1)
        bar = float(np.clip(row_pts * 0.9, 2.5, 6.0))
        ax.scatter(t, n, s=bar**2, marker="|", linewidths=0.8 if size > 200 else 0.9,
                   c=pop_colour(pop, k), rasterized=False)
        ax.set_ylim(-0.5, size - 0.5)
        ax.yaxis.set_major_locator(MaxNLocator(nbins=3, integer=True, min_n_ticks=2))
        rate = t.size / (size * span) if size and span > 0 else 0.0
        ax.set_ylabel(f"{pop}\n{size} neurons\nmean {rate:.3g} Hz", rotation=0, ha="right",
                      va="center", fontsize=9)
        ax.tick_params(axis="y", labelsize=8)
        ranges = assemblies.get(pop) or {}
        if ranges:
            to_axes = blended_transform_factory(ax.transAxes, ax.transData)
            for j, (name, (start, stop)) in enumerate(ranges.items()):
                if j % 2 == 0:
                    ax.axhspan(start - 0.5, stop - 0.5, color="0.5", alpha=0.12, lw=0, zorder=0)
                ax.text(1.005, (start + stop - 1) / 2, str(name), transform=to_axes,
                        ha="left", va="center", fontsize=8, color="0.2", clip_on=False)
    axes[-1].set_xlim(lo, hi)
    axes[-1].set_xlabel("time (s)")
    fig.supylabel("neuron index", fontsize=9)
    fig.suptitle(title if title is not None else f"Spike raster, {lo:g}–{hi:g} s")
    return fig


# ----------------------------------------------------------------------------- population rates
def moving_average(values: np.ndarray, width: int) -> np.ndarray:
    """Centred moving average over ``width`` samples along axis 0, NaN-aware.

    Near the ends the average is over the samples that exist (no zero padding), so a constant
    stays constant.
    """
    values = np.asarray(values, dtype=np.float64)
    if width <= 1 or values.shape[0] < 2:
        return values.copy()
    finite = np.isfinite(values)
    pad = [(1, 0)] + [(0, 0)] * (values.ndim - 1)
    csum = np.cumsum(np.pad(np.where(finite, values, 0.0), pad), axis=0)
    ccount = np.cumsum(np.pad(finite.astype(np.float64), pad), axis=0)
    n = values.shape[0]
    lo = np.clip(np.arange(n) - width // 2, 0, n)
    hi = np.clip(np.arange(n) - width // 2 + width, 0, n)
    num = csum[hi] - csum[lo]
    den = ccount[hi] - ccount[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, np.nan)


def _smooth(values: np.ndarray, times: np.ndarray, window_s: float) -> np.ndarray:
    """:func:`moving_average` over ``window_s`` seconds of samples spaced like ``times``."""
    if values.size < 2:
        return values.copy()
    dt = float(np.median(np.diff(times)))
    width = max(1, int(round(window_s / dt))) if dt > 0 else 1
    return moving_average(values, width)


def population_rates(
    times_s: np.ndarray | Mapping[str, np.ndarray],
    rates: Mapping[str, np.ndarray],
    *,
    max_rates: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    reference: bool = True,
    smooth_s: float | None = None,
    raw: bool = True,
    populations: Sequence[str] | None = None,
    t0: float | None = None,
    t1: float | None = None,
    title: str | None = "Population firing rates",
    width_in: float = 10.0,
) -> Figure:
    """Mean firing rate over time, one panel per population, against the paper's values.

    Parameters
    ----------
    times_s
        Window times in s: one array for all populations, or ``{pop: array}``.
    rates
        ``{pop: mean rate (Hz) per window}``, e.g. ``mean_hz`` of ``/snn/<pop>/rate``.
    max_rates
        Optional ``{pop: (times_s, rate_hz)}``: the largest single-neuron rate over time
        (e.g. each neuron's rate averaged over ``smooth_s``, then the maximum over neurons). The paper's "max" values (docs/model.md §10) are per-neuron maxima, so they compare with
        this line, not with the population mean.
    reference
        Draw the paper's values (docs/model.md §10; :data:`~neurocb.analysis.reference.PAPER_RATES`): the paper's
        model as dashed lines, the biology it cites as a shaded band (a range) or dotted line.
    smooth_s
        If given, draw the mean rate faintly as given and, bold on top, its centred moving
        average over ``smooth_s`` seconds.
    raw
        With ``smooth_s``, whether the unsmoothed line is visible (it is always the panel's
        first line, hidden when ``raw`` is false, so long runs stay legible).
    populations
        Which populations, top to bottom; default the order of ``rates``.
    t0, t1
        x range in s; default the data's.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per population, sharing x. In each, the first line is the mean rate exactly as
        given (``times_s``, ``rates[pop]``); reference lines carry ``gid`` ``"paper:<stat>"``
        and ``"biology:<stat>"``.
    """
    order = list(populations) if populations is not None else list(rates)
    if not order:
        raise ValueError("population_rates: no populations to plot")

    def times_of(pop: str) -> np.ndarray:
        t = times_s[pop] if isinstance(times_s, Mapping) else times_s
        return np.asarray(t, dtype=np.float64).ravel()

    series_t = {p: times_of(p) for p in order}
    series_r = {p: np.asarray(rates[p], dtype=np.float64).ravel() for p in order}
    for p in order:
        if series_t[p].shape != series_r[p].shape:
            raise ValueError(f"population_rates: {p} has {series_t[p].size} times, "
                             f"{series_r[p].size} rates")
    lo, hi = _time_range(t0, t1, list(series_t.values()))
    fig = _new_figure(width_in, 1.0 + 1.45 * len(order))
    axes = fig.subplots(len(order), 1, sharex=True, squeeze=False)[:, 0]
    have_max = False
    have_bio = False
    have_paper = False
    for k, (ax, pop) in enumerate(zip(axes, order)):
        colour = pop_colour(pop, k)
        t, r = series_t[pop], series_r[pop]
        if smooth_s:
            ax.plot(t, r, color=colour, lw=0.6, alpha=0.35, visible=raw, gid=f"mean:{pop}")
            ax.plot(t, _smooth(r, t, smooth_s), color=colour, lw=1.6, gid=f"smooth:{pop}")
        else:
            ax.plot(t, r, color=colour, lw=1.2, gid=f"mean:{pop}")
        if max_rates and pop in max_rates:
            mt, mr = (np.asarray(a, dtype=np.float64) for a in max_rates[pop])
            ax.plot(mt, mr, color=colour, lw=1.0, ls=":", gid=f"max:{pop}")
            have_max = True
        ref = reference_for(pop) if reference else None
        labels = []
        if ref is not None:
            to_axes = blended_transform_factory(ax.transAxes, ax.transData)
            for value in ref.values:
                ax.axhline(value.paper_hz, gid=f"paper:{value.stat}", **_PAPER_STYLE)
                ax.text(1.004, value.paper_hz, f"{value.paper_hz:g}", transform=to_axes,
                        ha="left", va="center", fontsize=7.5, color="0.25", clip_on=False)
                have_paper = True
                blo, bhi = value.biology_hz
                if bhi > blo:
                    ax.axhspan(blo, bhi, color=_BIOLOGY_COLOUR, alpha=0.08, lw=0,
                               gid=f"biology:{value.stat}", zorder=0)
                else:
                    ax.axhline(blo, color=_BIOLOGY_COLOUR, ls=":", lw=1.2,
                               gid=f"biology:{value.stat}")
                have_bio = True
                labels.append(f"{value.label} {value.paper_hz:g} Hz (biology {value.biology})")
        ax.set_ylabel(f"{pop}\n(Hz)", rotation=0, ha="right", va="center", fontsize=9)
        ax.relim(visible_only=True)  # a hidden raw line must not set the y range
        ax.autoscale_view()
        top = ax.get_ylim()[1]
        ax.set_ylim(0, 1.1 * top if top > 0 else 1.0)
        ax.yaxis.set_major_locator(MaxNLocator(nbins=4, min_n_ticks=2))
        ax.tick_params(labelsize=8)
        if labels:
            ax.set_title("paper: " + "; ".join(labels), loc="right", fontsize=7.5, color="0.25",
                         pad=2)
        ax.grid(axis="y", color="0.9", lw=0.6)
    axes[-1].set_xlim(lo, hi)
    axes[-1].set_xlabel("time (s)")
    handles = [Line2D([], [], color="0.3", lw=1.6,
                      label="population mean" + (f" ({smooth_s * 1e3:g} ms average)" if smooth_s else ""))]
    if have_max:
        handles.append(Line2D([], [], color="0.3", lw=1.0, ls=":", label="busiest neuron"))
    if have_paper:
        handles.append(Line2D([], [], label="paper's model (docs/model.md §10)", **_PAPER_STYLE))
    if have_bio:
        handles.append(Patch(color=_BIOLOGY_COLOUR, alpha=0.25, label="biology cited"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8,
               frameon=False)
    if title:
        fig.suptitle(title)
    return fig


# ------------------------------------------------------------------------------ rate table
class RateRow(NamedTuple):
    """One row of :func:`rate_table_vs_paper`: strings ready to print."""

    population: str
    ours: str
    paper: str
    biology: str


def rate_table_vs_paper(measured: Mapping[str, Mapping[str, Any]]) -> list[RateRow]:
    """Our measured rates next to the paper's model and the biology it cites (docs/model.md §10).

    Parameters
    ----------
    measured
        ``{pop: {"mean_hz": ..., "max_hz": ..., optional "active_frac": ...}}`` (as in a
        simulate run's ``metrics.json``). With ``active_frac`` below 1, the share of active
        neurons and their mean rate are shown too (the paper's MF "mean of active").

    Returns
    -------
    list of RateRow
        ``(population, ours, paper, biology)`` in the order of ``measured``; ``"–"`` where the
        paper gives nothing for that population.
    """
    rows = []
    for pop, m in measured.items():
        mean, peak, frac = m.get("mean_hz"), m.get("max_hz"), m.get("active_frac")
        parts = []
        if mean is not None and peak is not None:
            parts.append(f"mean {float(mean):.3g} / max {float(peak):.3g} Hz")
        elif mean is not None:
            parts.append(f"mean {float(mean):.3g} Hz")
        elif peak is not None:
            parts.append(f"max {float(peak):.3g} Hz")
        if frac is not None and float(frac) < 1.0:
            active = f"{100 * float(frac):.0f} % active"
            if frac and mean is not None:
                active += f" at {float(mean) / float(frac):.3g} Hz"
            parts.append(active)
        ref = reference_for(pop)
        rows.append(RateRow(pop, "; ".join(parts) or "–",
                            ref.paper if ref else "–", ref.biology if ref else "–"))
    return rows


def rates_vs_paper(measured: Mapping[str, Mapping[str, Any]], *, title: str | None = None) -> Figure:
    """Each population's mean and busiest-neuron rate beside the paper's values (docs/model.md §10).

    Parameters
    ----------
    measured
        ``{pop: {"mean_hz": ..., "max_hz": ...}}``, e.g. a radial run's ``rates`` in metrics.json.

    Returns
    -------
    matplotlib.figure.Figure
        One axes, populations top to bottom on a log rate axis: a bar for the mean (``gid``
        ``"<pop>:mean"``), a dot for the busiest neuron (``"<pop>:max"``), the paper's model values
        as dashed ticks and the biology it cites as a green band or tick.
    """
    pops = list(measured)
    fig = _new_figure(6.4, 0.45 * len(pops) + 1.3)
    ax = fig.subplots()
    floor = 0.05
    for k, pop in enumerate(pops):
        y = len(pops) - 1 - k
        mean = max(float(measured[pop].get("mean_hz", 0.0)), floor)
        peak = max(float(measured[pop].get("max_hz", 0.0)), floor)
        colour = pop_colour(pop)
        ax.barh(y, mean - floor, left=floor, height=0.5, color=colour, alpha=0.6, gid=f"{pop}:mean")
        ax.plot([peak], [y], "o", color=colour, ms=6, gid=f"{pop}:max")
        ref = reference_for(pop)
        for value in ref.values if ref else ():
            ax.plot([value.paper_hz] * 2, [y - 0.35, y + 0.35], **_PAPER_STYLE)
            lo, hi = value.biology_hz
            if hi > lo:
                ax.fill_betweenx([y - 0.3, y + 0.3], max(lo, floor), hi, color=_BIOLOGY_COLOUR, alpha=0.15, lw=0)
            else:
                ax.plot([lo] * 2, [y - 0.3, y + 0.3], color=_BIOLOGY_COLOUR, lw=1.5, ls=":")
    ax.set_xscale("log")
    ax.set_xlim(floor, 1000.0)
    ax.set_yticks(range(len(pops)), list(reversed(pops)))
    ax.set_xlabel("firing rate (Hz)")
    ax.grid(axis="x", color="0.92", lw=0.6)
    ax.legend(handles=[Patch(color="0.5", alpha=0.6, label="ours, population mean"),
                       Line2D([], [], marker="o", ls="", color="0.3", label="ours, busiest neuron"),
                       Line2D([], [], **_PAPER_STYLE, label="paper's model"),
                       Patch(color=_BIOLOGY_COLOUR, alpha=0.3, label="biology cited")],
              fontsize=7, loc="lower right")
    if title:
        ax.set_title(title)
    return fig


# ------------------------------------------------------------------------------ reaching
def _xy(a: Any, what: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 1 and arr.size == 2:
        return arr
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{what} must be (N, 2) positions in m, got shape {arr.shape}")
    return arr


def _draw_star(ax, centre, targets, trajectories, colours, adjustable="datalim") -> list[Any]:
    centre = _xy(centre, "centre")
    targets = _xy(targets, "targets").reshape(-1, 2)
    rel = (targets - centre) * 100.0
    handles: dict[str, Any] = {}
    if "desired" not in trajectories:
        for k, (x, y) in enumerate(rel):
            (line,) = ax.plot([0.0, x], [0.0, y], color=colours.get("desired", "tab:blue"),
                              lw=1.2, gid=f"desired:{k}", zorder=2)
            handles.setdefault("desired", line)
    for j, (label, paths) in enumerate(trajectories.items()):
        colour = colours.get(label, _EXTRA_COLOURS[j % len(_EXTRA_COLOURS)])
        for k, path in enumerate(paths):
            cm = (_xy(path, f"trajectory {label}[{k}]") - centre) * 100.0
            (line,) = ax.plot(cm[:, 0], cm[:, 1], color=colour, lw=1.0,
                              alpha=0.85, gid=f"{label}:{k}", zorder=_LAYER.get(label, 3))
            handles.setdefault(label, line)
    ax.plot(rel[:, 0], rel[:, 1], "o", mfc="none", mec="0.3", ms=8, zorder=4, gid="targets")
    ax.plot([0.0], [0.0], "+", color="0.1", ms=9, mew=1.5, zorder=4, gid="centre")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set_xlabel("x − x₀ (cm)")
    ax.set_ylabel("y − y₀ (cm)")
    ax.grid(color="0.92", lw=0.6)
    legend = {"desired": "desired path", "DM": "DM alone", "DM+CB": "DM + CB", "CB lesioned": "DM + CB, CB lesioned"}
    return [Line2D([], [], color=h.get_color(), lw=1.4, label=legend.get(k, k))
            for k, h in handles.items()]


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
    fig = _new_figure(5.6, 5.4)
    ax = fig.subplots()
    handles = _draw_star(ax, centre, targets, trajectories, colours)
    ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9)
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
    fig = _new_figure(4.0 * len(stages) + 0.6, 5.6)
    axes = fig.subplots(1, len(stages), sharex=True, sharey=True, squeeze=False)[0]
    handles: dict[str, Any] = {}
    for ax, (name, trajectories) in zip(axes, stages.items()):
        for h in _draw_star(ax, centre, targets, trajectories, colours, adjustable="box"):
            handles.setdefault(h.get_label(), h)
        ax.set_title(name, fontsize=10)
    for ax in axes[1:]:
        ax.set_ylabel("")
    fig.legend(handles=list(handles.values()), loc="outside lower center", ncol=len(handles),
               fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    return fig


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
    fig = _new_figure(6.4, 3.8)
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


def _break_at_resets(v: np.ndarray, u: np.ndarray, jump_mv: float) -> tuple[np.ndarray, np.ndarray]:
    """Insert NaN between samples where v falls by more than ``jump_mv`` (a spike reset)."""
    cut = np.flatnonzero(np.diff(v) < -jump_mv) + 1
    return np.insert(v, cut, np.nan), np.insert(u, cut, np.nan)


def phase_portrait(
    v: np.ndarray,
    u: np.ndarray,
    *,
    labels: Sequence[str] | None = None,
    b: float | None = None,
    current: float = 0.0,
    title: str | None = "PC phase portrait",
    reset_jump_mv: float = 40.0,
) -> Figure:
    """Izhikevich phase plane ``(v, u)`` (docs/model.md §2), e.g. of Purkinje cells.

    Parameters
    ----------
    v, u
        ``(T,)`` or ``(T, n)`` membrane potential (mV) and recovery variable of n neurons.
    labels
        A legend label per neuron.
    b
        If given, draw the nullclines for input ``current``: v' = 0 at
        ``u = 0.04 v² + 5 v + 140 + I`` and u' = 0 at ``u = b v``.
    reset_jump_mv
        Lines are broken (a NaN inserted) where v falls by more than this between samples,
        i.e. at a spike's reset, so resets are not drawn as chords across the plane.

    Returns
    -------
    matplotlib.figure.Figure
        One axes; trajectory line ``i`` (``gid`` ``"neuron:<i>"``) holds neuron ``i``'s
        ``(v, u)`` with NaNs at resets.
    """
    v = np.asarray(v, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    if v.shape != u.shape:
        raise ValueError(f"phase_portrait: v {v.shape} and u {u.shape} differ")
    if v.ndim == 1:
        v, u = v[:, None], u[:, None]
    fig = _new_figure(5.6, 4.4)
    ax = fig.subplots()
    n = v.shape[1]
    for i in range(n):
        vi, ui = _break_at_resets(v[:, i], u[:, i], reset_jump_mv)
        label = labels[i] if labels is not None else (f"neuron {i}" if n > 1 else None)
        ax.plot(vi, ui, lw=0.9, color=f"C{i % 10}", label=label, gid=f"neuron:{i}")
        ax.plot(v[0, i], u[0, i], "o", ms=4, color=f"C{i % 10}")
    if b is not None:
        finite = np.isfinite(v)
        vmin = float(v[finite].min()) if finite.any() else -80.0
        vmax = float(v[finite].max()) if finite.any() else 30.0
        grid = np.linspace(vmin, vmax, 200)
        ylo, yhi = ax.get_ylim()
        ax.plot(grid, 0.04 * grid**2 + 5 * grid + 140 + current, color="0.4", ls="--", lw=1.0,
                label="v-nullcline", gid="nullcline:v")
        ax.plot(grid, b * grid, color="0.4", ls=":", lw=1.2, label="u-nullcline", gid="nullcline:u")
        pad = 0.1 * (yhi - ylo)
        ax.set_ylim(ylo - pad, yhi + pad)
    ax.set_xlabel("membrane potential v (mV)")
    ax.set_ylabel("recovery variable u (mV)")
    ax.grid(color="0.92", lw=0.6)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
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
    xy = _xy(xy_m, "xy_m").reshape(-1, 2)
    if t.size != xy.shape[0]:
        raise ValueError(f"trajectory: {t.size} times for {xy.shape[0]} positions")
    fig = _new_figure(10.0, 4.4)
    ax_path, ax_time = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.4]})
    cm = xy * 100.0
    ax_path.plot(cm[:, 0], cm[:, 1], color="tab:red", lw=1.2, gid="path", label="path")
    if cm.size:
        ax_path.plot(cm[0, 0], cm[0, 1], "o", color="tab:red", ms=5, label="start")
    have_targets = targets_m is not None and target_times_s is not None and np.size(targets_m)
    if have_targets:
        tt = np.asarray(target_times_s, dtype=np.float64).ravel()
        tg = _xy(targets_m, "targets_m").reshape(-1, 2)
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


__all__ = [
    "PAPER_RATES",
    "POP_COLOURS",
    "REACH_COLOURS",
    "RateRow",
    "phase_portrait",
    "moving_average",
    "pop_colour",
    "population_rates",
    "radial_star",
    "radial_stars",
    "raster",
    "rate_table_vs_paper",
    "series",
    "trajectory",
]


def sweep(field: str, rows: Sequence[Mapping[str, Any]]) -> Figure:
    """Mean max deviation and mean execution time of every condition against a swept config
    value (one marker per point; a point a condition never reached is left out of its time panel
    and marked with a cross on its deviation panel)."""
    fig = _new_figure(9.0, 3.6)
    axes = fig.subplots(1, 2)
    labels = list(rows[0]["conditions"])
    x = np.array([float(r["value"]) for r in rows])
    for k, label in enumerate(labels):
        colour = REACH_COLOURS.get(label, _EXTRA_COLOURS[k % len(_EXTRA_COLOURS)])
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


def predictions(panels: Mapping[str, Mapping[str, np.ndarray]], cycle_s: float, tau: int) -> Figure:
    """What a forward model predicted against what the camera then sensed: one row per panel
    (e.g. a condition and direction), x and y components; the prediction made at cycle t is
    drawn at t + τ, where it is compared, so a good model's curve lies on the sensed one."""
    fig = _new_figure(9.0, 1.9 * max(len(panels), 1) + 0.4)
    axes = np.atleast_2d(fig.subplots(max(len(panels), 1), 2, sharex=True, squeeze=False))
    for row, (title, trace) in zip(axes, panels.items()):
        pred, sensed = np.asarray(trace["v_pred"], float), np.asarray(trace["v_sensed"], float)
        t = np.arange(len(sensed)) * cycle_s
        for j, (ax, name) in enumerate(zip(row, ("x", "y"))):
            ax.plot(t, sensed[:, j], color="black", lw=1.2, label="sensed v")
            ax.plot(t[tau:], pred[: len(t) - tau, j], color="tab:red", lw=1.2, label=f"ṽ made τ = {tau} cycles earlier")
            ax.set_ylabel(f"v{name} (s_ref)")
            ax.set_title(f"{title}: {name}", fontsize=9)
    axes[0, 0].legend(fontsize=7, frameon=False)
    for ax in axes[-1]:
        ax.set_xlabel("time in the reach (s)")
    return fig


def centroid_distances(panels: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]], tolerance_m: float) -> Figure:
    """The deformable test (docs/model.md §10): per condition, the centroid's distance to each
    target (mm) over the time since that target was set, one line per target, the success
    tolerance dashed."""
    fig = _new_figure(3.2 * len(panels), 3.0)
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
    for ax, (label, curves) in zip(axes, panels.items()):
        cmap = colormaps["viridis"]
        for k, (t, d) in enumerate(curves):
            ax.plot(t, 1e3 * np.asarray(d), color=cmap(k / max(1, len(curves) - 1)), lw=1.0, label=f"{k}")
        ax.axhline(1e3 * tolerance_m, **_PAPER_STYLE)
        ax.set_title(label)
        ax.set_xlabel("time since the target was set (s)")
    axes[0].set_ylabel("centroid distance to target (mm)")
    axes[-1].legend(title="target", fontsize="x-small", title_fontsize="x-small", ncol=2)
    return fig


def centroid_paths(rgb: np.ndarray, targets_px: np.ndarray, paths: Mapping[str, Sequence[np.ndarray]],
                   reachable_px: np.ndarray | None = None) -> Figure:
    """The deformable test over the camera's image (docs/model.md §10): the targets (numbered
    circles), each condition's centroid path as the camera saw it and, if given, the reachable
    set's points the targets were drawn from (grey dots), in the image's pixels."""
    fig = _new_figure(6.0, 4.6)
    ax = fig.subplots()
    ax.imshow(rgb)
    if reachable_px is not None and len(reachable_px):
        ax.plot(reachable_px[:, 0], reachable_px[:, 1], ".", color="white", ms=1.5, alpha=0.6,
                label="reachable (babbling)")
    for label, per_target in paths.items():
        colour = REACH_COLOURS.get(label, None)
        for k, px in enumerate(per_target):
            px = np.asarray(px)
            ax.plot(px[:, 0], px[:, 1], color=colour, lw=1.0, label=label if k == 0 else None)
    for k, (x, y) in enumerate(np.asarray(targets_px)):
        ax.plot(x, y, "o", mfc="none", mec="yellow", ms=8)
        ax.annotate(str(k), (x, y), xytext=(4, 4), textcoords="offset points", color="yellow", fontsize="small")
    shown = np.concatenate([np.asarray(targets_px), *(np.asarray(px) for per in paths.values() for px in per)])
    lo, hi = shown.min(axis=0) - 25, shown.max(axis=0) + 25
    ax.set_xlim(max(0, lo[0]), min(rgb.shape[1], hi[0]))
    ax.set_ylim(min(rgb.shape[0], hi[1]), max(0, lo[1]))
    ax.set_title("centroid paths over the camera image")
    ax.legend(fontsize="small", loc="lower right")
    ax.set_axis_off()
    return fig
