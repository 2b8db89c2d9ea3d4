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
