"""Figures and reports of run data (docs/architecture.md: ``analysis`` reads results, nothing imports it).

``plots`` holds pure figure functions (arrays in, matplotlib Figure out); ``rates`` is the one
computation of a run's firing rates (over the network time it recorded, as metrics.json's);
``report`` reads a run directory through :mod:`neurocb.runs` and writes PNGs (`neurocb plot`),
``paper_report`` writes every figure to compare with the paper's and an index (`neurocb report`);
``reference`` is the table (docs/model.md §10) of the paper's and biology's firing rates. matplotlib is imported with the submodules, not here, so
``import neurocb.analysis`` stays cheap.
"""

from .reference import PAPER_RATES, PopulationReference, RateReference, reference_for

__all__ = [
    "PAPER_RATES",
    "PopulationReference",
    "RateReference",
    "plots",
    "reference_for",
    "report",
]


def __getattr__(name: str):
    if name in ("plots", "report"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
