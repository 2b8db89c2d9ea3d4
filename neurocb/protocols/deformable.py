"""The deformable-object task of docs/model.md §10: servo the hanging cord's centroid, as the camera
sees it, to targets drawn from its own reachable set, visited one after another.

The reachable set is measured, not assumed: it is the set of centroids the camera saw during
motor babbling over the whole joint ranges (`reachable_points`). A target is a babbling sample
with samples around it in every direction (so it lies inside the set, not on its edge); a set of
targets is drawn at random, each at least `min_spacing_m` from the others, a new set per seed
and use (`draw_targets`). Where the set cannot hold that many targets that far apart, the draw
fails and says how far apart it can hold them (`TargetSpacingError`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .reach import Reach, Shifted, task_reach

SECTORS = 8
"""Directions around a candidate target in which babbling samples must lie (`reachable_points`)."""


class TargetSpacingError(ValueError):
    """The reachable set cannot hold the targets asked for at the spacing asked for."""


def reachable_points(x: np.ndarray, seen: np.ndarray, margin_m: float) -> np.ndarray:
    """The babbling samples `x` (seen by the camera) around which other seen samples lie within
    `margin_m` in each of `SECTORS` directions: points inside the set the centroid was seen to
    reach, at least about `margin_m` from its edge."""
    points = np.asarray(x, float)[np.asarray(seen, bool)]
    if len(points) == 0:
        return points.reshape(0, 2)
    candidates = points
    keep = np.zeros(len(candidates), bool)
    for start in range(0, len(candidates), 256):
        c = candidates[start:start + 256]
        d = points[None, :, :] - c[:, None, :]
        r = np.hypot(d[..., 0], d[..., 1])
        sector = np.floor((np.arctan2(d[..., 1], d[..., 0]) + np.pi) / (2 * np.pi) * SECTORS).astype(int) % SECTORS
        near = (r > 0) & (r <= margin_m)
        covered = np.zeros((len(c), SECTORS), bool)
        rows, cols = np.nonzero(near)
        covered[rows, sector[rows, cols]] = True
        keep[start:start + 256] = covered.all(axis=1)
    return candidates[keep]


def widest_spacing(points: np.ndarray, n: int, rng: np.random.Generator, starts: int = 50) -> float:
    """The largest smallest distance between `n` of `points` that greedy farthest-point selection
    finds, started from each of `starts` random points and from the point farthest from each:
    how far apart the set can hold n targets, to within a factor 2 (farthest-point selection is
    a 2-approximation: no n of the points are more than twice this far apart)."""
    points = np.asarray(points, float)
    if len(points) < n:
        return 0.0
    best = 0.0
    for seed in rng.choice(len(points), size=min(starts, len(points)), replace=False):
        for first in (int(seed), int(np.argmax(np.linalg.norm(points - points[seed], axis=1)))):
            chosen = [first]
            d = np.linalg.norm(points - points[first], axis=1)
            for _ in range(n - 1):
                k = int(np.argmax(d))
                chosen.append(k)
                d = np.minimum(d, np.linalg.norm(points - points[k], axis=1))
            sel = points[chosen]
            best = max(best, float(np.linalg.norm(sel[:, None] - sel[None], axis=-1)[np.triu_indices(n, 1)].min()))
    return best


def draw_targets(points: np.ndarray, n: int, min_spacing_m: float, rng: np.random.Generator,
                 tries: int = 200) -> np.ndarray:
    """`n` of `points` in random order, each at least `min_spacing_m` from every other: the first
    of `tries` random greedy passes that finds n. Raises `TargetSpacingError` naming the widest
    spacing found for n and its bound (`widest_spacing`) when none does."""
    points = np.asarray(points, float)
    for _ in range(tries):
        chosen: list[np.ndarray] = []
        for k in rng.permutation(len(points)):
            if all(np.linalg.norm(points[k] - c) >= min_spacing_m for c in chosen):
                chosen.append(points[k])
                if len(chosen) == n:
                    return np.array(chosen)
    lo, hi = points.min(axis=0) if len(points) else (0, 0), points.max(axis=0) if len(points) else (0, 0)
    size = np.asarray(hi) - np.asarray(lo)
    w = widest_spacing(points, n, rng)
    raise TargetSpacingError(
        f"the centroid's reachable set ({len(points)} interior babbling points spanning "
        f"{size[0] * 1e3:.0f} x {size[1] * 1e3:.0f} mm) holds {n} targets about {w * 1e3:.1f} mm apart at "
        f"best found (and never more than {2 * w * 1e3:.1f} mm), not {min_spacing_m * 1e3:.1f} mm "
        f"(deformable.min_spacing_m, deformable.targets)")


def run_sequence(world, controller, start_q: np.ndarray, targets: np.ndarray, *, tolerance_m: float,
                 timeout_s: float, logger=None, clock_s: float = 0.0,
                 progress: Callable[[int], None] | None = None,
                 on_reach: Callable[[float], None] | None = None,
                 noise: Callable[[int], np.random.Generator] | None = None) -> tuple[list[Reach], float]:
    """Visit `targets` one after another, the first from rest at `start_q`, each next one from
    wherever the last reach ended (reached, or timed out). Returns the reaches and the log clock
    after them (`radial.run_star`'s conventions: logged times run on from `clock_s`, `on_reach`
    hears each reach's start, `noise(k)` is target k's camera-noise stream)."""
    out: list[Reach] = []
    for k, target in enumerate(targets):
        if on_reach is not None:
            on_reach(clock_s)
        if noise is not None:
            world.rng = noise(k)
        log = None if logger is None else Shifted(logger, clock_s)
        done = task_reach(world, controller, start_q if k == 0 else None, target, {"target": k},
                          tolerance_m=tolerance_m, timeout_s=timeout_s, logger=log, after=out[-1] if out else None)
        clock_s += float(done.t_s[-1])
        out.append(done)
        if progress is not None:
            progress(1)
    return out, clock_s + 0.5


def target_row(r: Reach) -> dict:
    """One target's figures: reached, final centroid error as the camera saw it and as the
    cord's points put it, time to reach (NaN if never), length of the true centroid's path."""
    return {"target_m": r.target.tolist(), "reached": bool(r.reached),
            "final_error_m": float(np.linalg.norm(r.x_seen[-1] - r.target)),
            "final_error_true_m": float(np.linalg.norm(r.x_true[-1] - r.target)),
            "time_s": r.duration_s,
            "path_length_m": float(np.linalg.norm(np.diff(r.x_true, axis=0), axis=1).sum())}


def summarise(reaches: list[Reach]) -> dict:
    """Per target (`target_row`) and over the targets: how many reached, mean final errors,
    mean time (reached only), mean path length."""
    rows = [target_row(r) for r in reaches]
    times = [row["time_s"] for row in rows if np.isfinite(row["time_s"])]
    return {"per_target": rows,
            "reached": int(sum(row["reached"] for row in rows)), "targets": len(rows),
            "mean": {"final_error_m": float(np.mean([row["final_error_m"] for row in rows])),
                     "final_error_true_m": float(np.mean([row["final_error_true_m"] for row in rows])),
                     "time_s": float(np.mean(times)) if times else float("nan"),
                     "path_length_m": float(np.mean([row["path_length_m"] for row in rows]))}}
