"""How well a cerebellum learns the forward model, without the robot: replay the signals and sensed
velocities of a finished CB training stage (`cb_training.npz`, direction by direction: every
repetition of 0°, then of 45°, …, the order radial training runs them in) into a fresh
cerebellum built from the experiment (plus `--set` changes), the olive taught exactly as in the
loop (e(t) = v(t) − ṽ(t − τ)), then score it on the same reaches with learning off: RMS error of
the matured prediction (units of s_ref) and mean e_pred, per training pass.

Open loop: the replayed commands are those of the original run, so this measures the network as
a learner of a fixed data set, not the closed loop it would make; it runs in seconds, not minutes.

    python scripts/forward_replay.py CB_RUN_DIR [--passes 1] [--set cerebellum.x=y ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

from neurocb.config import load_config
from neurocb.models.smith import e_pred_deg
from neurocb.protocols import pipeline as pl
from neurocb.protocols.stages import Pipeline


def replay(cb, reach: dict, tau: int, learn: bool) -> tuple[float, float, int]:
    """One reach through `cb`: (sum of squared matured errors, sum of e_pred, matured cycles)."""
    cb.reset_state()
    n = len(reach["sensed"])
    made, sq, angle, count = [], 0.0, 0.0, 0
    for t in range(n):
        due = made[t - tau] if t >= tau else np.zeros(2)
        error = reach["sensed"][t] - due
        if t >= tau:
            sq += float(error @ error)
            a = e_pred_deg(due, reach["sensed"][t])
            angle += 0.0 if a != a else a
            count += 1
        made.append(cb.step({name: values[t] for name, values in reach["signals"].items()}, error, learn=learn))
    return sq, angle, count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cb_run", type=Path)
    parser.add_argument("--passes", type=int, default=1, help="training passes over the reaches")
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="K=V")
    args = parser.parse_args()

    base = yaml.safe_load((args.cb_run / "config.yaml").read_text())
    tmp = args.cb_run / "config.yaml"
    exp = load_config(tmp, args.overrides)
    p = Pipeline(exp, root=args.cb_run.parents[1])
    cb = pl.new_cerebellum(p)
    tau = pl.prediction_delay(exp)
    data = pl.training_reaches(args.cb_run / pl.CB_TRAINING_FILE, by_direction=True)
    for k in range(args.passes):
        for reach in data:
            replay(cb, reach, tau, learn=True)
    sq = angle = count = 0
    for reach in data:
        a, b, c = replay(cb, reach, tau, learn=False)
        sq, angle, count = sq + a, angle + b, count + c
    import json

    ideal = json.loads((args.cb_run / "metrics.json").read_text()).get("ideal_fit", {})
    print(f"{len(data)} reaches, {args.passes} pass(es), seed {base['seed']}: matured RMS error "
          f"{np.sqrt(sq / max(count, 1)):.3f} (s_ref), mean e_pred {angle / max(count, 1):.1f}°; the ideal "
          f"model's held-out RMS: {ideal.get('held_out_rms')}")


if __name__ == "__main__":
    main()
