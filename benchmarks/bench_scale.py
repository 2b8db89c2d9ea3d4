"""Simulator scale benchmark: the tuned cerebellar network at ×1, ×10, ×100 (`NetworkConfig.scale`).

For each scale, in a subprocess of its own (so peak RSS is that scale's): build time and peak
RSS after building and at the end; then µs per simulated 1 ms step of the compiled backend,
static (no STDP) and with STDP, with the inputs

- ``chunk``: the config's own schedules (values held 200 / 500 ms: long compiled chunks);
- ``10ms``: a protocol sets new MF and IO values every 10 ms (the controller's cycle);
- ``1ms``: a protocol sets new values every step (one kernel call per step, `Drive.set` included);
- ``1ms-block``: the same new values every step, given to one `run` in advance as a block
  (`Network.run(..., inputs=...)`: long chunks, the drives encoding a chunk's rows at once);
- ``1ms-run``: one `run(1)` per step, values unchanged: the fixed cost of a kernel call.

"static" runs with `Network.plastic` off (no pairing), "stdp" with it on, on the same network.
A SpikeCounter is the monitor (what the controllers keep). `--src DIR` runs the children on
another checkout (e.g. the commit before a change) at scale 1 only when it has no `scale`,
so before/after come from one run on one machine; a mode the other checkout cannot run
(``1ms-block`` before `inputs`) shows as "-". `--repeats N` runs each child N times,
the sources taking turns, and reports the median of each figure (a shared machine is noisy).

    python benchmarks/bench_scale.py [--scales 1,10,100] [--duration 2] [--src DIR ...] [--repeats N]
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "network" / "cerebellum_tuned.yaml"
MODES = ("chunk", "10ms", "1ms", "1ms-block", "1ms-run")


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _width(mode: str) -> int:
    """The table's column width for a mode (its header is "static <mode>" or "stdp <mode>")."""
    return max(12, len("static " + mode))


def child(scale: float, duration_ms: int, modes: list[str]) -> dict:
    import inspect

    import numpy as np

    from neurocb.config import load_config
    from neurocb.snn import Network, SpikeCounter

    base = load_config(CONFIG)
    data = base.model_dump()
    if scale != 1:
        data["scale"] = scale
    cfg = type(base).model_validate(data)
    rss_start = _rss_mb()
    t0 = time.perf_counter()
    net = Network(cfg, backend="numba")
    build_s = time.perf_counter() - t0
    rss_build = _rss_mb()
    out = {"scale": scale, "N": net.N, "synapses": int(net.w.size), "build_s": build_s,
           "rss_start_mb": rss_start, "rss_build_mb": rss_build}
    if "inputs" not in inspect.signature(Network.run).parameters:  # a checkout from before blocks
        out.update({f"{k}_1ms-block_us": float("nan") for k in ("static", "stdp")})
        modes = [m for m in modes if m != "1ms-block"]
    rng = np.random.default_rng(0)
    net.prepare()
    del net
    gc.collect()
    for mode in modes:
        net = Network(cfg if mode == "chunk" else cfg.without_schedules(), backend="numba")
        net.prepare()
        mossy, olive = net.drives["mossy"], net.drives["olive"]
        lo = np.array([v.range[0] for v in cfg.inputs["mossy"].variables.values()])
        hi = np.array([v.range[1] for v in cfg.inputs["mossy"].variables.values()])
        hold = {"10ms": 10, "1ms": 1, "1ms-block": 1, "1ms-run": 1}.get(mode)
        for stdp in (False, True):
            net.plastic = stdp
            counter = SpikeCounter(net)
            if hold is not None:
                values = rng.uniform(lo, hi, size=(duration_ms // hold + 1, lo.size))
                errors = rng.uniform(-1, 1, size=(duration_ms // hold + 1, 2))
            t0 = time.perf_counter()
            if hold is None:
                net.run(duration_ms, (counter,))
            elif mode == "1ms-run":
                for k in range(duration_ms):
                    net.run(1, (counter,))
            elif mode == "1ms-block":
                net.run(duration_ms, (counter,), inputs={"mossy": values[:duration_ms], "olive": errors[:duration_ms]})
            else:
                for k in range(duration_ms // hold):
                    mossy.set(values[k])
                    olive.set(errors[k])
                    net.run(hold, (counter,))
            wall = time.perf_counter() - t0
            out[f"{'stdp' if stdp else 'static'}_{mode}_us"] = wall / duration_ms * 1e6
        del net, counter, mossy, olive
        gc.collect()  # Network and its ChunkRunner refer to each other
    out["rss_end_mb"] = _rss_mb()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scales", default="1,10,100")
    parser.add_argument("--duration", type=float, default=2.0, help="simulated seconds per measurement at ×1")
    parser.add_argument("--min-duration", type=float, default=0.2, help="shortest simulated seconds (large scales)")
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--src", action="append", default=[], help="also run on this checkout (repeatable)")
    parser.add_argument("--repeats", type=int, default=1, help="runs per child; the median of each figure")
    parser.add_argument("--child", type=float, help=argparse.SUPPRESS)
    parser.add_argument("--child-ms", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    modes = args.modes.split(",")
    if args.child is not None:
        print(json.dumps(child(args.child, args.child_ms, modes)))
        return
    here = str(Path(__file__).resolve().parents[1])
    sources = [here] + [str(Path(s).resolve()) for s in args.src]
    print(f"{CONFIG.name}; {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}; µs per 1 ms step, compiled backend")
    header = (f"{'source':<12} {'scale':>5} {'N':>7} {'synapses':>9} {'build s':>7} {'RSS MB':>7} "
              + " ".join(f"{k + ' ' + m:>{_width(m)}}" for k in ("static", "stdp") for m in modes) + f" {'end RSS':>8}")
    print(header)
    for scale in (float(s) for s in args.scales.split(",")):
        ms = max(int(args.min_duration * 1000), int(args.duration * 1000 / scale))
        ms -= ms % 10
        runs: dict[str, list[dict]] = {src: [] for src in sources}
        for _ in range(args.repeats):
            for src in sources:
                has_scale = "scale:" in Path(src, "neurocb", "config", "schema.py").read_text()
                if scale != 1 and not has_scale:
                    continue
                env = {**os.environ, "PYTHONPATH": src}
                done = subprocess.run([sys.executable, __file__, "--child", str(scale), "--child-ms", str(ms),
                                       "--modes", args.modes], env=env, cwd=src, capture_output=True, text=True)
                if done.returncode:
                    print(f"{Path(src).name:<12} {scale:5g} failed:\n{done.stderr[-2000:]}")
                    continue
                runs[src].append(json.loads(done.stdout.strip().splitlines()[-1]))
        for src, rs in runs.items():
            if not rs:
                continue
            r = {k: statistics.median(x[k] for x in rs) if isinstance(rs[0][k], float) else rs[0][k] for k in rs[0]}
            cells = " ".join(f"{r[f'{k}_{m}_us']:{_width(m)}.1f}" if r[f"{k}_{m}_us"] == r[f"{k}_{m}_us"]
                             else f"{'-':>{_width(m)}}" for k in ("static", "stdp") for m in modes)
            print(f"{Path(src).name:<12} {scale:5g} {r['N']:7d} {r['synapses']:9d} {r['build_s']:7.2f} "
                  f"{r['rss_build_mb']:7.0f} {cells} {r['rss_end_mb']:8.0f}", flush=True)


if __name__ == "__main__":
    main()
