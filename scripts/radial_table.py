"""The README's radial tables from finished runs: one row per radial test run under a runs folder
(seed, dead time, cell lesions read from each run's resolved config), every condition's mean max
deviation and execution time, the cerebellum against its lesion and against DM alone (how much
smaller or shorter, and in how many directions), its share of the ideal model's gain, how far its
prediction leads the sensed velocity, and the PC–DCN partner correlation.

    python scripts/radial_table.py runs/radial
    python scripts/radial_table.py runs/radial --bound

`--bound` judges the ideal forward model by the same bars instead: how much straighter and faster
it is than the lesion and than DM alone (and in how many directions), and how far the spiking
network's deviation lies above the ideal model's (DM + CB / ideal − 1: what freezing PF plasticity
would cost were a perfect cerebellar cortex to bring the network to the ideal model). A bar the
ideal model misses is one that a model as good as it does not meet in this loop.

Nothing is recomputed from trajectories: every figure is read from metrics.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from neurocb.analysis.tables import condition_cell
from neurocb.protocols.evaluate import both_figures


def _versus(share: dict, key: str, a: str, b: str) -> str:
    """How much smaller `b` is than `a` (a fraction of `a`), and in how many directions."""
    x, y = share[key][a], share[key][b]
    if x is None or y is None or x != x or y != y:
        return "–"
    return f"{100 * (1 - y / x):+.0f} % ({share[key]['directions_better']})"


def _both(share: dict, a: str, b: str) -> str:
    """`b` against `a` on both of the paper's figures (`evaluate.both_figures`' layout)."""
    return f"{_versus(share, 'max_deviation', a, b)} / {_versus(share, 'execution_time', a, b)}"


def bound(found: list) -> None:
    print("| seed | dead time | ideal model | ideal vs lesioned: deviation / time (directions) "
          "| ideal vs DM: deviation / time (directions) | DM + CB's deviation above the ideal model's |")
    print("|---" * 6 + "|")
    for _, cfg, m in found:
        c = m["conditions"]
        if not {"ideal model", "CB lesioned"} <= c.keys():
            continue
        excess = 100 * (c["DM+CB"]["mean"]["max_deviation_m"] / c["ideal model"]["mean"]["max_deviation_m"] - 1)
        print(f"| {cfg['seed']} | {cfg['robot']['sensors']['dead_time_cycles']} | {condition_cell(c['ideal model']['mean'])} | "
              f"{_both(both_figures(c['CB lesioned'], c['ideal model']), 'dm', 'dmcb')} | "
              f"{_both(both_figures(c['DM'], c['ideal model']), 'dm', 'dmcb')} | {excess:+.0f} % |")


def rows(root: Path):
    for metrics_file in sorted(root.glob("*-radial/metrics.json")):
        run = metrics_file.parent
        m = json.loads(metrics_file.read_text())
        cfg = yaml.safe_load((run / "config.yaml").read_text())
        yield run, cfg, m


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("root", type=Path, help="an experiment's runs folder, e.g. runs/radial")
    parser.add_argument("--bound", action="store_true",
                        help="judge the ideal forward model by the same bars")
    args = parser.parse_args()
    found = list(rows(args.root))
    if not found:
        raise SystemExit(f"{args.root}: no finished radial test runs (*-radial/metrics.json)")
    if args.bound:
        return bound(found)
    labels = list(found[0][2]["conditions"])
    print("| seed | dead time | " + " | ".join(labels) + " | DM + CB vs lesioned: deviation / time (directions) "
          "| DM + CB vs DM: deviation / time (directions) | share of ideal (deviation, time) | lead / τ (cycles) "
          "| PC–DCN r |")
    print("|---" * (len(labels) + 7) + "|")
    for run, cfg, m in found:
        c = m["conditions"]
        share, imp, soi = m.get("cerebellum_share"), m["improvement"], m.get("share_of_ideal") or {}
        les = _both(share, "lesioned", "intact") if share else "–"
        dm = _both(imp, "dm", "dmcb")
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
