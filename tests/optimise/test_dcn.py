"""The DCN stage (f4): repeated simulated reaches of the cerebellum in the reach loop."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml

from neurocb.optimise import layers, load_experiment, optimise_layer, read_overlay
from neurocb.optimise.reach_layer import (ReachRecord, RecordingController, evaluate_dcn, prepare, score_tests,
                                          with_camera)
from neurocb.optimise.study import TRIALS_LOG, read_log, stage_hash
from neurocb.protocols.pipeline import make_world, new_cerebellum, smith, trained_dm
from neurocb.protocols.reach import reach
from neurocb.protocols.stages import Pipeline

from .conftest import TINY_REACH, write_experiment

GROUPS = [(slice(0, 3), slice(3, 6)), (slice(6, 9), slice(9, 12))]


@pytest.fixture
def tiny(tmp_path):
    """The tiny reach experiment (with a DCN stage), loaded, its DM trained in `tmp_path/runs`."""
    path = write_experiment(tmp_path, stages="dcn")
    exp = load_experiment(path, overrides=TINY_REACH)
    prepare(exp, tmp_path / "runs")
    return path, exp, tmp_path / "runs"


def test_harness_returns_finite_f4_terms_and_statistics(tiny):
    _, exp, runs = tiny
    tests = layers.draw_tests(exp, "dcn")
    obj = layers.evaluate_layer(exp, "dcn", tests, runs_dir=runs)
    assert list(obj.terms) == [f"O4_{k}" for k in range(1, 7)]
    assert all(math.isfinite(v) for v in obj.terms.values()) and math.isfinite(obj.loss)
    assert 0 <= obj.terms["O4_1"] <= math.pi
    for key in ("O4_2", "O4_3", "O4_5", "O4_6"):
        assert 0 <= obj.terms[key] <= 1
    assert obj.weights == dict(zip(obj.terms, (0.3, 0.1, 0.1, 0.1, 0.2, 0.2)))
    for key in ("DCN_max_hz", "e_pred_first_repeat_deg", "e_pred_last_repeat_deg", "execution_time_mean_s"):
        assert math.isfinite(obj.stats[key])
    assert obj.stats["execution_time_mean_s"] == pytest.approx(0.5, abs=0.05)     # every reach times out
    again = evaluate_dcn(exp, tests.directions, runs_dir=runs)   # a fresh DM and cerebellum: same numbers
    assert again.terms == obj.terms and again.stats == obj.stats


def test_a_silent_nucleus_is_a_bad_candidate_not_a_failed_one(tiny):
    _, exp, runs = tiny
    silent = load_experiment(tiny[0], overrides=[*TINY_REACH, "cerebellum.projections.MF_DCN.w_init=0.0"])
    obj = evaluate_dcn(silent, layers.draw_tests(exp, "dcn").directions, runs_dir=runs)
    assert obj.stats["DCN_max_hz"] == 0.0
    assert obj.terms["O4_1"] == pytest.approx(math.pi / 2)          # no prediction: an uninformed guess
    assert obj.terms["O4_4"] == pytest.approx(40.0)                  # |0 − 40 Hz|
    assert obj.terms["O4_5"] == 1.0                                  # both groups of every DOF silent


def test_recording_controller_sees_what_the_smith_predictor_sees(tiny):
    _, exp, runs = tiny
    p = Pipeline(exp, root=runs)
    cb = new_cerebellum(p)
    predictor = smith(p, cb, learn=True)
    controller = RecordingController(trained_dm(p), predictor)
    world = make_world(p, "test")
    centre = np.asarray(exp.robot.workspace.centre_m)
    done = reach(world, controller, world.ik(centre), centre + [0.07, 0.0], tolerance_m=0.003, timeout_s=1.0)
    world.close()
    n = len(done.t_s) - 1
    assert len(controller.dcn) == len(controller.pc) == len(predictor.e_pred) == n
    assert controller.dcn[-1].shape == (12,) and np.array_equal(controller.dcn[-1], cb.rates_hz("DCN"))
    ours, theirs = controller.e_pred_rad(), np.deg2rad(predictor.e_pred)
    known = np.isfinite(theirs)
    assert np.allclose(ours[known], theirs[known])
    moving = np.array([np.linalg.norm(v) > 0 for v in controller.sensed])
    assert np.allclose(ours[~known & moving], np.pi / 2)      # no prediction yet: chance level


def test_test_directions_are_distinct_star_indices_fixed_by_the_seed(tiny):
    path, exp, _ = tiny
    a, b = layers.draw_tests(exp, "dcn"), layers.draw_tests(exp, "dcn")
    assert np.array_equal(a.directions, b.directions) and sorted(a.directions) == [0, 1]
    many = load_experiment(path, overrides=["radial.directions=8", "optimise.dcn.n_test=10"])
    d = layers.draw_tests(many, "dcn").directions
    assert len(d) == 10 and set(d) == set(range(8))                 # all 8 directions, then 2 repeats


def test_score_tests_averages_f4_over_tests():
    dcn = np.zeros((1, 12))
    dcn[0, 0:3] = 40.0
    pc = np.zeros((1, 12))
    good = [ReachRecord(np.array([e]), t, True, dcn, pc) for e, t in ((0.4, 2.0), (0.3, 1.5), (0.2, 1.2), (0.1, 1.0))]
    bad = [ReachRecord(np.array([1.0, np.nan]), 3.0, False, dcn * 2, pc) for _ in range(4)]
    obj = score_tests([good, bad], GROUPS, GROUPS, 40.0, 70.0, 0.33, (0.3, 0.1, 0.1, 0.1, 0.2, 0.2))
    assert obj.terms["O4_1"] == pytest.approx((0.25 + 1.0) / 2)
    assert obj.terms["O4_2"] == pytest.approx((0.01 + 1.0) / 2)
    assert obj.terms["O4_4"] == pytest.approx((0.0 + 40.0) / 2)
    assert obj.stats["DCN_max_hz"] == 80.0 and obj.stats["reached_fraction"] == 0.5
    assert obj.stats["e_pred_first_repeat_deg"] == pytest.approx(math.degrees((0.4 + 1.0) / 2))


def test_stage_hash_names_the_trial_camera(tmp_path, monkeypatch):
    from neurocb.optimise import reach_layer

    exp = load_experiment(write_experiment(tmp_path, stages="dcn"))
    assert with_camera(exp, "ideal").robot.camera.mode == "ideal" and exp.robot.camera.mode == "render"
    before = stage_hash(exp, "dcn")
    monkeypatch.setattr(reach_layer, "TRIAL_CAMERA_MODE", "render")
    assert stage_hash(exp, "dcn") != before


def test_two_trial_dcn_study_writes_best_yaml_and_reuses_the_cached_dm(tiny):
    path, _, runs = tiny
    result = optimise_layer(path, "dcn", overrides=TINY_REACH, runs_dir=runs)
    records = read_log(result.run_dir / TRIALS_LOG)
    assert len(records) == 2 and all(r["status"] == "ok" for r in records)
    assert set(records[0]["params"]) == {"cerebellum.projections.MF_DCN.w_init", "cb.dcn_max_hz"}
    best = result.run_dir / "best.yaml"
    assert read_overlay(best) == result.best_params and yaml.safe_load(best.read_text())["layer"] == "dcn"
    assert math.isfinite(result.best_loss) and math.isfinite(result.baseline["loss"])
    stages = sorted(json.loads((d / "run.json").read_text())["stage"] for d in (runs / "tiny").iterdir())
    assert stages == ["babble", "dm", "optimise-dcn"]                # no run directory per trial
    meta = json.loads((result.run_dir / "run.json").read_text())
    assert meta["metadata"]["trial_camera"] == "ideal" and meta["metadata"]["test_directions"] == [0, 1]
    assert meta["metadata"]["prepare_wall_s"] < 1.0                  # the DM was already trained


def test_an_interrupted_dcn_study_resumes_to_the_same_trials(tiny, tmp_path):
    path, _, runs = tiny
    whole = optimise_layer(path, "dcn", overrides=TINY_REACH, runs_dir=runs, n_trials=3)
    with pytest.raises(KeyboardInterrupt):
        optimise_layer(path, "dcn", overrides=TINY_REACH, runs_dir=runs, fresh=True, stop_after=1, n_trials=3)
    resumed = optimise_layer(path, "dcn", overrides=TINY_REACH, runs_dir=runs, n_trials=3)
    assert resumed.resumed == 2 and not resumed.reused               # trial 0 and one suggestion
    strip = lambda rs: [(r["params"], r["loss"], r["terms"]) for r in rs]  # noqa: E731
    assert strip(read_log(resumed.run_dir / TRIALS_LOG)) == strip(read_log(whole.run_dir / TRIALS_LOG))


def test_a_deformable_experiments_dcn_trial_reaches_its_own_targets(tmp_path, monkeypatch):
    """On the deformable task the DCN stage's reaches go, from its start pose, to targets of the
    task's own (drawn from the babbling, `pipeline.deformable_targets`), not to the radial star."""
    from pathlib import Path

    from neurocb.optimise import reach_layer
    from neurocb.protocols.pipeline import deformable_targets

    root = Path(__file__).resolve().parents[2]
    exp = load_experiment(root / "experiments" / "deformable.yaml", overrides=[
        "babble.n_targets=12", "deformable.targets=3", "deformable.min_spacing_m=0.01", "deformable.margin_m=0.02",
        "reach.timeout_s=0.3", "reach.tolerance_m=0.0005", "robot.camera.mode=ideal", "cb.soa_iterations=200",
        "optimise.dcn.repeats=2",
        "optimise.dcn.n_test=2"])
    runs = tmp_path / "runs"
    prepare(exp, runs)
    seen = []

    def recording(world, controller, start_q, target, **kw):
        seen.append(np.asarray(target, float))
        return reach(world, controller, start_q, target, **kw)

    monkeypatch.setattr(reach_layer, "reach", recording)
    obj = evaluate_dcn(exp, layers.draw_tests(exp, "dcn").directions, runs_dir=runs)
    assert math.isfinite(obj.loss) and len(seen) == 4
    own = deformable_targets(Pipeline(exp, root=runs), "optimise")
    assert all(np.min(np.linalg.norm(own - t, axis=1)) < 1e-12 for t in seen)
