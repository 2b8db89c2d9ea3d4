"""MCAP cost of the network recorder per 33 ms control cycle: per-window messages vs 1 s batches.

Run: ``python benchmarks/bench_mcap.py [--seconds S] [--old PATH]``.  The cerebellum's seven
populations (1,500 GC) fire Poisson spikes at 20 Hz; spikes arrive in 33-step chunks as in the
control loop.  ``--old`` names a copy of an earlier ``neurocb/protocols/recording.py`` to time in
the same run (its ``McapRecorder`` with the per-window layout).
"""

from __future__ import annotations

import argparse
import importlib.util
import tempfile
import time
from pathlib import Path

import numpy as np

from neurocb.protocols.recording import McapRecorder
from neurocb.runs import McapLogger
from neurocb.snn.network import PopulationView

SIZES = {"MF": 40, "GC": 1500, "GgC": 7, "PC": 12, "BC": 70, "IO": 12, "DCN": 12}
CYCLE_MS = 33


class _Net:
    def __init__(self):
        self.t, self.pops, start = 0, {}, 0
        for name, n in SIZES.items():
            asm = {} if n % 4 or n > 100 else {f"a{k}": slice(start + k * n // 4, start + (k + 1) * n // 4)
                                                 for k in range(4)}
            self.pops[name] = PopulationView(name, start, n, asm)
            start += n
        self.N = start


def bench(recorder_cls, seconds: float) -> tuple[float, int]:
    """Wall ms per control cycle spent recording, and the log's size in bytes."""
    rng = np.random.default_rng(0)
    net = _Net()
    cycles = int(seconds * 1000 / CYCLE_MS)
    chunks = []
    for _ in range(cycles):
        fired = rng.random((CYCLE_MS, net.N)) < 0.02
        s, n = np.nonzero(fired)
        chunks.append((s, n))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "log.mcap"
        with McapLogger(path) as log:
            rec = recorder_cls(net, log)
            start = time.perf_counter()
            for s, n in chunks:
                rec.record_chunk(net.t, CYCLE_MS, s + net.t, n)
                net.t += CYCLE_MS
            rec.close()
            log.close()
            wall = time.perf_counter() - start
        return wall / cycles * 1e3, path.stat().st_size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--old", type=Path, default=None)
    args = parser.parse_args()
    rows = []
    if args.old is not None:
        spec = importlib.util.spec_from_file_location("old_recording", args.old)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        rows.append(("per window (old)", module.McapRecorder))
    rows.append(("1 s batches", McapRecorder))
    print(f"{'layout':<20}{'ms/cycle':>10}{'MiB':>8}")
    for label, cls in rows:
        ms, size = bench(cls, args.seconds)
        print(f"{label:<20}{ms:>10.3f}{size / 2**20:>8.2f}")


if __name__ == "__main__":
    main()
