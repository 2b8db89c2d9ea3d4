"""Wall time of each stage of the radial experiment: babbling, DM training, CB training, the test.

Runs the shipped `experiments/radial.yaml` (or the one given) in a fresh temporary runs directory,
so nothing is reused, and prints each stage's wall time beside its amount of work.

    python benchmarks/bench_pipeline.py [EXPERIMENT] [--stages babble,dm] [--set k=v ...]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from neurocb.config import load_config
from neurocb.protocols import pipeline as pl
from neurocb.protocols.evaluate import radial_stage
from neurocb.protocols.stages import Pipeline

ROOT = Path(__file__).resolve().parents[1]
STAGES = {"babble": pl.babble_stage, "dm": pl.dm_stage, "cb": pl.cb_stage, "radial": radial_stage}


def _work(stage: str, m: dict, exp) -> str:
    """How much a stage did, from its metrics."""
    if stage == "babble":
        return f"{m['targets']} targets, {m['cycles']} control cycles"
    if stage == "dm":
        return f"{m['samples']} samples × {exp.dm.training.epochs} epoch(s)"
    if stage == "cb":
        return f"{len(m['trials'])} training reaches"
    conditions = 3 if exp.radial.lesion_control else 2
    return f"{conditions * exp.radial.directions * exp.radial.test_repetitions} test reaches"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", nargs="?", default=str(ROOT / "experiments" / "radial.yaml"))
    parser.add_argument("--stages", default="babble,dm,cb,radial")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args()
    exp = load_config(args.experiment, args.overrides)
    with tempfile.TemporaryDirectory() as root:
        p = Pipeline(exp, root=Path(root))
        print(f"{'stage':8} {'wall s':>8}  work")
        total = 0.0
        for name in args.stages.split(","):
            t0 = time.perf_counter()
            run_dir = STAGES[name](p)
            wall = time.perf_counter() - t0
            total += wall
            print(f"{name:8} {wall:8.1f}  {_work(name, json.loads((run_dir / 'metrics.json').read_text()), exp)}")
        print(f"{'total':8} {total:8.1f}")


if __name__ == "__main__":
    main()
