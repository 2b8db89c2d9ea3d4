"""Simulator benchmark: the cerebellar network of docs/model.md §2–§3, 10 s of network time.

Prints the real-time factor (simulated s per wall s) of each backend with and without STDP, and
the compiled backend's speed-up over the NumPy engine measured in the same run. Kernel loading
and network building are timed apart; monitors are a RateMonitor (what `simulate` always keeps).

    python benchmarks/bench_snn.py [--duration 10] [--repeats 3] [--backends numba,numpy]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from neurocb.config import load_config
from neurocb.snn import Network, RateMonitor

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "network" / "cerebellum.yaml"


def measure(backend: str, stdp: bool, duration_ms: int, repeats: int) -> dict:
    cfg = load_config(CONFIG)
    if not stdp:
        for proj in cfg.projections.values():
            proj.plasticity = None
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        net = Network(cfg, backend=backend)
        net.prepare()
        build = time.perf_counter() - t0
        rates = RateMonitor(net)
        t0 = time.perf_counter()
        net.run(duration_ms, (rates,))
        best = min(best, time.perf_counter() - t0)
    return {"backend": backend, "stdp": stdp, "build_s": build, "wall_s": best,
            "rtf": duration_ms / 1000.0 / best, "spikes": int(rates.total.sum())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per measurement")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many runs")
    parser.add_argument("--backends", default="numba,numpy")
    args = parser.parse_args()
    duration_ms = int(args.duration * 1000)
    print(f"cerebellar network, {args.duration:g} s simulated, best of {args.repeats}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, numpy {np.__version__}")
    rows = [measure(b, stdp, duration_ms, args.repeats) for stdp in (True, False) for b in args.backends.split(",")]
    print(f"{'backend':8} {'STDP':5} {'build s':>8} {'wall s':>8} {'× real time':>12} {'spikes':>9}")
    for r in rows:
        print(f"{r['backend']:8} {'on' if r['stdp'] else 'off':5} {r['build_s']:8.2f} {r['wall_s']:8.3f} "
              f"{r['rtf']:12.1f} {r['spikes']:9d}")
    by = {(r["backend"], r["stdp"]): r for r in rows}
    for stdp in (True, False):
        if ("numba", stdp) in by and ("numpy", stdp) in by:
            print(f"numba / numpy speed-up, STDP {'on' if stdp else 'off'}: "
                  f"{by[('numpy', stdp)]['wall_s'] / by[('numba', stdp)]['wall_s']:.1f}×")


if __name__ == "__main__":
    main()
