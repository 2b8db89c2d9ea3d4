"""The README's deformable table from finished runs: one row per deformable test run under a runs
folder (its seed read from the resolved config), each condition's targets reached and mean final
error (the camera's centroid; the cord's points' mean in brackets), mean time to reach and mean
path length, with the paper's figures in the last row.

    python scripts/deformable_table.py runs/deformable

Nothing is recomputed: every figure is read from metrics.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml


def cell(summary: dict) -> str:
    m = summary["mean"]
    time = "–" if m["time_s"] is None or m["time_s"] != m["time_s"] else f"{m['time_s']:.2f} s"  # none reached: null
    return (f"{summary['reached']}/{summary['targets']}, {1e3 * m['final_error_m']:.1f} mm "
            f"({1e3 * m['final_error_true_m']:.1f}) / {time} / {1e3 * m['path_length_m']:.0f} mm")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("root", type=Path, help="a runs folder's deformable/ directory")
    args = parser.parse_args()
    found = []
    for metrics_file in sorted(args.root.glob("*-deformable/metrics.json")):
        m = json.loads(metrics_file.read_text())
        if json.loads((metrics_file.parent / "run.json").read_text()).get("status") != "completed":
            continue
        seed = yaml.safe_load((metrics_file.parent / "config.yaml").read_text())["seed"]
        found.append((seed, m))
    if not found:
        raise SystemExit(f"{args.root}: no completed deformable test run")
    labels = list(found[0][1]["conditions"])
    print("| seed | " + " | ".join(labels) + " |")
    print("|---|" + "---|" * len(labels))
    for seed, m in sorted(found, key=lambda sm: sm[0]):
        print(f"| {seed} | " + " | ".join(cell(m["conditions"][c]) if c in m["conditions"] else "–" for c in labels) + " |")
    paper = found[0][1]["paper"]
    print("| paper | " + " | ".join(f"{paper[c]['reached']}/{paper[c]['targets']}, {paper[c]['reading']}" if c in paper
                                     else "–" for c in labels) + " |")


if __name__ == "__main__":
    main()
