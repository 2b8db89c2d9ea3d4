"""The README's radial tables from finished runs: one row per radial test run under a runs folder
(seed, dead time, cell lesions read from each run's resolved config), every condition's mean max
deviation and execution time, the cerebellum against its lesion and against DM alone (how much
smaller or shorter, and in how many directions), its share of the ideal model's gain, how far its
prediction leads the sensed velocity, and the PC–DCN partner correlation.

    python scripts/radial_table.py runs/radial [--by seed|dead_time|lesions]

Nothing is recomputed: every figure is read from metrics.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from neurocb.analysis.tables import condition_cell


def _versus(share: dict, key: str, a: str, b: str) -> str:
    """How much smaller `b` is than `a` (a fraction of `a`), and in how many directions."""
    x, y = share[key][a], share[key][b]
    if x is None or y is None or x != x or y != y:
        return "–"
    return f"{100 * (1 - y / x):+.0f} % ({share[key]['directions_better']})"


def rows(root: Path):
    for metrics_file in sorted(root.glob("*-radial/metrics.json")):
        run = metrics_file.parent
        m = json.loads(metrics_file.read_text())
        cfg = yaml.safe_load((run / "config.yaml").read_text())
        yield run, cfg, m


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("root", type=Path, help="an experiment's runs folder, e.g. runs/radial")
    args = parser.parse_args()
    found = list(rows(args.root))
    if not found:
        raise SystemExit(f"{args.root}: no finished radial test runs (*-radial/metrics.json)")
    labels = list(found[0][2]["conditions"])
    print("| seed | dead time | " + " | ".join(labels) + " | DM + CB vs lesioned: deviation / time (directions) "
          "| DM + CB vs DM: deviation / time (directions) | share of ideal (deviation, time) | lead / τ (cycles) "
          "| PC–DCN r |")
    print("|---" * (len(labels) + 7) + "|")
    for run, cfg, m in found:
        c = m["conditions"]
        share, imp, soi = m.get("cerebellum_share"), m["improvement"], m.get("share_of_ideal") or {}
        les = (f"{_versus(share, 'max_deviation', 'lesioned', 'intact')} / "
               f"{_versus(share, 'execution_time', 'lesioned', 'intact')}") if share else "–"
        dm = f"{_versus(imp, 'max_deviation', 'dm', 'dmcb')} / {_versus(imp, 'execution_time', 'dm', 'dmcb')}"
        fmt = lambda x: "–" if x is None else f"{x:.2f}"  # noqa: E731
        lead = (m.get("prediction_lead") or {}).get("DM+CB")
        corr = (m.get("pc_dcn_correlation") or {}).get("test") or {}
        print(f"| {cfg['seed']} | {cfg['robot']['sensors']['dead_time_cycles']} | "
              + " | ".join(condition_cell(c[label]["mean"]) if label in c else "–" for label in labels)
              + f" | {les} | {dm} | {fmt(soi.get('max_deviation'))}, {fmt(soi.get('execution_time'))} | "
              f"{lead['peak_lag_cycles'] if lead else '–'} / {m.get('prediction_delay_cycles', '–')} | "
              f"{fmt(corr.get('mean'))} |")
        for name, cmp in (m.get("cell_lesions") or {}).items():
            dev = cmp["max_deviation"]
            print(f"|  | {name} | {condition_cell(c[name]['mean'])} | deviation {100 * (dev['lesion'] / dev['intact'] - 1):+.0f} % against "
                  f"the intact network |" + " |" * (len(labels) + 4))


if __name__ == "__main__":
    main()
