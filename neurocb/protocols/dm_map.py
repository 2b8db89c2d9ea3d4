"""An independent check of DM's learned map (issue 4): where does its q̇ actually move the arm?

Over a grid of joint configurations inside the task ranges and a fan of desired directions v*,
the DM's decoded q̇ is pushed through the arm's true Jacobian — computed by MuJoCo at that pose,
outside the model — and the produced Cartesian direction J·q̇ is compared with v*.
"""

from __future__ import annotations

import numpy as np


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Unsigned angle between two plane vectors (degrees); 180 if either is zero."""
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    if na == 0 or nb == 0:
        return 180.0
    return float(np.degrees(np.arccos(np.clip(a @ b / (na * nb), -1.0, 1.0))))


def map_error(dm, world, *, grid: int = 4, directions: int = 8, settle_windows: int = 1,
              inset: float = 0.15) -> dict:
    """Angular error of DM over `grid` × `grid` poses (inset from the range ends) × `directions`.

    Each command is preceded by `settle_windows` windows with the same input so the network's
    state reflects it (as in closed-loop control, where v* changes slowly). Returns the errors
    (degrees) with summary statistics, and the produced speed relative to DM's reference speed.
    """
    lo, hi = world.ranges_rad[:, 0], world.ranges_rad[:, 1]
    fractions = np.linspace(inset, 1.0 - inset, grid)
    angles = np.arange(directions) * (2 * np.pi / directions)
    errors = np.empty((grid, grid, directions))
    speed = np.empty_like(errors)
    for i, a in enumerate(fractions):
        for j, b in enumerate(fractions):
            q = lo + (hi - lo) * np.array([a, b])
            world.reset(q)
            J = world.jacobian()
            for k, ang in enumerate(angles):
                v = np.array([np.cos(ang), np.sin(ang)])
                for _ in range(settle_windows):
                    dm.command(q, v)
                produced = J @ dm.command(q, v)
                errors[i, j, k] = angle_deg(produced, v)
                speed[i, j, k] = np.linalg.norm(produced) / dm.cfg.reference_speed_m_s
    return {
        "mean_deg": float(errors.mean()),
        "median_deg": float(np.median(errors)),
        "p90_deg": float(np.percentile(errors, 90)),
        "within_90_deg": float((errors < 90).mean()),
        "per_direction_deg": errors.mean(axis=(0, 1)).tolist(),
        "speed_ratio_median": float(np.median(speed)),
        "errors_deg": errors,
    }
