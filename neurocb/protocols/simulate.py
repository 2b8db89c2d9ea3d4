"""`neurocb simulate`: run a network config on its own and report its firing rates.

The network's own `inputs` (with their schedules) drive it; nothing else is connected. Spikes
and rates go to the run's MCAP log when a logger is given.
"""

from __future__ import annotations

import time
from typing import Callable

from ..config.schema import NetworkConfig
from ..snn import Network, RateMonitor
from .recording import McapRecorder

CHUNK_MS = 100


def simulate(cfg: NetworkConfig, duration_ms: int, *, logger=None, backend: str = "auto",
             progress: Callable[[int], None] | None = None) -> dict:
    """Build and run `cfg` for `duration_ms` steps of 1 ms; return metrics.

    Metrics: per population mean rate, max neuron rate and active fraction (Hz), the wall time
    of building (including loading the compiled kernel) and of running, and the real-time factor
    (simulated s per wall s of running, MCAP logging included).
    """
    t_build = time.perf_counter()
    net = Network(cfg, backend=backend)
    net.prepare()
    built = time.perf_counter() - t_build
    rates = RateMonitor(net, cfg.monitor.rate_window_ms, per_window="groups")
    monitors: list = [rates]
    recorder = None
    if logger is not None:
        recorder = McapRecorder(net, logger, cfg.monitor.spikes, cfg.monitor.rate_window_ms)
        monitors.append(recorder)
    t_run = time.perf_counter()
    try:
        done = 0
        while done < duration_ms:
            n = min(CHUNK_MS, duration_ms - done)
            net.run(n, tuple(monitors))
            done += n
            if progress is not None:
                progress(n)
    finally:
        if recorder is not None:
            recorder.close()
    wall = time.perf_counter() - t_run
    return {
        "duration_s": duration_ms / 1000.0,
        "backend": net.backend,
        "numerics": cfg.numerics,
        "neurons": net.N,
        "synapses": int(net.w.size),
        "build_wall_s": built,
        "run_wall_s": wall,
        "realtime_factor": (duration_ms / 1000.0) / wall if wall > 0 else float("inf"),
        "populations": rates.summary(),
    }
