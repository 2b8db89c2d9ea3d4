"""Runs and networks written out in the formats other tools read (docs/architecture.md, "Using
the results elsewhere"): :func:`export_nwb` writes a run directory as Neurodata Without Borders
(optional extra ``[nwb]``), reading it through :mod:`neurocb.runs` only; `pynn` turns a network
config, built as neurocb builds it, into a runnable PyNN script for NEST (docs/simulator.md,
"The network on NEST"). Nothing here runs a model.
"""

from .nwb import export_nwb

__all__ = ["export_nwb"]
