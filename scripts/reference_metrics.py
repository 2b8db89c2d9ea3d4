"""Regenerate tests/data/reference/ from finished runs of the shipped experiments (docs/reproducibility.md).

    python scripts/reference_metrics.py runs            # after `neurocb eval radial --set seed=N`
                                                        # (N = 0..4) and `neurocb eval deformable
                                                        # --set seed=N` (N = 0..2) into runs/

For each task it takes, per seed, the newest completed test stage whose resolved config is the
shipped experiment's with that seed and nothing else changed, and writes:

- ``radial.json`` / ``deformable.json``: seed 0's metrics.json as the run wrote it (what
  tests/test_reference.py compares a fresh run with, exactly under the same package set);
- ``spread.json``: the package set, Python, CPU (as LLVM names it), Mesa and commit those runs
  were made with, and per task the seeds used and each headline figure's mean and sd over them
  (`neurocb.analysis.headline`), the band a run under other package versions is held to.

Every run must come from the same package set, machine and clean commit (the provenance in its
run.json); runs of a dirty checkout are refused unless ``--allow-dirty``.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from pathlib import Path

from neurocb.analysis.headline import headline, spread
from neurocb.config import dump_yaml
from neurocb.optimise.overlay import load_experiment

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = {"radial": (ROOT / "experiments" / "radial.yaml", "radial", range(5)),
               "deformable": (ROOT / "experiments" / "deformable.yaml", "deformable", range(3))}


def shipped_runs(runs: Path, task: str) -> dict[int, Path]:
    """Seed → the newest completed test-stage run of the shipped experiment at that seed."""
    path, stage, seeds = EXPERIMENTS[task]
    wanted = {seed: dump_yaml(load_experiment(path, overrides=[f"seed={seed}"])) for seed in seeds}
    found: dict[int, Path] = {}
    exp_name = load_experiment(path).name
    for run in sorted((runs / exp_name).glob(f"*-{stage}")):
        try:
            status = json.loads((run / "run.json").read_text())["status"]
            text = (run / "config.yaml").read_text()
        except (OSError, ValueError, KeyError):
            continue
        if status != "completed" or not (run / "metrics.json").is_file():
            continue
        for seed, config in wanted.items():
            if text == config:
                found[seed] = run
    return found


def provenance(run: Path) -> dict:
    """What a run was made with, as tests/test_reference.py compares it."""
    made = json.loads((run / "run.json").read_text())
    return {"python": made["python"], "versions": made["versions"], "cpu_llvm": made["cpu"].get("llvm_name"),
            "mesa": made.get("mesa"), "git": made["git"]["commit"], "dirty": made["git"]["dirty"]}


def _finite(x):
    """NaN and ±inf as null, so that spread.json is strict JSON."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_finite(v) for v in x]
    return x


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", type=Path, help="runs folder holding the shipped experiments' seed runs")
    ap.add_argument("--out", type=Path, default=ROOT / "tests" / "data" / "reference")
    ap.add_argument("--allow-dirty", action="store_true", help="accept runs of a checkout with uncommitted changes")
    args = ap.parse_args()
    out = {"tasks": {}}
    made: dict[str, dict] = {}
    args.out.mkdir(parents=True, exist_ok=True)
    for task in EXPERIMENTS:
        found = shipped_runs(args.runs, task)
        missing = [s for s in EXPERIMENTS[task][2] if s not in found]
        if missing:
            print(f"error: {args.runs}: no completed {task} run of the shipped experiment for seed(s) "
                  f"{', '.join(map(str, missing))} (neurocb eval {task} --set seed=N)", file=sys.stderr)
            return 1
        for seed, run in found.items():
            made[f"{task} seed {seed} ({run.name})"] = provenance(run)
        shutil.copyfile(found[0] / "metrics.json", args.out / f"{task}.json")
        figures = {s: headline(task, json.loads((r / "metrics.json").read_text())) for s, r in found.items()}
        out["tasks"][task] = {"seeds": sorted(found), "runs": {s: r.name for s, r in sorted(found.items())},
                              "per_seed": {s: figures[s] for s in sorted(figures)},
                              "spread": spread(figures.values())}
    first = next(iter(made.values()))
    for name, prov in made.items():
        if prov["dirty"] and not args.allow_dirty:
            print(f"error: {name} was made from a checkout with uncommitted changes (--allow-dirty to accept it)",
                  file=sys.stderr)
            return 1
        differ = [k for k in first if k != "dirty" and prov[k] != first[k]]
        if differ:
            print(f"error: {name} differs from {next(iter(made))} in {', '.join(differ)}: the reference must "
                  f"come from one package set, machine and commit", file=sys.stderr)
            return 1
    out.update(first)
    (args.out / "spread.json").write_text(json.dumps(_finite(out), indent=1, sort_keys=True, allow_nan=False) + "\n")
    print(f"wrote {args.out}/radial.json, deformable.json, spread.json")
    for task, summary in out["tasks"].items():
        print(f"{task} seed 0: {args.runs / load_experiment(EXPERIMENTS[task][0]).name / summary['runs'][0]}")
    for task, summary in out["tasks"].items():
        print(f"{task}, mean ± sd over seeds {', '.join(map(str, summary['seeds']))}: " + mean_row(task, summary["spread"]))
    return 0


def mean_row(task: str, s: dict) -> str:
    """The README's mean ± sd row of a task's headline figures (mm and s)."""
    def pm(key: str, scale: float, digits: int) -> str:
        if key not in s:
            return "–"
        return f"{s[key]['mean'] * scale:.{digits}f} ± {s[key]['sd'] * scale:.{digits}f}"
    labels = [k.rsplit(".", 1)[0] for k in s if k.endswith((".max_deviation_m", ".reached"))]
    if task == "radial":
        cells = [f"{pm(f'{c}.max_deviation_m', 1e3, 1)} mm / {pm(f'{c}.execution_time_s', 1, 2)} s" for c in labels]
        cells.append(pm("share_of_ideal.max_deviation", 1, 2))
    else:
        cells = [f"{pm(f'{c}.reached', 1, 1)} of 10, {pm(f'{c}.final_error_m', 1e3, 1)} mm" for c in labels]
    return " | ".join(f"{c}: {v}" if i < len(labels) else f"share {v}" for i, (c, v) in enumerate(zip(labels + ["share"], cells)))


if __name__ == "__main__":
    raise SystemExit(main())
