"""Run directories, provenance, stage cache and MCAP logs of neurocb runs.

Downstream of everything else: protocols hand it data (through :class:`McapLogger`), it imports
no other neurocb subpackage (only the leaf `neurocb.names`).
"""

from .mcaplog import McapLogger, SpikeBatcher, sim_time_ns
from .mcapread import (Population, channel_metadata, described_populations, merged_spans, read_attachment, read_metadata, read_population,
                       read_populations, read_rates, read_segments, read_topic, spike_raster, summarize, to_neo)
from .rundir import (RUN_NAME, Run, RunRecordError, artefact_digest, default_runs_root, find_completed, load_run,
                     observed_status, peek_run, readable_run, start_run, verify_artefacts)

__all__ = [
    "McapLogger",
    "Population",
    "channel_metadata",
    "described_populations",
    "merged_spans",
    "read_population",
    "read_populations",
    "read_rates",
    "read_segments",
    "to_neo",
    "RUN_NAME",
    "Run",
    "RunRecordError",
    "artefact_digest",
    "SpikeBatcher",
    "default_runs_root",
    "find_completed",
    "load_run",
    "observed_status",
    "peek_run",
    "readable_run",
    "read_attachment",
    "read_metadata",
    "read_topic",
    "sim_time_ns",
    "spike_raster",
    "start_run",
    "summarize",
    "verify_artefacts",
]
