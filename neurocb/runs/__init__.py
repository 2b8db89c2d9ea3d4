"""Run directories, provenance, stage cache and MCAP logs of neurocb runs.

Downstream of everything else: protocols hand it data (through :class:`McapLogger`), it imports
no other neurocb subpackage.
"""

from .mcaplog import McapLogger, SpikeBatcher, sim_time_ns
from .mcapread import read_attachment, read_metadata, read_topic, spike_raster, summarize
from .rundir import (RUN_NAME, Run, artefact_digest, default_runs_root, find_completed, load_run, observed_status,
                     start_run, verify_artefacts)

__all__ = [
    "McapLogger",
    "RUN_NAME",
    "Run",
    "artefact_digest",
    "SpikeBatcher",
    "default_runs_root",
    "find_completed",
    "load_run",
    "observed_status",
    "read_attachment",
    "read_metadata",
    "read_topic",
    "sim_time_ns",
    "spike_raster",
    "start_run",
    "summarize",
    "verify_artefacts",
]
