"""The paper's firing rates after optimisation, and the biological values it cites (docs/model.md §10).

One small table so that every figure and report compares against the same numbers. Each
population has one or more :class:`RateReference` entries: a statistic of the paper's *model*
(e.g. "max 62 Hz" for MF) and the biological value the paper compares it with, with the paper's
citation key. Ranges given as mean ± sd are stored as ``(mean − sd, mean + sd)``, clipped at 0.

Sources (citation keys of the paper's bibliography): MF and GC, powell2015synaptic; PC,
squire2012fundamental; IO, mathews2012effects; DCN, lang2011control.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RateReference:
    """One reference value of a population's firing rate.

    Attributes
    ----------
    stat
        Which statistic of ours it compares with: ``"max"`` (largest per-neuron rate),
        ``"mean_active"`` (mean over active neurons), ``"mean"`` (population mean),
        ``"simple"`` / ``"complex"`` (PC simple / complex spikes), ``"upper"`` (an upper bound
        on the population's rate).
    label
        Short human label, e.g. ``"max"``.
    paper_hz
        The paper's model value, Hz.
    biology
        The biological value the paper cites, as written (e.g. ``"60 ± 35 Hz"``).
    biology_hz
        That value as a ``(low, high)`` range in Hz; ``low == high`` for a single value.
    source
        Citation key of the biological value.
    """

    stat: str
    label: str
    paper_hz: float
    biology: str
    biology_hz: tuple[float, float]
    source: str


@dataclass(frozen=True)
class PopulationReference:
    """The paper's and biology's rates for one population, worded as in docs/model.md §10."""

    pop: str
    paper: str
    biology: str
    values: tuple[RateReference, ...]


def _pm(mean: float, sd: float) -> tuple[float, float]:
    return (max(0.0, mean - sd), mean + sd)


#: docs/model.md §10, "Firing rates after optimisation" (the paper's model and the biology it cites).
PAPER_RATES: dict[str, PopulationReference] = {
    "MF": PopulationReference(
        "MF", "max 62 Hz; mean of active 40 Hz", "60 ± 35 Hz; 20 ± 21 Hz",
        (RateReference("max", "max", 62.0, "60 ± 35 Hz", _pm(60, 35), "powell2015synaptic"),
         RateReference("mean_active", "mean of active", 40.0, "20 ± 21 Hz", _pm(20, 21),
                       "powell2015synaptic")),
    ),
    "GC": PopulationReference(
        "GC", "6 ± 3 active per input; max 86 Hz", "106 ± 65 Hz",
        (RateReference("max", "max", 86.0, "106 ± 65 Hz", _pm(106, 65), "powell2015synaptic"),),
    ),
    "PC": PopulationReference(
        "PC", "simple spikes 70 Hz; complex 160 Hz", "≈ 50 Hz; up to 400 Hz",
        (RateReference("simple", "simple spikes", 70.0, "≈ 50 Hz", (50.0, 50.0),
                       "squire2012fundamental"),
         RateReference("complex", "complex spikes", 160.0, "up to 400 Hz", (400.0, 400.0),
                       "squire2012fundamental")),
    ),
    "IO": PopulationReference(
        "IO", "< 3 Hz", "≈ 1 Hz",
        (RateReference("upper", "upper bound", 3.0, "≈ 1 Hz", (1.0, 1.0), "mathews2012effects"),),
    ),
    "DCN": PopulationReference(
        "DCN", "max 40 Hz", "30–50 Hz",
        (RateReference("max", "max", 40.0, "30–50 Hz", (30.0, 50.0), "lang2011control"),),
    ),
}

#: The paper's number of co-active granule cells per input (docs/model.md §10): 6 ± 3.
GC_ACTIVE_PER_INPUT = (6.0, 3.0)


def reference_for(pop: str) -> PopulationReference | None:
    """The reference entry of ``pop`` (case-insensitive), or ``None`` if the paper has none."""
    for name, ref in PAPER_RATES.items():
        if name.lower() == pop.lower():
            return ref
    return None
