"""Neural activity over time: spike rasters, population rates against the paper's values, the
Izhikevich phase plane (docs/model.md §2, §10)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator
from matplotlib.transforms import blended_transform_factory

from ..reference import reference_for
from .style import new_figure, pop_colour, reference_handles, reference_lines, time_range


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
    lo, hi = time_range(t0, t1, [t for t, _ in data.values()])
    counts: dict[str, int] = {}
    for pop in order:
        t, n = data[pop]
        keep = (t >= lo) & (t <= hi)
        data[pop] = (t[keep], n[keep])
        default_n = int(n.max()) + 1 if n.size else 1
        counts[pop] = int(sizes.get(pop, default_n))

    ratios = [1.0 + math.log10(max(counts[p], 1)) for p in order]
    height = 0.42 * sum(ratios) + 1.0
    fig = new_figure(width_in, height)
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
    references: Mapping[str, str] | None = None,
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
    references
        ``{panel: population}`` whose paper values a panel gets (e.g. ``{"PC x+": "PC"}``);
        default each panel's own name.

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
    lo, hi = time_range(t0, t1, list(series_t.values()))
    fig = new_figure(width_in, 1.0 + 1.45 * len(order))
    axes = fig.subplots(len(order), 1, sharex=True, squeeze=False)[:, 0]
    have_max = False
    drawn: set[str] = set()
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
        ref = reference_for((references or {}).get(pop, pop)) if reference else None
        labels = []
        if ref is not None:
            to_axes = blended_transform_factory(ax.transAxes, ax.transData)
            for value in ref.values:
                drawn.add(reference_lines(ax, value, band_alpha=0.08))
                ax.text(1.004, value.paper_hz, f"{value.paper_hz:g}", transform=to_axes,
                        ha="left", va="center", fontsize=7.5, color="0.25", clip_on=False)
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
    if smooth_s and raw:
        handles.append(Line2D([], [], color="0.3", lw=0.6, alpha=0.35, label="population mean per window"))
    if have_max:
        handles.append(Line2D([], [], color="0.3", lw=1.0, ls=":", label="busiest neuron"))
    if drawn:
        handles += reference_handles(drawn, "paper's model (docs/model.md §10)")
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4), fontsize=8,
               frameon=False)
    if title:
        fig.suptitle(title)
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
    marker: str | None = None,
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
    marker
        A marker at every sample (e.g. ``"."``), so that sampled states stand apart from the
        straight lines joining them.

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
    fig = new_figure(5.6, 4.4)
    ax = fig.subplots()
    n = v.shape[1]
    for i in range(n):
        vi, ui = _break_at_resets(v[:, i], u[:, i], reset_jump_mv)
        label = labels[i] if labels is not None else (f"neuron {i}" if n > 1 else None)
        ax.plot(vi, ui, lw=0.7 if marker else 0.9, color=f"C{i % 10}", label=label, gid=f"neuron:{i}",
                marker=marker, ms=3)
        ax.plot(v[0, i], u[0, i], "o", ms=5, color=f"C{i % 10}", label="start" if i == 0 else None)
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


def rasters_compared(
    columns: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]],
    sizes: Mapping[str, int],
    populations: Sequence[str],
    t1: float,
    *,
    assemblies: Mapping[str, Mapping[str, tuple[int, int]]] | None = None,
    title: str | None = None,
) -> Figure:
    """Rasters of the same populations side by side, one column per condition (e.g. with and
    without Golgi inhibition), over the same ``[0, t1]`` s.

    Returns
    -------
    matplotlib.figure.Figure
        ``len(populations)`` rows × ``len(columns)`` axes; each axes' single scatter holds the
        ``(time, id)`` pairs of that population in that condition; the y label states the
        population's mean rate in that condition.
    """
    if not columns or not populations:
        raise ValueError("rasters_compared: nothing to plot")
    assemblies = assemblies or {}
    ratios = [1.0 + math.log10(max(int(sizes[p]), 1)) for p in populations]
    fig = new_figure(4.6 * len(columns) + 1.2, 0.5 * sum(ratios) + 1.1)
    axes = fig.subplots(len(populations), len(columns), sharex=True, squeeze=False,
                        gridspec_kw={"height_ratios": ratios})
    for j, (name, spikes) in enumerate(columns.items()):
        for i, pop in enumerate(populations):
            ax, size = axes[i, j], int(sizes[pop])
            t, n = (np.asarray(a) for a in spikes.get(pop, (np.empty(0), np.empty(0, np.int64))))
            keep = (t >= 0) & (t <= t1)
            bar = float(np.clip(72.0 * 0.5 * ratios[i] / max(size, 1) * 0.9, 2.5, 6.0))
            ax.scatter(t[keep], n[keep], s=bar**2, marker="|", linewidths=0.8, c=pop_colour(pop, i))
            ax.set_ylim(-0.5, size - 0.5)
            ax.yaxis.set_major_locator(MaxNLocator(nbins=3, integer=True, min_n_ticks=2))
            ax.tick_params(labelsize=8)
            rate = keep.sum() / (size * t1) if size and t1 > 0 else 0.0
            ax.set_ylabel(f"{pop} ({size})\nneuron index\nmean {rate:.3g} Hz", fontsize=8)
            for k, (start, stop) in enumerate((assemblies.get(pop) or {}).values()):
                if k % 2 == 0:
                    ax.axhspan(start - 0.5, stop - 0.5, color="0.5", alpha=0.12, lw=0, zorder=0)
            if i == 0:
                ax.set_title(name, fontsize=10)
        axes[-1, j].set_xlim(0.0, t1)
        axes[-1, j].set_xlabel("time in the reach (s)")
    if title:
        fig.suptitle(title)
    return fig
