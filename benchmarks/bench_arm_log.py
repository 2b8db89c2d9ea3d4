"""What logging the arm costs per control cycle: the state a reach logs, item by item.

Run: ``python benchmarks/bench_arm_log.py [--cycles N] [--repeats R]``.  The reach scene's world
steps under a slowly turning joint-velocity command (camera pipeline rendering, tracking
window on); each row adds one item of `protocols.reach.log_state` to the same loop: nothing
logged, joints + end-effector pose (what a reach logged before `/tf` and camera frames), + the
arm's bodies (`/tf`), + a camera frame every `camera.log_every_cycles` cycles (JPEG): the whole
of `log_state`, called as a reach calls it. Printed:
median ms per cycle over the repeats, its ratio to the unlogged loop, and the log's size per
simulated second.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from neurocb.config import load_config
from neurocb.protocols.reach import log_state
from neurocb.robot import World
from neurocb.runs import McapLogger

ROBOT = Path(__file__).resolve().parents[1] / "configs" / "robot" / "ur3_reach.yaml"


def _loop(world: World, cycles: int, log: McapLogger | None, items: tuple[str, ...]) -> float:
    obs = world.reset()
    start = time.perf_counter()
    for k in range(cycles):
        phase = 2 * np.pi * k / 120
        obs = world.step(0.3 * np.array([np.cos(phase), np.sin(phase)]))
        if log is None:
            continue
        if "frames" in items:
            log_state(log, world, obs, k)
            continue
        log.joints(obs.t_s, list(world.joints), obs.q, obs.qdot)
        log.pose("/arm/ee", obs.t_s, (*obs.x, world.plane_z_m))
        if "tf" in items:
            log.transforms(obs.t_s, *world.link_poses())
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    world = World.from_config(load_config(ROBOT))
    rows = [("not logged", None), ("joints + ee", ()), ("+ /tf", ("tf",)), ("+ camera frames", ("tf", "frames"))]
    _loop(world, 30, None, ())
    results = {label: [] for label, _ in rows}
    sizes = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for label, items in rows:
                path = Path(tmp) / f"{r}-{len(results[label])}.mcap"
                with McapLogger(path) as log:
                    wall = _loop(world, args.cycles, None if items is None else log, items or ())
                results[label].append(wall / args.cycles * 1e3)
                sizes[label] = path.stat().st_size / (args.cycles * world.cycle_s)
    base = float(np.median(results["not logged"]))
    print(f"{'what is logged':<18}{'ms/cycle':>10}{'ratio':>8}{'kB per sim. s':>15}")
    for label, _ in rows:
        ms = float(np.median(results[label]))
        kb = sizes[label] / 1e3 if label != "not logged" else 0.0
        print(f"{label:<18}{ms:>10.3f}{ms / base:>8.2f}{kb:>15.1f}")


if __name__ == "__main__":
    main()
