"""A sweep of one config field over values: the whole radial experiment at each value, every
stage cached as usual, and one table of each condition's figures against the swept value
(`neurocb eval radial --sweep FIELD=V1,V2,...`; e.g. the camera's dead time, docs/cerebellum.md).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import yaml


def parse_sweep(text: str) -> tuple[str, list[str]]:
    """`field.path=v1,v2,...` → (field path, [value texts]); a clear error otherwise."""
    field, sep, values = text.partition("=")
    items = [v.strip() for v in values.split(",") if v.strip()]
    if not sep or not field.strip() or not items:
        raise ValueError(f"--sweep {text!r}: expected FIELD=V1,V2,... (e.g. robot.sensors.dead_time_cycles=1,2,4)")
    twice = sorted({v for v in items if items.count(v) > 1})
    if twice:
        raise ValueError(f"--sweep {text!r}: {', '.join(twice)} given twice; each value is one point of the sweep")
    return field.strip(), items


def point_row(value, metrics: dict) -> dict:
    """What the sweep table keeps of one point's radial metrics: per condition the mean max
    deviation (m), mean execution time (s) and success rate."""
    row = {"value": value, "conditions": {}}
    for label, summary in metrics["conditions"].items():
        mean = summary["mean"]
        row["conditions"][label] = {"max_deviation_m": mean["max_deviation_m"],
                                    "execution_time_s": mean["execution_time_s"], "success": mean["success"]}
    row["share_of_ideal"] = metrics.get("share_of_ideal")
    row["latency_cycles"] = metrics.get("control_law", {}).get("latency_cycles")
    return row


def run_sweep(field: str, values: list[str], radial_for: Callable[[str], Path]) -> list[dict]:
    """`radial_for(override)` runs (or reuses) the radial stage with `field=value` set and returns
    its run directory; one row per value, in the order given, naming its run (a folder beside the
    sweep's own, so that the runs folder can move)."""
    rows = []
    for text in values:
        run_dir = radial_for(f"{field}={text}")
        metrics = json.loads((run_dir / "metrics.json").read_text())
        row = point_row(yaml.safe_load(text), metrics)
        row["run"] = run_dir.name
        rows.append(row)
    return rows
