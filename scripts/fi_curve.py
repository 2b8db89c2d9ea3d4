"""The f–I curve of one population of a network config: the steady firing rate of a lone neuron
under a constant input current, stepped as the network steps it (docs/model.md §2).

    python scripts/fi_curve.py configs/network/cerebellum.yaml PC --from -53 --to -29 --step 0.5
    python scripts/fi_curve.py configs/network/cerebellum_cortex.yaml PC --from 0 --to 14 --step 2

The paper's Purkinje parameters give a staircase (docs/cerebellum.md, "The Purkinje cells'
f–I curve"); the cortex config's fast-spiking ones a graded class-1 curve. The first
`--settle-ms` are dropped so that the rate is the neuron's steady one, not its first burst.
"""

from __future__ import annotations

import argparse

import numpy as np

from neurocb.config import NetworkConfig, load_config
from neurocb.snn.neurons import IzhikevichState


def rates_hz(a, b, c, d, v0, currents, numerics="nemo", settle_ms=500, count_ms=2000) -> np.ndarray:
    """Steady rate (Hz) of one neuron per current in `currents`, all stepped together."""
    currents = np.asarray(currents, dtype=float)
    n = currents.size
    state = IzhikevichState(*(np.full(n, x, dtype=float) for x in (a, b, c, d, v0)))
    step = state.stepper(numerics)
    spikes = np.zeros(n)
    for t in range(settle_ms + count_ms):
        fired = step(currents)
        if t >= settle_ms:
            spikes[fired] += 1
    return spikes * 1000.0 / count_ms


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("network", help="a network config (configs/network/*.yaml)")
    ap.add_argument("population", help="a population's name, e.g. PC")
    ap.add_argument("--from", dest="lo", type=float, required=True, help="first current (mV/ms)")
    ap.add_argument("--to", dest="hi", type=float, required=True, help="last current (mV/ms)")
    ap.add_argument("--step", type=float, default=1.0, help="current step (mV/ms)")
    ap.add_argument("--settle-ms", type=int, default=500)
    args = ap.parse_args()
    net = load_config(args.network, expect=NetworkConfig)
    pops = net.populations
    if args.population not in pops:
        raise SystemExit(f"{args.network}: no population {args.population!r}; "
                         f"expected one of {', '.join(pops)}")
    p = pops[args.population]
    currents = np.arange(args.lo, args.hi + args.step / 2, args.step)
    for i, r in zip(currents, rates_hz(p.a, p.b, p.c, p.d, p.v_init, currents, net.numerics, args.settle_ms)):
        print(f"{i:8.2f} mV/ms  {r:7.1f} Hz")


if __name__ == "__main__":
    main()
