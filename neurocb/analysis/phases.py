"""The reaches of an experiment stage's log, each with its phase (docs/model.md §10).

A test's log marks every reach with a ``/protocol/phase`` event (its condition, direction,
repetition and target); a training stage's reaches are its network's recorded spans
(`rates.recorded_spans`: it ran once per reach, in the order of its metrics.json ``trials``), with
the targets its phase events give (logs from before they were written: the radial star's). Figures are drawn per phase from these: the test per condition, the training at its
start, middle and end (the first, middle and last repetition of every direction).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..runs import read_topic


@dataclass(frozen=True)
class Reach:
    """One reach in a run's log: its phase (a condition, or the part of training), direction
    index (with `numbered`, the index of a target in a sequence: the deformable task's),
    repetition, log-time span ``[start_s, end_s]`` and target ``(x, y)`` in m."""

    phase: str
    direction: int
    repetition: int
    start_s: float
    end_s: float
    target_m: tuple[float, float]
    numbered: bool = False


def _star(config: dict) -> np.ndarray:
    from ..protocols.radial import star

    centre = np.asarray(config["robot"]["workspace"]["centre_m"], dtype=np.float64)
    return star(centre, float(config["radial"]["radius_m"]), int(config["radial"]["directions"]))


def radial_test_reaches(log: Path, ee_times: np.ndarray) -> list[Reach]:
    """Every reach a test logged, its end the last ``/arm/ee`` pose before the next begins (a
    deformable test's targets, visited one after another, count as its directions)."""
    events = [(t, m) for t, m in read_topic(log, "/protocol/phase") if "direction" in m or "target" in m]
    out = []
    for i, (t, m) in enumerate(events):
        nxt = events[i + 1][0] if i + 1 < len(events) else np.inf
        poses = ee_times[(ee_times >= t) & (ee_times < nxt)]
        end = float(poses[-1]) if poses.size else float(t)
        target = m.get("target_m") or [np.nan, np.nan]
        out.append(Reach(str(m["phase"]), int(m.get("direction", m.get("target"))), int(m.get("repetition", 0)), float(t), end,
                         (float(target[0]), float(target[1])), numbered="direction" not in m))
    return out


def training_reaches(run_dir: Path, spans: np.ndarray) -> list[Reach]:
    """A training stage's reaches from its spans and metrics.json ``trials``, labelled by the part
    of training their repetition falls in (start: the first, end: the last, middle: the middle one;
    the others are "training")."""
    import yaml

    trials = json.loads((run_dir / "metrics.json").read_text())["trials"]
    if len(trials) != len(spans):
        raise ValueError(f"{run_dir}: {len(trials)} training trials in metrics.json but the network ran "
                         f"{len(spans)} times in log.mcap")
    logged = [m["target_m"] for _, m in read_topic(run_dir / "log.mcap", "/protocol/phase") if "target_m" in m]
    if len(logged) == len(trials):
        targets = logged
    else:
        star = _star(yaml.safe_load((run_dir / "config.yaml").read_text(encoding="utf-8")))
        targets = [star[t["direction"]] for t in trials]
    reps = 1 + max(t["repetition"] for t in trials)
    names = {0: "training start", reps // 2: "training middle", reps - 1: "training end"}
    return [Reach(names.get(t["repetition"], "training"), int(t["direction"]), int(t["repetition"]),
                  float(s[0]), float(s[1]), (float(target[0]), float(target[1])))
            for t, s, target in zip(trials, spans, targets)]


def phase_order(reaches: Sequence[Reach]) -> list[str]:
    """The phases in the order they first occur, "training" (between the named parts) left out."""
    return [p for p in dict.fromkeys(r.phase for r in reaches) if p != "training"]
