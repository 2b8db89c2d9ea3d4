"""Runs written out in the formats other tools read (docs/architecture.md, "Using the results
elsewhere"): :func:`export_nwb` (Neurodata Without Borders, optional extra ``[nwb]``).

Reads run directories only (``run.json``, ``config.yaml``, ``metrics.json``, ``log.mcap``,
artefacts) through :mod:`neurocb.runs`; nothing here runs a model.
"""

from .nwb import export_nwb

FORMATS = ("nwb",)
"""What ``neurocb export --to`` writes."""

__all__ = ["FORMATS", "export_nwb"]
