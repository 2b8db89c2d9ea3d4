"""Wall time of each stage of the radial experiment: babbling, DM training, CB training, the test.

Runs the shipped `experiments/radial.yaml` (or the one given) in a fresh temporary runs directory,
so nothing is reused, and prints each stage's wall time beside its amount of work. The test stage
runs once per `--jobs` value (default 1 and 2: in this process, then in two workers), on the same
trained stages, and the ratio of the first wall time to each other is printed.

    python benchmarks/bench_pipeline.py [EXPERIMENT] [--stages babble,dm] [--jobs 1,2] [--set k=v ...]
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
    return f"{len(m['conditions']) * exp.radial.directions * exp.radial.test_repetitions} test reaches"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", nargs="?", default=str(ROOT / "experiments" / "radial.yaml"))
    parser.add_argument("--stages", default="babble,dm,cb,radial")
    parser.add_argument("--jobs", default="1,2", help="worker processes of the test stage, one run each")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args()
    exp = load_config(args.experiment, args.overrides)
    jobs = [int(j) for j in args.jobs.split(",")]
    with tempfile.TemporaryDirectory() as root:
        print(f"{'stage':8} {'wall s':>8}  work")
        total, test = 0.0, {}
        for name in args.stages.split(","):
            for n in jobs if name == "radial" else [1]:
                p = Pipeline(exp, root=Path(root), jobs=n, force={"radial"} if name == "radial" else set())
                t0 = time.perf_counter()
                run_dir = STAGES[name](p)
                wall = time.perf_counter() - t0
                work = _work(name, json.loads((run_dir / "metrics.json").read_text()), exp)
                if name == "radial":
                    test[n] = wall
                    work += f", jobs={n}"
                    if n != jobs[0]:
                        continue
                total += wall
                print(f"{name:8} {wall:8.1f}  {work}")
        print(f"{'total':8} {total:8.1f}")
        for n in jobs[1:]:
            print(f"{'radial':8} {test[n]:8.1f}  jobs={n}: {test[jobs[0]] / test[n]:.2f}× faster than jobs={jobs[0]}")


if __name__ == "__main__":
    main()
