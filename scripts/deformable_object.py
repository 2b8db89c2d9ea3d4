"""How non-rigid the deformable scene's cord is (docs/robot.md, "Deformable object").

Run: ``python scripts/deformable_object.py``.  On the simulator's own centroid (the mean of the
cord's points, no camera):

1. the settled centroid against the taut-string quasi-static model (``World.fk``: halfway from
   post to grip) over a 5 x 5 grid of the task ranges;
2. a step: the elbow turns at ``--speed`` rad/s for ``--move`` s and stops; the centroid's lag
   behind the settled centroid of the same joint angles during the move, its overshoot past
   where it comes to rest, and how long after the stop it stays within 1 mm and 0.5 mm of it.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from neurocb.config import load_config  # noqa: E402
from neurocb.config.robot import RobotConfig  # noqa: E402
from neurocb.robot import World  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "robot" / "ur3_deformable.yaml"


def settled(world: World, q: np.ndarray) -> np.ndarray:
    world.reset(q)
    return world.true_point()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=0.2, help="elbow speed of the step, rad/s")
    ap.add_argument("--move", type=float, default=0.5, help="how long the elbow turns, s")
    ap.add_argument("--after", type=float, default=5.0, help="how long to watch after the stop, s")
    args = ap.parse_args()
    world = World.from_config(load_config(CONFIG, ["camera.mode=ideal", "sensors.noise_std_m=0"], expect=RobotConfig))
    (a0, a1), (b0, b1) = world.ranges_rad
    gap = []
    for qa in np.linspace(a0, a1, 5):
        for qb in np.linspace(b0, b1, 5):
            q = np.array([qa, qb])
            gap.append(np.linalg.norm(settled(world, q) - world.fk(q)))
    gap = np.array(gap) * 1e3
    print(f"cord: {world.cable.n_vert} points, {world.cable.length_m:.3f} m; settled centroid vs the taut-string "
          f"model over 5 x 5 poses: mean {gap.mean():.1f} mm, max {gap.max():.1f} mm")

    q0 = np.array([a0 + 0.25 * (a1 - a0), 0.5 * (b0 + b1)])
    n_move = int(round(args.move / world.cycle_s))
    n_after = int(round(args.after / world.cycle_s))
    world.reset(q0)
    start = world.true_point()
    xs, qs = [], []
    for k in range(n_move + n_after):
        obs = world.step(np.array([args.speed, 0.0]) if k < n_move else np.zeros(2))
        xs.append(world.true_point())
        qs.append(obs.q)
    xs, qs = np.array(xs), np.array(qs)
    lag = [np.linalg.norm(xs[k] - settled(world, qs[k])) for k in range(0, n_move, max(1, n_move // 6))]
    rest = settled(world, qs[-1])
    after = np.linalg.norm(xs[n_move:] - rest, axis=1)
    moved = np.linalg.norm(rest - start)
    step_dir = (rest - xs[n_move - 1]) / np.linalg.norm(rest - xs[n_move - 1])
    overshoot = max(0.0, float(np.max((xs[n_move:] - rest) @ step_dir)))

    def settle_time(tol_m: float) -> float:
        out = np.flatnonzero(after > tol_m)
        return float("nan") if len(out) and out[-1] == len(after) - 1 else (0 if not len(out) else out[-1] + 1) * world.cycle_s

    print(f"step: elbow {args.speed} rad/s for {args.move} s (centroid moves {moved * 1e3:.1f} mm), then held")
    print(f"  lag behind the settled centroid of the same joint angles during the move: max {max(lag) * 1e3:.1f} mm")
    print(f"  at the stop {after[0] * 1e3:.1f} mm from where it comes to rest; overshoot {overshoot * 1e3:.1f} mm; "
          f"largest swing after the stop {after.max() * 1e3:.1f} mm")
    when = {tol: settle_time(tol) for tol in (1e-3, 5e-4)}
    print("  settles " + ", ".join(f"within {tol * 1e3:g} mm " + (f"after {t:.2f} s" if t == t else f"not within {args.after:g} s")
                                   for tol, t in when.items()))
    world.close()


if __name__ == "__main__":
    main()
