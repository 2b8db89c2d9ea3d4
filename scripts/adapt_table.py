"""The adaptation experiment's tables (docs/adaptation.md, "Results") from finished runs: the
newest adapt test per seed and perturbation kind under a runs folder.

    python scripts/adapt_table.py runs/adapt

Prints, in Markdown:

1. per seed, the figures the cortex is judged by (`pose_rotation` runs): the intact network's
   recovery beside the same network with its parallel fibres, or all its plasticity, frozen at
   onset and the ideal adaptive model; how much straighter intact ends the perturbation than PF
   frozen; the aftereffects; savings; and, where a `kind: none` run of the same seed exists, its
   perturbation-block mean against PF frozen (the control: nothing to learn);
2. per kind (`pose_rotation` first, `none` last), the learning curves per pass, means over the seeds ± their standard error: the
   intact network's gain over each frozen network reach by reach (`gain_by_pass`, mm; > 0:
   intact straighter) and every condition's mean prediction error (`by_pass`, units of s_ref);
3. the trained network's layer checks per seed.

Nothing is recomputed from trajectories: every figure is read from metrics.json.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import yaml

PF, ALL, IDEAL = "PF frozen at onset", "all plasticity frozen at onset", "ideal adaptive"


def newest_runs(root: Path) -> dict[tuple[str, int], dict]:
    """(perturbation kind, seed) → the newest completed adapt test's metrics.json."""
    out = {}
    for run in sorted(root.glob("*-adapt")):
        metrics, config = run / "metrics.json", run / "config.yaml"
        if not metrics.is_file() or not config.is_file():
            continue
        m = json.loads(metrics.read_text())
        if "by_pass" not in next(iter(m["conditions"].values())):
            continue
        out[(m["perturbation"]["kind"], int(yaml.safe_load(config.read_text())["seed"]))] = m
    return out


def num(x, scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x * scale:.{digits}f}{unit}"


def bars(runs: dict) -> list[str]:
    lines = ["| seed | recovery: intact / PF frozen / all frozen / ideal | end straighter than PF frozen | "
             "aftereffect intact / PF frozen (mm) | savings | share of ideal recovery | none: mean vs PF frozen |",
             "|---|---|---|---|---|---|---|"]
    for (kind, seed), m in sorted(runs.items()):
        if kind != "pose_rotation":
            continue
        s = {label: c["summary"] for label, c in m["conditions"].items()}
        c, none = m["comparison"], runs.get(("none", seed), {}).get("comparison", {})
        recovery = " / ".join(num(s.get(k, {}).get("recovery")) for k in ("DM+CB", PF, ALL, IDEAL))
        lines.append(f"| {seed} | {recovery} | {num(c.get('end_straighter_than_pf_frozen'), 100, 0, ' %')} | "
                     f"{num(s['DM+CB']['aftereffect_m'], 1e3, 1)} / {num(s.get(PF, {}).get('aftereffect_m'), 1e3, 1)} | "
                     f"{num(s['DM+CB']['savings_ratio'])} | {num(c.get('recovery_share_of_ideal'))} | "
                     f"{num(none.get('perturbation_mean_vs_pf_frozen'), 100, 0, ' %')} |")
    return lines


def mean_se(rows: list[list[float | None]], signed: bool = False) -> list[str]:
    a = np.array([[np.nan if v is None else v for v in r] for r in rows], float)
    m = np.nanmean(a, axis=0)
    se = np.nanstd(a, axis=0, ddof=1) / np.sqrt(len(a)) if len(a) > 1 else np.zeros(a.shape[1])
    return [f"{x:{'+' if signed else ''}.2f} ± {e:.2f}" for x, e in zip(m, se)]


def curves(runs: dict, kind: str) -> list[str]:
    chosen = [m for (k, _), m in sorted(runs.items()) if k == kind]
    if not chosen:
        return []
    seeds = sorted(s for k, s in runs if k == kind)
    first = chosen[0]["conditions"]["DM+CB"]["by_pass"]
    names = [f"{r['block']} {r['pass'] + 1}" for r in first]
    lines = [f"**{kind}**, seeds {', '.join(map(str, seeds))}: mean over seeds ± standard error", "",
             "| per pass | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|"]
    for label in (PF, ALL):
        rows = [[None if r["gain_m"] is None else r["gain_m"] * 1e3 for r in m["comparison"]["gain_by_pass"][label]]
                for m in chosen if label in m["comparison"].get("gain_by_pass", {})]
        if rows:
            lines.append(f"| intact's gain over {label} (mm) | " + " | ".join(mean_se(rows, signed=True)) + " |")
    for label in chosen[0]["conditions"]:
        rows = [[r["prediction_error_rms"] for r in m["conditions"][label]["by_pass"]] for m in chosen if label in m["conditions"]]
        lines.append(f"| prediction error, {label} | " + " | ".join(mean_se(rows)) + " |")
    rows = [[r["max_deviation_m"] * 1e3 for r in m["conditions"]["DM+CB"]["by_pass"]] for m in chosen]
    lines.append("| deviation, DM+CB (mm) | " + " | ".join(mean_se(rows)) + " |")
    return lines


def layers(runs: dict) -> list[str]:
    keys = ("gc_active_fraction", "pc_gain_hz_per_mv_ms", "pc_gain_residual_hz", "pc_rate_monotonic", "io_rate_hz",
            "dcn_modulation_by_pc")
    lines = ["| seed | GC active | PC gain (Hz per mV/ms) | PC residual (Hz) | monotonic | IO (Hz) | DCN modulation by PC |",
             "|---|---|---|---|---|---|---|"]
    for (kind, seed), m in sorted(runs.items()):
        checks = m.get("layer_checks") or {}
        if kind != "pose_rotation" or not checks:
            continue
        cells = [f"{100 * checks['gc_active_fraction']:.1f} %"] + [
            str(checks[k]) if isinstance(checks[k], bool) else num(checks[k], 1, 2) for k in keys[1:]]
        lines.append(f"| {seed} | " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("root", type=Path, help="the adapt experiment's runs folder, e.g. runs/adapt")
    args = parser.parse_args()
    runs = newest_runs(args.root)
    if not runs:
        raise SystemExit(f"{args.root}: no finished adapt test (neurocb eval adapt --runs-dir …) with per-pass curves")
    kinds = sorted({kind for kind, _ in runs}, key=lambda k: (k != "pose_rotation", k == "none", k))
    for block in (bars(runs), *(curves(runs, kind) for kind in kinds), layers(runs)):
        if block:
            print("\n".join(block) + "\n")


if __name__ == "__main__":
    main()
