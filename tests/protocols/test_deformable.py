"""The deformable-object experiment (docs/model.md §10): the target generator against geometry it
can be checked on, the targets' reachability against the simulated cord itself, and the whole
experiment end to end on a tiny budget, cached, interrupted and resumed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from budget import DEFORMABLE_TINY

from neurocb.analysis.deformable_report import write_deformable_figures
from neurocb.config import load_config
from neurocb.protocols import deformable_eval as de
from neurocb.protocols import pipeline as pl
from neurocb.protocols.babble import BabbleData
from neurocb.protocols.deformable import TargetSpacingError, draw_targets, reachable_points, widest_spacing
from neurocb.protocols.stages import Pipeline, rng_for

DEFORMABLE = Path(__file__).resolve().parents[2] / "experiments" / "deformable.yaml"
TINY = DEFORMABLE_TINY


def _grid(side_m: float = 0.1, step_m: float = 0.001) -> np.ndarray:
    g = np.arange(0.0, side_m + step_m / 2, step_m)
    return np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)


def test_targets_visited_one_after_another_go_on_with_the_controller_as_it_was():
    """`run_sequence`'s reaches: the first from rest (the controller reset), each next one from
    where the last ended, the controller going on (`Controller.go_on`: predictions in flight
    kept, docs/cerebellum.md)."""
    from types import SimpleNamespace

    from neurocb.protocols.deformable import run_sequence

    class World:
        def __init__(self):
            self.x, self.t = np.zeros(2), 0.0

        def observe(self):
            return SimpleNamespace(t_s=self.t, x=self.x.copy(), q=np.zeros(2), v=np.zeros(2))

        def reset(self, q):
            self.x, self.t = np.zeros(2), 0.0
            return self.observe()

        def true_point(self):
            return self.x.copy()

        def step(self, u):
            self.x, self.t = self.x + u, self.t + 0.1
            return self.observe()

    calls = []

    class Spy:
        label = "spy"

        def reset(self):
            calls.append("reset")

        def go_on(self):
            calls.append("go_on")

        def command(self, obs, target):
            d = target - obs.x
            return d if np.linalg.norm(d) < 0.01 else 0.01 * d / np.linalg.norm(d)

        def trace(self):
            return {}

    targets = np.array([[0.03, 0.0], [0.03, 0.03], [0.0, 0.03]])
    reaches, _ = run_sequence(World(), Spy(), np.zeros(2), targets, tolerance_m=1e-3, timeout_s=10.0)
    assert calls == ["reset", "go_on", "go_on"]
    assert all(r.reached for r in reaches)
    np.testing.assert_allclose(reaches[1].start, targets[0], atol=1e-3)


def test_reachable_points_are_inside_the_sampled_set_and_off_its_edge():
    square = _grid()
    points = reachable_points(square, np.ones(len(square), bool), 0.005)
    edge = np.minimum(points, 0.1 - points).min(axis=1)
    assert edge.min() > 0.0, "a point on the edge of the set has nothing beyond it: it is not interior"
    deep = np.minimum(square, 0.1 - square).min(axis=1) >= 0.005
    assert len(points) >= deep.sum(), "every point a margin inside the set is interior"
    unseen = reachable_points(square, np.zeros(len(square), bool), 0.005)
    assert len(unseen) == 0


def test_targets_keep_their_spacing_are_reachable_points_and_repeat_with_their_seed():
    square = _grid()
    points = reachable_points(square, np.ones(len(square), bool), 0.005)
    a = draw_targets(points, 10, 0.02, np.random.default_rng(3))
    gaps = np.linalg.norm(a[:, None] - a[None], axis=-1)[np.triu_indices(10, 1)]
    assert gaps.min() >= 0.02
    assert all(np.any(np.all(points == t, axis=1)) for t in a), "every target is one of the interior points"
    assert np.array_equal(a, draw_targets(points, 10, 0.02, np.random.default_rng(3)))
    assert not np.array_equal(a, draw_targets(points, 10, 0.02, np.random.default_rng(4)))
    test, training = (draw_targets(points, 10, 0.02, rng_for(0, "deformable", "targets", use)) for use in ("test", "training-0"))
    assert not np.array_equal(test, training), "the test's targets are not the training's"


def test_a_set_too_small_for_the_spacing_fails_and_says_how_far_apart_it_can_hold_them():
    line = np.stack([np.linspace(0.0, 0.08, 801), np.zeros(801)], axis=1)
    assert widest_spacing(line, 5, np.random.default_rng(0)) == pytest.approx(0.02, abs=1e-4)
    with pytest.raises(TargetSpacingError, match=r"holds 5 targets about 20\.0 mm apart at best found \(and never more than 40\.0 mm\), not 50\.0 mm"):
        draw_targets(line, 5, 0.05, np.random.default_rng(0))


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    p = Pipeline(load_config(DEFORMABLE, TINY), root=root)
    return p, de.deformable_stage(p)


def test_every_drawn_target_is_a_place_the_cord_comes_to_rest(tiny_run):
    """Independent of the generator: from the babbling pose whose centroid was seen nearest each
    target, a few Gauss-Newton steps on the settled cord (reset, settle, read the mean of its
    points; finite differences) put it within 1 mm of the target inside the joint ranges."""
    p, run_dir = tiny_run
    metrics = json.loads((run_dir / "metrics.json").read_text())
    data = BabbleData.load(pl.babble_stage(p) / pl.BABBLE_FILE)
    world = pl.make_world(p, "reachability")
    lo, hi = world.ranges_rad[:, 0], world.ranges_rad[:, 1]

    def rest(q):
        world.reset(np.clip(q, lo, hi))
        return world.true_point()

    for target in np.asarray(metrics["targets_m"]):
        q = data.q[np.argmin(np.linalg.norm(data.x - target, axis=1))].copy()
        for _ in range(4):
            x = rest(q)
            jac = np.stack([(rest(q + h) - x) / 1e-3 for h in np.eye(2) * 1e-3], axis=1)
            q = np.clip(q + np.linalg.lstsq(jac, target - x, rcond=None)[0], lo, hi)
        assert np.linalg.norm(rest(q) - target) < 1e-3, f"target {target} is not a place the cord rests"
    world.close()


def test_the_tiny_experiment_runs_every_condition_and_is_reused(tiny_run):
    p, run_dir = tiny_run
    assert p.ran == ["babble", "dm", "cb", "deformable"]
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert list(metrics["conditions"]) == ["DM", "DM+CB", "CB lesioned", "ideal model"]
    targets = np.asarray(metrics["targets_m"])
    assert len(targets) == 3
    with np.load(run_dir / de.DEFORMABLE_FILE) as data:
        for label, summary in metrics["conditions"].items():
            rows = summary["per_target"]
            assert summary["reached"] == sum(r["reached"] for r in rows)
            for k, row in enumerate(rows):
                x_seen, x_true, t = (data[f"{label}/{k}/{f}"] for f in ("x_seen", "x_true", "t_s"))
                assert row["final_error_m"] == pytest.approx(np.linalg.norm(x_seen[-1] - targets[k]))
                assert row["path_length_m"] == pytest.approx(np.linalg.norm(np.diff(x_true, axis=0), axis=1).sum())
                assert t[0] == 0.0 and t[-1] <= 1.0 + 0.04
                assert row["reached"] == (row["final_error_m"] < 0.004)
                if k:
                    assert np.allclose(x_true[0], data[f"{label}/{k - 1}/x_true"][-1]), "each target starts where the last ended"
        assert data["picture/rgb"].shape == (240, 320, 3)
    assert np.array_equal(pl.deformable_targets(p, "test"), targets), "the same seed draws the same targets"
    other_seed = Pipeline(load_config(DEFORMABLE, [*TINY, "seed=1"]), root=p.root)
    assert not np.array_equal(pl.deformable_targets(other_seed, "test"), targets), "a new seed draws a new set"
    figures = write_deformable_figures(run_dir)
    assert all(f.stat().st_size > 10_000 for f in figures)
    again = Pipeline(load_config(DEFORMABLE, TINY), root=p.root)
    assert de.deformable_stage(again) == run_dir and again.ran == []


def test_an_interrupted_test_is_marked_and_resumed_alone(tmp_path, monkeypatch):
    p = Pipeline(load_config(DEFORMABLE, TINY), root=tmp_path)
    pl.cb_stage(p)

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(de, "run_sequence", interrupt)
    with pytest.raises(KeyboardInterrupt):
        de.deformable_stage(Pipeline(load_config(DEFORMABLE, TINY), root=tmp_path))
    statuses = {json.loads(f.read_text())["stage"]: json.loads(f.read_text())["status"]
                for f in (tmp_path / "deformable").glob("*/run.json")}
    assert statuses == {"babble": "completed", "dm": "completed", "cb": "completed", "deformable": "interrupted"}
    monkeypatch.undo()
    resumed = Pipeline(load_config(DEFORMABLE, TINY), root=tmp_path)
    de.deformable_stage(resumed)
    assert resumed.reused == ["babble", "dm", "cb"] and resumed.ran == ["deformable"]


def test_the_table_script_reads_the_run_back(tiny_run):
    import subprocess
    import sys

    p, run_dir = tiny_run
    done = subprocess.run([sys.executable, str(DEFORMABLE.parents[1] / "scripts" / "deformable_table.py"),
                           str(run_dir.parent)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((run_dir / "metrics.json").read_text())
    dm = metrics["conditions"]["DM"]
    assert done.stdout.splitlines()[0] == "| seed | DM | DM+CB | CB lesioned | ideal model |"
    assert f"| 0 | {dm['reached']}/3, {1e3 * dm['mean']['final_error_m']:.1f} mm" in done.stdout
    assert done.stdout.splitlines()[-1].startswith("| paper | 3/10, ≈ 7 mm | 10/10, < 4 mm |")
