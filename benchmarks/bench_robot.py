"""Control cycles per wall second of each robot scene, with and without rendering (issue 3).

Run: ``python benchmarks/bench_robot.py [--cycles N]``.  "render" is the full camera pipeline
(render, HSV threshold, moments, back-projection); "ideal" skips the camera and reports the
simulator's point.  Commands sweep the joints through their ranges.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from neurocb.config.robot import RobotConfig  # noqa: E402
from neurocb.robot import World  # noqa: E402

CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "robot"


def _load(name: str) -> RobotConfig:
    try:
        from neurocb.config.load import load
        return load(CONFIGS / f"{name}.yaml", RobotConfig)
    except ImportError:
        import yaml
        return RobotConfig.model_validate(yaml.safe_load((CONFIGS / f"{name}.yaml").read_text()))


def bench(cfg: RobotConfig, cycles: int) -> float:
    """Cycles per wall second over `cycles` control cycles after a reset."""
    world = World.from_config(cfg, np.random.default_rng(0))
    world.reset()
    half = 0.45 * np.diff(world.ranges_rad, axis=1)[:, 0]
    w = 2 * np.pi / np.array([5.0, 3.3])
    start = time.perf_counter()
    for k in range(cycles):
        world.step(half * w * np.sin(w * k * world.cycle_s))
    rate = cycles / (time.perf_counter() - start)
    world.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=300)
    args = parser.parse_args()
    print(f"{'scene':<16}{'camera':<8}{'cycles/s':>10}{'x real time':>13}")
    for name in ("ur3_reach", "ur3_deformable"):
        for mode in ("render", "ideal"):
            base = _load(name)
            cfg = base.model_copy(update={"camera": base.camera.model_copy(update={"mode": mode})})
            rate = bench(cfg, args.cycles)
            print(f"{name:<16}{mode:<8}{rate:>10.0f}{rate * cfg.cycle_ms / 1000:>13.1f}")


if __name__ == "__main__":
    main()
