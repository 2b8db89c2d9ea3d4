"""Seconds per trial of the optimiser's MF, GC and PC stages: the previous path against the current.

Each stage runs as `neurocb optimise EXPERIMENT --layer L --trials N --fresh` would, in a fresh
temporary runs directory, twice in the same process:

- old: every candidate re-read from YAML with ``--set`` overrides, the whole cerebellum
  simulated whatever the layer, hyperopt's `atpe.suggest` (a new ATPE optimizer, its lightgbm
  models loaded from disk, per suggestion) — restored here by patching;
- new: values set on the parsed config (`config.with_values`), only the populations that can
  reach the scored ones simulated (`layers.scored_network`), one ATPE optimizer per study.

A trial costs its suggestion plus its evaluation (the study's own timings, the baseline left
out). Both paths must give the same trials; the benchmark says so or fails.

    python benchmarks/bench_optimise.py [EXPERIMENT] [--layers mf,gc,pc] [--trials 12] [--set k=v ...]
"""

from __future__ import annotations

import argparse
import contextlib
import tempfile
from pathlib import Path
from unittest import mock

from hyperopt import atpe

from neurocb.config import ExperimentConfig, load_config
from neurocb.optimise import layers, optimise_layer, overlay, search
from neurocb.optimise.study import TRIALS_LOG, TrialObjective, _materialise, read_log

ROOT = Path(__file__).resolve().parents[1]


def _reparsed(self: TrialObjective, params):
    return load_config(_materialise(self.experiment_yaml), overlay.to_overrides(params), expect=ExperimentConfig)


@contextlib.contextmanager
def old_path():
    """The optimiser as it was: YAML re-read per candidate, whole network, fresh ATPE optimizer."""
    with mock.patch.object(TrialObjective, "candidate", _reparsed), \
            mock.patch.object(layers, "scored_network", lambda net_cfg, layer: net_cfg), \
            mock.patch.object(search, "atpe_suggest", lambda opt, ids, domain, trials: atpe.suggest(ids, domain, trials, 0)):
        yield


def _study(experiment: str, layer: str, trials: int, overrides: list[str]):
    with tempfile.TemporaryDirectory() as root:
        r = optimise_layer(experiment, layer, overrides=overrides, n_trials=trials, runs_dir=root, fresh=True)
        records = [(x["params"], x["status"], x["loss"]) for x in read_log(r.run_dir / TRIALS_LOG)]
    return r.trial_wall_s, r.suggest_wall_s, records


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", nargs="?", default=str(ROOT / "experiments" / "radial.yaml"))
    parser.add_argument("--layers", default="mf,gc,pc")
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args()
    names = args.layers.split(",")
    for layer in names:                                  # compile / load the kernels, import lightgbm
        _study(args.experiment, layer, 2, args.overrides)
    print(f"{'layer':5} {'path':4} {'eval s':>8} {'suggest s':>9} {'s/trial':>8} {'trials/s':>8}")
    for layer in names:
        with old_path():
            old = _study(args.experiment, layer, args.trials, args.overrides)
        new = _study(args.experiment, layer, args.trials, args.overrides)
        if old[2] != new[2]:
            raise SystemExit(f"{layer}: the old and new paths gave different trials")
        for path, (ev, sg, _) in (("old", old), ("new", new)):
            print(f"{layer:5} {path:4} {ev:8.4f} {sg:9.4f} {ev + sg:8.4f} {1 / (ev + sg):8.2f}")
        print(f"{layer:5} old/new s per trial: {(old[0] + old[1]) / (new[0] + new[1]):.2f}x  "
              f"(same {args.trials} trials: yes)")


if __name__ == "__main__":
    main()
