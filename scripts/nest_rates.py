"""A network's per-population rates in neurocb and on NEST, side by side (docs/simulator.md).

    python scripts/nest_rates.py configs/network/nest_check.yaml --duration-ms 10000 [--set FIELD=VALUE ...]

Runs the network as `neurocb simulate` does, exports it with `neurocb export --to pynn`, runs the
script on NEST (needs pyNN and nest-simulator) and prints a Markdown table of the mean and busiest
neuron's rates (Hz) in both, with the spikes they share over the run and for how long they are
identical; for each plastic projection, its mean weight at the end in both.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from neurocb.config import NetworkConfig, load_config
from neurocb.export.pynn import write_pynn_script
from neurocb.snn import Network, SpikeMonitor


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", type=Path)
    parser.add_argument("--duration-ms", type=int, default=10000)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args()
    cfg = load_config(args.config, args.overrides, expect=NetworkConfig)
    t0 = time.perf_counter()
    net = Network(cfg)
    mon = SpikeMonitor(net)
    net.run(args.duration_ms, (mon,))
    ours_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        script = write_pynn_script(cfg, Path(tmp) / "net_pynn.py", duration_ms=args.duration_ms).path
        spikes = Path(tmp) / "spikes.npz"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, str(script), "--spikes", str(spikes)], check=True, capture_output=True)
        nest_s = time.perf_counter() - t0
        with np.load(spikes) as f:
            nest = {k: f[k] for k in f.files}
    seconds = args.duration_ms / 1000.0
    print(f"{cfg.name}, numerics {cfg.numerics}, {seconds:g} s; neurocb {ours_s:.1f} s wall (build + run), "
          f"NEST script {nest_s:.1f} s (start, build, run)\n")
    print("| population | neurocb mean / max (Hz) | NEST mean / max (Hz) | spikes (neurocb, NEST) | shared | identical until |")
    print("|---|---|---|---|---|---|")
    for pop, view in net.pops.items():
        steps, neurons = mon.spikes(pop)
        ours = set(zip(steps.tolist(), neurons.tolist()))
        nest_steps = np.rint(nest[f"{pop}/time_ms"]).astype(int) - 1  # NEST stamps step t's spike at t + 1 ms
        theirs = set(zip(nest_steps.tolist(), nest[f"{pop}/neuron"].astype(int).tolist()))
        differ = sorted(ours ^ theirs)
        until = f"{differ[0][0]} ms" if differ else "the end"
        r1 = np.bincount(neurons, minlength=view.N) / seconds
        r2 = np.bincount(nest[f"{pop}/neuron"].astype(int), minlength=view.N) / seconds
        print(f"| {pop} | {r1.mean():.2f} / {r1.max():.1f} | {r2.mean():.2f} / {r2.max():.1f} | "
              f"{len(ours)}, {len(theirs)} | {len(ours & theirs) / max(len(ours | theirs), 1):.0%} | {until} |")
    for name in net.projections:
        if f"{name}/weight" in nest:
            print(f"\n{name}: mean weight {net.spec.projections[name].w_init:g} → neurocb "
                  f"{net.weights(name).mean():.4f}, NEST {nest[f'{name}/weight'].mean():.4f}")


if __name__ == "__main__":
    main()
