"""The figures the README's result tables quote, read from a test stage's metrics.json, and how far
two sets of them may differ (docs/reproducibility.md).

`headline` picks, per condition, the figures a reader compares: the radial test's mean max
deviation, execution time and success rate, and the cerebellum's share of the ideal model's gain;
the deformable test's targets reached and mean final error. `spread` summarises the same figures
over several seeds (mean and sample sd), and `outside_band` says which figures of one run lie
outside the prediction interval those seeds give for a new draw: the natural scale of "the same
result" for a stochastic experiment whose numbers move with every change of package.
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping

TASKS = ("radial", "deformable")


def headline(task: str, metrics: Mapping) -> dict[str, float]:
    """The headline figures of one test stage's metrics.json, flat (``"DM+CB.max_deviation_m"``)."""
    if task not in TASKS:
        raise ValueError(f"no headline figures for task {task!r} (expected one of {', '.join(TASKS)})")
    out: dict[str, float] = {}
    for label, cond in metrics["conditions"].items():
        if task == "radial":
            mean = cond["mean"]
            for key in ("max_deviation_m", "execution_time_s", "success"):
                out[f"{label}.{key}"] = _num(mean.get(key))
        else:
            out[f"{label}.reached"] = float(cond["reached"])
            out[f"{label}.final_error_m"] = _num(cond["mean"].get("final_error_m"))
    if task == "radial" and "share_of_ideal" in metrics:
        out["share_of_ideal.max_deviation"] = _num(metrics["share_of_ideal"].get("max_deviation"))
    return out


def spread(runs: Iterable[Mapping[str, float]]) -> dict[str, dict[str, float]]:
    """Mean and sample standard deviation of each headline figure over several runs (seeds)."""
    runs = list(runs)
    out: dict[str, dict[str, float]] = {}
    for key in sorted(set().union(*(r.keys() for r in runs)) if runs else ()):
        xs = [r[key] for r in runs if key in r and math.isfinite(r[key])]
        if not xs:
            continue
        m = sum(xs) / len(xs)
        sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
        out[key] = {"mean": m, "sd": sd, "n": len(xs)}
    return out


FLOORS = {".success": 2 / 80, ".reached": 1.0}
"""The least band of a counted figure, by its name's ending: two reaches of the radial test's 80,
one target of the deformable test's 10 (a count that never varied over the seeds has sd 0, and a
band of 0 would fail on the first reach that goes otherwise)."""


def outside_band(figures: Mapping[str, float], spread_: Mapping[str, dict], k: float = 3.0) -> list[str]:
    """The figures of one run that lie outside the seeds' prediction interval, one line each.

    Each figure of `spread_` (`spread` over n seeds: mean m, sd s) bounds a new draw at
    m ± k·s·√(1 + 1/n), widened to `FLOORS` for counts: where a change of package acts like a change
    of seed, a run lands inside with probability ≈ 99.7 % per figure at k = 3 (normal draws). A
    figure the spread has and the run lacks, or has as NaN, counts as outside.
    """
    out = []
    for key, st in sorted(spread_.items()):
        got = figures.get(key, math.nan)
        band = k * st["sd"] * math.sqrt(1 + 1 / max(st["n"], 1))
        band = max(band, next((f for end, f in FLOORS.items() if key.endswith(end)), 0.0))
        if not math.isfinite(got) or abs(got - st["mean"]) > band * (1 + 1e-9):
            out.append(f"{key}: {got:.4g}, outside the seeds' {st['mean']:.4g} ± {band:.3g} "
                       f"({k:g} sd·√(1 + 1/n), n = {st['n']})")
    return out


def _num(x) -> float:
    return math.nan if x is None else float(x)
