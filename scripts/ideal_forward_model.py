"""What an ideal cerebellum could add in SPEC §1's loop: the radial test with DM alone, with the
Smith predictor around a lesioned cerebellum (ṽ ≡ 0), and around an ideal forward model of (q, v*).

The ideal model is a memory, not a network: it recalls, for a joint state, the velocity sensed τ
cycles after the k nearest states met in earlier reaches to the same target. After each reach it
files that reach's states, each with what it recalled there moved a fraction `--rate` of the way
towards what was sensed (1: the latest reach's velocities; smaller: an average over reaches). It runs inside the project's
own `SmithPredictor` and `Controller`, is trained like the cerebellum (`radial.train_repetitions`
reaches per direction, direction by direction) and tested like it. docs/cerebellum.md quotes its
figures.

    python scripts/ideal_forward_model.py [EXPERIMENT] [--rate 1.0] [--repetitions N] [--set k=v ...]

Stages DM needs (babbling, DM training) are reused from `--runs-dir` (default runs/) or run there.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from neurocb.config import load_config
from neurocb.models.cerebellum import LesionedCerebellum
from neurocb.models.controller import Controller
from neurocb.protocols import pipeline as pl
from neurocb.protocols.radial import run_star, star, summarise
from neurocb.protocols.stages import Pipeline

ROOT = Path(__file__).resolve().parents[1]


class MemoryForwardModel:
    """An ideal forward model ṽ(q) for one target, learnt from whole reaches (a `ForwardModel`).

    In cycle t the Smith predictor hands over e(t) = v(t) − ṽ_due(t); with its own prediction
    that fell due now, the model recovers the sensed v(t) and files it under the state of τ cycles
    ago, whose prediction it was.
    """

    def __init__(self, tau: int, rate: float, k: int = 5):
        self.tau, self.rate, self.k = tau, rate, k
        self.states = np.empty((0, 2))
        self.velocities = np.empty((0, 2))
        self._start_reach()

    def _start_reach(self) -> None:
        self._q: list[np.ndarray] = []
        self._predicted: list[np.ndarray] = []
        self._sensed: list[np.ndarray] = []

    def recall(self, q: np.ndarray) -> np.ndarray:
        if not len(self.states):
            return np.zeros(2)
        nearest = np.argsort(np.linalg.norm(self.states - q, axis=1))[: self.k]
        return self.velocities[nearest].mean(axis=0)

    def step(self, q, v_star, error=None, *, learn=True) -> np.ndarray:
        t = len(self._q)
        due = self._predicted[t - self.tau] if t >= self.tau else np.zeros(2)
        self._sensed.append(np.zeros(2) if error is None else np.asarray(error) + due)
        predicted = self.recall(q)
        self._q.append(np.asarray(q, float).copy())
        self._predicted.append(predicted)
        return predicted

    def reset_state(self) -> None:
        """End of a reach (the predictor resets before each one): learn from it, then start afresh."""
        n = len(self._q) - self.tau
        if n > 0:
            states, sensed = np.asarray(self._q[:n]), np.asarray(self._sensed[self.tau:])
            recalled = np.array([self.recall(q) for q in states])
            self.states = np.concatenate((self.states, states))
            self.velocities = np.concatenate((self.velocities, recalled + self.rate * (sensed - recalled)))
        self._start_reach()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("experiment", nargs="?", default=str(ROOT / "experiments" / "radial.yaml"))
    parser.add_argument("--rate", type=float, default=1.0, help="how far each reach moves the memory (0–1]")
    parser.add_argument("--repetitions", type=int, default=None, help="test reaches per direction (default: the experiment's)")
    parser.add_argument("--runs-dir", default=str(ROOT / "runs"))
    parser.add_argument("--set", action="append", default=[], dest="overrides", metavar="K=V")
    args = parser.parse_args()

    exp = load_config(args.experiment, args.overrides)
    p = Pipeline(exp, root=Path(args.runs_dir))
    dm = pl.trained_dm(p)
    world = pl.make_world(p, "ideal-forward-model")
    centre = np.asarray(exp.robot.workspace.centre_m, float)
    targets = star(centre, exp.radial.radius_m, exp.radial.directions)
    reps = args.repetitions or exp.radial.test_repetitions
    common = dict(tolerance_m=exp.reach.tolerance_m, timeout_s=exp.reach.timeout_s)

    results = {"DM": run_star(world, Controller(dm), centre, targets, reps, **common)[0],
               "CB lesioned": run_star(world, Controller(dm, pl.smith(p, LesionedCerebellum(), learn=False)),
                                       centre, targets, reps, **common)[0]}
    ideal = []
    for target in targets:
        model = MemoryForwardModel(pl.prediction_delay(exp), args.rate)
        controller = Controller(dm, pl.smith(p, model, learn=True), label="ideal forward model")
        run_star(world, controller, centre, target[None], exp.radial.train_repetitions, **common)
        ideal.append(run_star(world, controller, centre, target[None], reps, **common)[0][0])
    results["ideal forward model"] = ideal
    world.close()

    print(f"{reps} test reaches per direction; each cell: mean max deviation (mm) / execution time (s)")
    rows = {label: summarise(r) for label, r in results.items()}
    print("direction  " + "  ".join(f"{label:>20s}" for label in rows))
    for k in range(len(targets)):
        print(f"{360 * k // len(targets):>8d}°  " + "  ".join(
            f"{r['per_direction'][k]['max_deviation_m'] * 1e3:12.1f} / {r['per_direction'][k]['execution_time_s']:4.2f}"
            for r in rows.values()))
    print(f"{'mean':>9s}  " + "  ".join(
        f"{r['mean']['max_deviation_m'] * 1e3:12.1f} / {r['mean']['execution_time_s']:4.2f}" for r in rows.values()))


if __name__ == "__main__":
    main()
