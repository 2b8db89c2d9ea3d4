"""Control cycles per wall second of each robot scene, with and without rendering (issue 3).

Run: ``python benchmarks/bench_robot.py [--cycles N] [--frames N]``.  "render" is the full camera
pipeline (render, HSV threshold, moments, back-projection); "ideal" skips the camera and reports
the simulator's point.  Commands sweep the joints through their ranges.

A second table compares, in the same run, the cost before and after issue 15's camera work:
ms per rendered frame of the full scene vs the camera's measured frame (scenery, geom group 0,
left out), and control cycles per second of a baseline world (full-scene frames, no tracking
window and the old per-struct MuJoCo warning check), of the default world without its tracking
window (`camera.window_margin_px: null`), and of the default world, the last as a ratio to the
baseline.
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


class _Baseline(World):
    """The world as it was: every warning counter read struct by struct."""

    def _warning_counts(self) -> np.ndarray:
        return np.array([w.number for w in self.data.warning])


def _with_camera(cfg: RobotConfig, **fields) -> RobotConfig:
    return cfg.model_copy(update={"camera": cfg.camera.model_copy(update=fields)})


def _baseline(cfg: RobotConfig) -> RobotConfig:
    return _with_camera(cfg, hidden_geom_groups=(), window_margin_px=None)


def bench(cfg: RobotConfig, cycles: int, world_cls: type[World] = World) -> float:
    """Cycles per wall second over `cycles` control cycles after a reset."""
    world = world_cls.from_config(cfg, np.random.default_rng(0))
    world.reset()
    half = 0.45 * np.diff(world.ranges_rad, axis=1)[:, 0]
    w = 2 * np.pi / np.array([5.0, 3.3])
    start = time.perf_counter()
    for k in range(cycles):
        world.step(half * w * np.sin(w * k * world.cycle_s))
    rate = cycles / (time.perf_counter() - start)
    world.close()
    return rate


def frame_ms(cfg: RobotConfig, frames: int) -> tuple[float, float]:
    """Wall ms per rendered frame of the full scene and of the measured frame, interleaved."""
    world = World.from_config(cfg, np.random.default_rng(0))
    cam, data = world.camera, world.data
    spent = [0.0, 0.0]
    for k in range(frames + 10):
        for i, scenery in enumerate((True, False)):
            start = time.perf_counter()
            cam.render(data, scenery=scenery)
            if k >= 10:
                spent[i] += time.perf_counter() - start
    world.close()
    return spent[0] / frames * 1e3, spent[1] / frames * 1e3


def compare(cycles: int, frames: int) -> None:
    """The before/after table (see the module docstring)."""
    print(f"\n{'scene':<16}{'full ms':>9}{'camera ms':>11}{'ratio':>7}"
          f"{'base c/s':>10}{'no window':>11}{'now c/s':>9}{'ratio':>7}")
    for name in ("ur3_reach", "ur3_deformable"):
        cfg = _load(name)
        full, measured = frame_ms(cfg, frames)
        before = bench(_baseline(cfg), cycles, _Baseline)
        whole = bench(_with_camera(cfg, window_margin_px=None), cycles)
        after = bench(cfg, cycles)
        print(f"{name:<16}{full:>9.2f}{measured:>11.2f}{full / measured:>7.2f}"
              f"{before:>10.0f}{whole:>11.0f}{after:>9.0f}{after / before:>7.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=300)
    parser.add_argument("--frames", type=int, default=200)
    args = parser.parse_args()
    print(f"{'scene':<16}{'camera':<8}{'cycles/s':>10}{'x real time':>13}")
    for name in ("ur3_reach", "ur3_deformable"):
        for mode in ("render", "ideal"):
            cfg = _with_camera(_load(name), mode=mode)
            rate = bench(cfg, args.cycles)
            print(f"{name:<16}{mode:<8}{rate:>10.0f}{rate * cfg.cycle_ms / 1000:>13.1f}")
    compare(args.cycles, args.frames)


if __name__ == "__main__":
    main()
