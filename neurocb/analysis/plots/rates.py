"""Our firing rates beside the paper's model and the biology it cites (docs/model.md §10): as
printed rows and as one figure."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from ..reference import reference_for
from .style import BIOLOGY_COLOUR, PAPER_STYLE, new_figure, pop_colour, reference_handles, reference_lines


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
    fig = new_figure(6.4, 0.45 * len(pops) + 1.3)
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
            ax.plot([value.paper_hz] * 2, [y - 0.35, y + 0.35], **PAPER_STYLE)
            lo, hi = value.biology_hz
            if hi > lo:
                ax.fill_betweenx([y - 0.3, y + 0.3], max(lo, floor), hi, color=BIOLOGY_COLOUR, alpha=0.15, lw=0)
            else:
                ax.plot([lo] * 2, [y - 0.3, y + 0.3], color=BIOLOGY_COLOUR, lw=1.5, ls=":")
    ax.set_xscale("log")
    ax.set_xlim(floor, 1000.0)
    ax.set_yticks(range(len(pops)), list(reversed(pops)))
    ax.set_xlabel("firing rate (Hz)")
    ax.grid(axis="x", color="0.92", lw=0.6)
    kinds = {"band" if v.biology_hz[1] > v.biology_hz[0] else "tick"
             for p in pops for v in (reference_for(p).values if reference_for(p) else ())}
    fig.legend(handles=[Patch(color="0.5", alpha=0.6, label="ours, population mean"),
                        Line2D([], [], marker="o", ls="", color="0.3", label="ours, busiest neuron"),
                        *reference_handles(kinds)],
               fontsize=7, loc="outside lower center", ncol=3, frameon=False)
    if title:
        ax.set_title(title)
    return fig


def rates_over_training(
    x: Any,
    rates: Mapping[str, Any],
    xlabel: str,
    *,
    test: Mapping[str, float] | None = None,
    title: str | None = None,
) -> Figure:
    """Population mean rates over training (e.g. per repetition), one panel per population, with
    the paper's model value (dashed), the biology it cites (band or dotted line) and, as a
    horizontal line, the rate during the test.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per population; its line ``gid`` ``"<pop>"`` holds ``(x, rates[pop])``, the test's
        ``"<pop>:test"``.
    """
    pops = list(rates)
    fig = new_figure(6.4, 1.9 * len(pops) + 0.9)
    axes = fig.subplots(len(pops), 1, sharex=True, squeeze=False)[:, 0]
    x = np.asarray(x, dtype=np.float64)
    drawn: set[str] = set()
    for ax, pop in zip(axes, pops):
        colour = pop_colour(pop)
        ax.plot(x, np.asarray(rates[pop], float), "o-", color=colour, ms=4, gid=pop)
        if test and pop in test:
            ax.axhline(test[pop], color=colour, lw=1.0, ls="-.", gid=f"{pop}:test")
        ref = reference_for(pop)
        drawn.update(reference_lines(ax, value, band_alpha=0.12) for value in (ref.values if ref else ()))
        ax.set_ylabel(f"{pop} mean rate (Hz)", fontsize=9)
        ax.set_ylim(bottom=0)
        ax.grid(color="0.92", lw=0.6)
    axes[-1].set_xlabel(xlabel)
    axes[-1].xaxis.set_major_locator(MaxNLocator(integer=True))
    handles = [Line2D([], [], marker="o", color="0.3", ms=4, label="ours, each training repetition")]
    if test:
        handles.append(Line2D([], [], color="0.3", ls="-.", label="ours, during the DM + CB test"))
    fig.legend(handles=handles + reference_handles(drawn), loc="outside lower center", ncol=3,
               fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    return fig
