"""What each layer of a trained cerebellum can carry of the forward model, whatever its synapses
learn: replay the training reaches of a finished CB stage through the trained network with
learning off, and fit a cross-validated ridge readout from each layer's per-cycle spike counts
to the velocity sensed when the prediction matures (τ cycles later).

A Purkinje cell is a weighted sum of its parallel fibres and a deep nucleus one of its mossy
fibres and Purkinje cells, so the best linear readout of GC counts bounds what PF plasticity can
add and that of MF counts what MF→DCN plasticity can; MF + GC is the two together. The folds
hold whole reaches out (every fourth reach), so a readout is scored on reaches it never saw.
It also sums, per cycle, the synaptic drive each Purkinje cell and deep nucleus receives from
each projection (Σ weight × presynaptic spikes, mV): what sets their rates.
docs/cerebellum.md ("What the cortex can carry") reads the numbers.

    python scripts/readout_capacity.py CB_RUN_DIR [--untrained] [--set cerebellum.x=y ...]

The trained weights replace every initial weight, so a `--set` of a projection's `w_init` acts
only with `--untrained` (the network as built, before any learning); a change of size (N) falls
back to the untrained network, and says so.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from neurocb.config import load_config
from neurocb.protocols import pipeline as pl
from neurocb.protocols.stages import Pipeline

LAYERS = ("MF", "GC", "PC", "DCN")
RIDGE = (0.1, 1.0, 10.0, 100.0)
FOLDS = 4


def drive(net, counts: np.ndarray, projection: str) -> np.ndarray:
    """Per postsynaptic cell, Σ weight × presynaptic spikes of one projection over a cycle (mV)."""
    proj = net.projections[projection]
    pre = counts[net.pops[proj.pre].start + proj.pre_local]
    return np.bincount(proj.post_local, weights=net.w[proj.block] * pre, minlength=net.pops[proj.post].N)


def layer_counts(cb, reaches, tau: int) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, dict]:
    """Per matured cycle: each layer's spike counts, the velocity sensed τ cycles later, the
    reach; and per projection into PC or DCN, its drive per cell, every cycle."""
    pops = cb.net.pops
    rows = {k: [] for k in LAYERS}
    target, reach_of = [], []
    into = [n for n, proj in cb.net.projections.items() if proj.post in ("PC", "DCN")]
    drives = {n: [] for n in into}
    for i, reach in enumerate(reaches):
        cb.reset_state()
        n = len(reach["sensed"])
        for t in range(n):
            cb.step({name: values[t] for name, values in reach["signals"].items()}, np.zeros(2), learn=False)
            for name in into:
                drives[name].append(drive(cb.net, cb.counter.counts, name))
            if t + tau < n:
                for k in LAYERS:
                    rows[k].append(cb.counter.counts[pops[k].slice].astype(float))
                target.append(reach["sensed"][t + tau])
                reach_of.append(i)
    return ({k: np.asarray(v) for k, v in rows.items()}, np.asarray(target), np.asarray(reach_of),
            {n: np.asarray(v) for n, v in drives.items()})


def held_out_rms(features: np.ndarray, target: np.ndarray, reach_of: np.ndarray, ridge: float) -> float:
    """RMS error (units of s_ref) of a ridge readout with a bias, scored on held-out reaches."""
    x = np.hstack([features, np.ones((len(features), 1))])
    sq = []
    for fold in range(FOLDS):
        test = reach_of % FOLDS == fold
        a = x[~test]
        w = np.linalg.solve(a.T @ a + ridge * np.eye(a.shape[1]), a.T @ target[~test])
        sq.append(((x[test] @ w - target[test]) ** 2).sum(axis=1))
    return float(np.sqrt(np.concatenate(sq).mean()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cb_run", type=Path)
    parser.add_argument("--untrained", action="store_true", help="the network as built, weights untrained")
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="K=V")
    args = parser.parse_args()

    exp = load_config(args.cb_run / "config.yaml", args.overrides)
    p = Pipeline(exp, root=args.cb_run.parents[1])
    cb, weights = None, "untrained"
    if not args.untrained:
        try:
            cb = pl.build_cerebellum(exp)
            cb.load(args.cb_run / pl.CB_FILE)  # its mossy codes too: no SOA fitted to be overwritten
            weights = "trained"
        except ValueError as exc:
            cb, weights = None, f"untrained ({exc})"
    if cb is None:
        cb = pl.new_cerebellum(p)
    # direction by direction, as the folds below (every fourth reach held out) were measured
    data = pl.training_reaches(args.cb_run / pl.CB_TRAINING_FILE, by_direction=True)
    counts, target, reach_of, drives = layer_counts(cb, data, pl.prediction_delay(exp))
    print(f"{len(data)} reaches, {len(target)} matured cycles, weights {weights}; "
          f"predicting nothing (ṽ ≡ 0): RMS {np.sqrt((target ** 2).sum(axis=1).mean()):.3f}")
    layers = {k: counts[k] for k in LAYERS}
    layers["MF + GC"] = np.hstack([counts["MF"], counts["GC"]])
    for name, x in layers.items():
        active = int((x.sum(axis=0) > 0).sum())
        best = min(held_out_rms(x, target, reach_of, r) for r in RIDGE)
        print(f"{name:8s} {active:5d} of {x.shape[1]:5d} cells active, {x.sum(axis=1).mean():7.1f} spikes a cycle: "
              f"best held-out readout RMS {best:.3f}")
    print("drive per cell per cycle (mV; the olive silent, so that only what the mossy fibres carry is scored):")
    for name, d in drives.items():
        print(f"  {name:7s} → {cb.net.projections[name].post:3s}  mean {d.mean():9.1f}, "
              f"sd over cycles {d.std(axis=0).mean():7.1f}")


if __name__ == "__main__":
    main()
