"""The radial (8-target star) experiment of docs/model.md §10 (Fortier 2002): reaches from rest at a common
centre to targets 45° apart at `radius_m`, several repetitions per direction.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .reach import Reach, Shifted, task_reach


def star(centre: np.ndarray, radius_m: float, directions: int) -> np.ndarray:
    """Target points: `directions` equally spaced angles (0 first, counter-clockwise) at `radius_m`."""
    angles = np.arange(directions) * (2 * np.pi / directions)
    return np.asarray(centre, float) + radius_m * np.stack((np.cos(angles), np.sin(angles)), axis=1)


def star_problem(world, centre: np.ndarray, radius_m: float,
                 directions: int) -> tuple[tuple[str, ...], str] | None:
    """The first point of the star (its centre, then each target) the arm does not reach within
    its joints' task ranges (`World.ik`), as the experiment field to change and what is wrong;
    None when it reaches them all."""
    from ..robot import UnreachableError

    points = [(("robot", "workspace", "centre_m"), "the centre (robot.workspace.centre_m)", centre)]
    points += [(("radial", "radius_m"), f"the {360 * k // directions}° target (radial.radius_m = {radius_m})", x)
               for k, x in enumerate(star(centre, radius_m, directions))]
    for field, what, x in points:
        try:
            world.ik(x)
        except UnreachableError as exc:
            return field, f"{what} at {np.round(x, 4).tolist()} m is out of the arm's reach: {exc}"
    return None


def run_star(world, controller, centre: np.ndarray, targets: np.ndarray, repetitions: int, *, tolerance_m: float,
             timeout_s: float, logger=None, clock_s: float = 0.0,
             progress: Callable[[int], None] | None = None,
             on_reach: Callable[[float], None] | None = None,
             noise: Callable[[int, int], np.random.Generator] | None = None) -> tuple[list[list[Reach]], float]:
    """`repetitions` reaches to each target in turn, each from rest at the centre.

    Returns the reaches, [direction][repetition], and the log clock after them: logged times run
    on from `clock_s` (see `Shifted`) so consecutive calls never overlap in the log; `on_reach`, if
    given, is told the log clock at the start of each reach (e.g. to align a spike recorder).
    `noise(direction, repetition)`, if given, is the sensor-noise stream of that reach, so that
    every controller meets the same camera noise reach by reach (paired conditions).
    """
    start_q = world.ik(centre)
    out = []
    for k, target in enumerate(targets):
        reaches = []
        for r in range(repetitions):
            if on_reach is not None:
                on_reach(clock_s)
            done = star_reach(world, controller, start_q, target, k, r, tolerance_m=tolerance_m,
                              timeout_s=timeout_s, logger=None if logger is None else Shifted(logger, clock_s),
                              noise=noise)
            clock_s += float(done.t_s[-1]) + 0.5
            reaches.append(done)
            if progress is not None:
                progress(1)
        out.append(reaches)
    return out, clock_s


def star_reach(world, controller, start_q: np.ndarray, target: np.ndarray, k: int, r: int, *, tolerance_m: float,
               timeout_s: float, logger=None,
               noise: Callable[[int, int], np.random.Generator] | None = None) -> Reach:
    """Repetition `r` of the reach to target `k` of the star, from rest at `start_q`, on its own
    camera-noise stream, logged as `reach.task_reach` logs a reach."""
    if noise is not None:
        world.rng = noise(k, r)
    return task_reach(world, controller, start_q, target, {"direction": k, "repetition": r}, tolerance_m=tolerance_m,
                      timeout_s=timeout_s, logger=logger)


def summarise(reaches: list[list[Reach]]) -> dict:
    """Per direction: success rate, mean max deviation (m), mean execution time (s, reached only),
    and where along the path the largest deviation lies; plus the means over directions."""
    rows = []
    for per_dir in reaches:
        ok = [r for r in per_dir if r.reached]
        rows.append({
            "success": len(ok) / len(per_dir),
            "max_deviation_m": float(np.mean([r.max_deviation_m() for r in per_dir])),
            "execution_time_s": float(np.mean([r.duration_s for r in ok])) if ok else float("nan"),
            "where_max_deviation": float(np.mean([r.where_max_deviation() for r in per_dir])),
        })
    return {"per_direction": rows, "mean": {key: _mean_of_finite([row[key] for row in rows]) for key in rows[0]}}


def _mean_of_finite(values: list[float]) -> float:
    """Mean over the values that exist (a direction never reached has no execution time); NaN if none."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")
