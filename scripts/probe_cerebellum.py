"""What the trained cerebellum says without a teacher: per state, how many granule cells fire, the
Purkinje and deep-nuclear spike counts per assembly, and the decoded ṽ; and how closely each DCN's
spikes follow its Purkinje partner's (the correlation of their per-cycle counts).

States: at rest at the star's centre and half-way along each spoke, v* towards the spoke's target;
`--cycles` control cycles each from rest, learning off, no error (`Cerebellum.step(signals, None,
learn=False)`; a model of the command is fed v̂ = v*, u = 0). `--mf-dcn` / `--pc-dcn` set those weights on the trained network first, to see
whether a different balance would let the PC steer the DCN. docs/cerebellum.md quotes its figures.

    python scripts/probe_cerebellum.py [EXPERIMENT] [--mf-dcn W] [--pc-dcn W] [--set k=v ...]

The trained cerebellum (and what it needs) is reused from `--runs-dir` (default runs/) or trained there.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from neurocb.config import load_config
from neurocb.protocols import pipeline as pl
from neurocb.protocols.radial import star
from neurocb.protocols.stages import Pipeline

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", nargs="?", default=str(ROOT / "experiments" / "radial.yaml"))
    parser.add_argument("--cycles", type=int, default=6)
    parser.add_argument("--mf-dcn", type=float, default=None, help="set every MF→DCN weight (mV)")
    parser.add_argument("--pc-dcn", type=float, default=None, help="set every PC→DCN weight (mV)")
    parser.add_argument("--runs-dir", default=str(ROOT / "runs"))
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="K=V")
    args = parser.parse_args()

    exp = load_config(args.experiment, args.overrides)
    p = Pipeline(exp, root=Path(args.runs_dir))
    cb = pl.trained_cerebellum(p)
    net = cb.net
    for name, value in (("MF_DCN", args.mf_dcn), ("PC_DCN", args.pc_dcn)):
        if value is not None:
            net.weights(name)[:] = value
    world = pl.make_world(p, "probe")
    centre = np.asarray(exp.robot.workspace.centre_m, float)
    targets = star(centre, exp.radial.radius_m, exp.radial.directions)
    pc_order, dcn_order = list(net.pops["PC"].assemblies), list(net.pops["DCN"].assemblies)
    print(f"PC assemblies {pc_order}; each PC inhibits the DCN of the same place in {dcn_order}")
    print("direction  along  GC active   PC spikes per assembly   DCN spikes per assembly   ṽ")
    pc_counts, dcn_counts, predictions = [], [], []
    for k, target in enumerate(targets):
        v_star = (target - centre) / np.linalg.norm(target - centre)
        for along in (0.0, 0.5):
            q = world.ik(centre + along * (target - centre))
            cb.reset_state()
            rows = []
            for _ in range(args.cycles):
                v = cb.step({"q": q, "v_star": v_star, "v_hat": v_star, "u": np.zeros(2)}, None, learn=False)
                counts = cb.counter.counts
                rows.append(((counts[net.pops["GC"].slice] > 0).sum(),
                             [counts[sl].sum() for sl in net.pops["PC"].assemblies.values()],
                             [counts[sl].sum() for sl in net.pops["DCN"].assemblies.values()]))
            gc, pc, dcn = (np.mean([r[i] for r in rows], axis=0) for i in range(3))
            pc_counts += [r[1] for r in rows[1:]]
            dcn_counts += [r[2] for r in rows[1:]]
            predictions.append(v)
            print(f"{360 * k // len(targets):>8d}°  {along:5.1f}  {gc:9.1f}   {np.array2string(pc, precision=1):>22s}"
                  f"   {np.array2string(dcn, precision=1):>23s}   {np.array2string(v, precision=2)}")
    world.close()
    pc_counts, dcn_counts = np.asarray(pc_counts, float).ravel(), np.asarray(dcn_counts, float).ravel()
    per_assembly = net.pops["DCN"].N / len(dcn_order)
    print(f"per-cycle PC–DCN spike-count correlation (partners, cycles 2–{args.cycles}): "
          f"{np.corrcoef(pc_counts, dcn_counts)[0, 1]:+.2f}; largest |ṽ|: {np.abs(predictions).max():.2f}; "
          f"DCN mean rate {dcn_counts.mean() / per_assembly * 1000 / cb.window:.0f} Hz")


if __name__ == "__main__":
    main()
