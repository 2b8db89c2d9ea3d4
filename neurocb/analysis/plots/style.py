"""What every figure shares: one colour per population and per condition, the paper's and
biology's line styles, the figure factory (no pyplot state) and argument checks."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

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
EXTRA_COLOURS = ("tab:gray", "tab:cyan", "tab:pink", "black")

#: Drawing order of the reaching figures' paths: desired and lesioned paths under the others.
LAYER = {"desired": 2, "CB lesioned": 2.5}

#: The paper's colours for the reaching figures: desired path blue, DM alone black, DM + CB red.
REACH_COLOURS: dict[str, str] = {"desired": "tab:blue", "DM": "black", "DM+CB": "tab:red", "CB lesioned": "0.6",
                                 "ideal model": "tab:green"}

#: How the reaching figures name each path's label.
CONDITION_NAMES: dict[str, str] = {"desired": "desired path", "DM": "DM alone", "DM+CB": "DM + CB",
                                   "CB lesioned": "DM + CB, CB lesioned"}

PAPER_STYLE = {"color": "0.25", "linestyle": "--", "linewidth": 1.0}
BIOLOGY_COLOUR = "tab:green"


def reference_lines(ax, value, *, band_alpha: float = 0.1) -> str:
    """Draw one reference rate of a population (`analysis.reference`) across a time-series axes:
    the paper's model value as a dashed line, the biology it cites as a band (a range) or a
    dotted line (one value), with gids ``paper:<stat>`` and ``biology:<stat>``. Returns
    ``"band"`` or ``"tick"``, the kind the legend must explain (`reference_handles`)."""
    ax.axhline(value.paper_hz, gid=f"paper:{value.stat}", **PAPER_STYLE)
    lo, hi = value.biology_hz
    if hi > lo:
        ax.axhspan(lo, hi, color=BIOLOGY_COLOUR, alpha=band_alpha, lw=0, gid=f"biology:{value.stat}", zorder=0)
        return "band"
    ax.axhline(lo, color=BIOLOGY_COLOUR, ls=":", lw=1.2, gid=f"biology:{value.stat}")
    return "tick"


def reference_handles(kinds, paper_label: str = "paper's model") -> list:
    """Legend entries for the paper's value and the kinds of biology drawn (`reference_lines`'s
    ``"band"`` and ``"tick"``)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], **PAPER_STYLE, label=paper_label)]
    if "band" in kinds:
        handles.append(Patch(color=BIOLOGY_COLOUR, alpha=0.3, label="biology cited (range)"))
    if "tick" in kinds:
        handles.append(Line2D([], [], color=BIOLOGY_COLOUR, lw=1.2, ls=":", label="biology cited (value)"))
    return handles


def pop_colour(pop: str, index: int = 0) -> str:
    """The colour of population ``pop`` (a fixed one for the paper's populations)."""
    return POP_COLOURS.get(pop, EXTRA_COLOURS[index % len(EXTRA_COLOURS)])


def new_figure(width_in: float, height_in: float, dpi: float = 120) -> Figure:
    """A constrained-layout Figure outside pyplot (nothing global is kept between calls)."""
    return Figure(figsize=(width_in, height_in), dpi=dpi, layout="constrained")


def time_range(t0: float | None, t1: float | None, times: Sequence[np.ndarray]) -> tuple[float, float]:
    """``(t0, t1)`` where given, else 0 (or the first sample, if earlier) to the last sample."""
    nonempty = [np.asarray(t) for t in times if np.size(t)]
    lo = t0 if t0 is not None else (min(0.0, min(float(t.min()) for t in nonempty)) if nonempty else 0.0)
    hi = t1 if t1 is not None else (max(float(t.max()) for t in nonempty) if nonempty else lo + 1.0)
    if hi <= lo:
        hi = lo + 1e-3
    return float(lo), float(hi)


def as_xy(a: Any, what: str) -> np.ndarray:
    """``a`` as one ``(2,)`` point or ``(N, 2)`` positions in m; a clear error naming ``what`` otherwise."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 1 and arr.size == 2:
        return arr
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{what} must be (N, 2) positions in m, got shape {arr.shape}")
    return arr
