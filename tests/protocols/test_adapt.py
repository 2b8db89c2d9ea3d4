"""The adaptation stage's parts (`protocols.adapt`, docs/adaptation.md): the plan of reaches, its
blocks, the path as the perturbed camera reports it, the elbow's range over the star and the
signed deviation each reach is judged by, against what they must be by construction."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.protocols.adapt import adapt_stage, blocks, elbow_range, perceived, perturbation, reach_plan
from neurocb.protocols.reach import Reach
from neurocb.protocols.stages import Pipeline
from neurocb.robot import World
from neurocb.robot.perturbation import PoseRotation, Rotation

EXPERIMENTS = Path(__file__).resolve().parents[2] / "experiments"
ADAPT = EXPERIMENTS / "adapt.yaml"
IDEAL_CAMERA = ["robot.camera.mode=ideal"]


def _exp(*overrides):
    return load_config(ADAPT, [*IDEAL_CAMERA, *overrides])


def _rotated(p, centre, degrees):
    a = np.deg2rad(degrees)
    return centre + np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) @ (np.asarray(p) - centre)


# -- the plan ---------------------------------------------------------------------------------

def test_the_plan_is_each_block_in_order_each_pass_a_permutation_of_the_directions():
    exp = _exp("adapt.baseline_passes=2", "adapt.perturbation_passes=3", "adapt.washout_passes=1",
               "adapt.reexposure_passes=2")
    n = exp.radial.directions
    plan = reach_plan(exp)
    expected = [("baseline", 2, False), ("perturbation", 3, True), ("washout", 1, False), ("reexposure", 2, True)]
    assert len(plan) == n * sum(p for _, p, _ in expected)
    i, orders = 0, []
    for block, passes, perturbed in expected:
        for k in range(passes):
            rows = plan[i:i + n]
            assert all(r["block"] == block and r["pass"] == k and r["perturbed"] is perturbed for r in rows)
            assert sorted(r["direction"] for r in rows) == list(range(n))
            orders.append(tuple(r["direction"] for r in rows))
            i += n
    assert len(set(orders)) > 1, "each pass draws an order of its own"
    assert all(isinstance(r["direction"], int) for r in plan)


def test_the_plan_is_the_seeds():
    a, b = reach_plan(_exp()), reach_plan(_exp())
    assert a == b
    other = reach_plan(_exp("seed=1"))
    assert [r["block"] for r in other] == [r["block"] for r in a]
    assert [r["direction"] for r in other] != [r["direction"] for r in a]


def test_the_blocks_are_the_first_and_last_reach_of_each_run_of_a_name():
    plan = [{"block": b} for b in ("baseline", "baseline", "perturbation", "washout", "washout", "washout")]
    assert blocks(plan) == [{"name": "baseline", "first": 0, "last": 1},
                            {"name": "perturbation", "first": 2, "last": 2}, {"name": "washout", "first": 3, "last": 5}]
    assert blocks([]) == []
    shipped = blocks(reach_plan(_exp()))  # 1, 3, 1 and 1 passes of 8 directions
    assert shipped == [{"name": "baseline", "first": 0, "last": 7}, {"name": "perturbation", "first": 8, "last": 31},
                       {"name": "washout", "first": 32, "last": 39}, {"name": "reexposure", "first": 40, "last": 47}]


def test_the_protocol_refuses_a_perturbation_block_of_one_pass():
    from neurocb.config.issues import ConfigError

    with pytest.raises(ConfigError, match="perturbation_passes: expected a value >= 2"):
        _exp("adapt.perturbation_passes=1")


# -- what the camera reports ------------------------------------------------------------------

def _reach(x_true, q, target):
    x_true = np.asarray(x_true, float)
    n = len(x_true)
    return Reach(start=x_true[0], target=np.asarray(target, float), t_s=np.arange(n) * 0.033, x_seen=x_true.copy(),
                 x_true=x_true, q=np.asarray(q, float), u=np.zeros((n, 2)), reached=False)


def test_perceived_is_the_reach_as_the_perturbed_camera_reports_it():
    centre = np.array([0.3, 0.0])
    up = centre + np.column_stack((np.zeros(6), np.linspace(0, 0.07, 6)))  # straight up from the centre
    q = np.column_stack((np.full(6, -2.6), np.linspace(-0.9, -0.3, 6)))
    rec = _reach(up, q, centre + [0.07, 0.0])  # ... while the target lies to the right
    assert rec.max_deviation_m() == pytest.approx(0.07)
    seen = perceived(rec, Rotation(-90.0))
    np.testing.assert_allclose(seen.x_true, centre + np.column_stack((np.linspace(0, 0.07, 6), np.zeros(6))),
                               atol=1e-12)
    np.testing.assert_allclose(seen.start, centre, atol=1e-12)
    assert seen.max_deviation_m() == pytest.approx(0.0, abs=1e-12), "turned clockwise, the path runs to the target"
    np.testing.assert_array_equal(seen.target, rec.target)
    np.testing.assert_array_equal(seen.q, rec.q)
    np.testing.assert_array_equal(rec.x_true, up)  # the reach as run is left as it was
    pose = perceived(rec, PoseRotation(40.0, (-0.9, -0.3)))
    expected = [up[0]]
    for k, angle in enumerate(np.linspace(-40.0, 40.0, 6)[1:], start=1):  # step k turned by the angle it ends at
        expected.append(expected[-1] + _rotated(up[k], up[k - 1], angle) - up[k - 1])
    np.testing.assert_allclose(pose.x_true, expected, atol=1e-12)
    assert perceived(rec, None) is rec


def test_the_signed_deviation_is_positive_to_the_left_of_the_direction_of_travel():
    start, target = np.array([0.0, 0.0]), np.array([0.1, 0.0])
    path = [[0.0, 0.0], [0.02, 0.004], [0.05, 0.01], [0.08, -0.015], [0.1, 0.0]]
    rec = _reach(path, np.zeros((5, 2)), target)
    np.testing.assert_allclose(rec.signed_deviation_m(), [0.0, 0.004, 0.01, -0.015, 0.0], atol=1e-15)
    assert rec.signed_max_deviation_m() == pytest.approx(-0.015)
    assert rec.max_deviation_m() == pytest.approx(0.015)
    back = _reach(np.asarray(path)[::-1], np.zeros((5, 2)), start)  # the same path run from the target: sides swap
    assert back.signed_max_deviation_m() == pytest.approx(0.015)
    diagonal = _reach([[0.0, 0.0], [0.0, 0.1]], np.zeros((2, 2)), [0.1, 0.1])  # to the left of the 45° line
    assert diagonal.signed_max_deviation_m() == pytest.approx(0.1 / np.sqrt(2))


# -- the elbow's range and the experiment's perturbation --------------------------------------

@pytest.fixture(scope="module")
def world():
    w = World.from_config(_exp().robot)
    yield w
    w.close()


def test_the_elbow_range_holds_the_centre_and_every_target(world):
    exp = _exp()
    centre = np.asarray(exp.robot.workspace.centre_m, float)
    lo, hi = elbow_range(world, centre, exp.radial.radius_m)
    assert lo < hi
    assert lo <= np.deg2rad(-34.929) <= hi  # the config's elbow at the centre (configs/robot/ur3_reach.yaml)
    for a in np.arange(exp.radial.directions) * 2 * np.pi / exp.radial.directions:
        elbow = world.ik(centre + exp.radial.radius_m * np.array([np.cos(a), np.sin(a)]))[1]
        assert lo - 1e-9 <= elbow <= hi + 1e-9
    narrower = elbow_range(world, centre, 0.5 * exp.radial.radius_m)
    assert lo < narrower[0] < narrower[1] < hi


def test_the_experiments_perturbation_is_the_configured_kind(world):
    centre = np.asarray(_exp().robot.workspace.centre_m, float)
    assert perturbation(_exp("adapt.perturbation.kind=none"), world) is None
    uniform = perturbation(_exp("adapt.perturbation.kind=rotation", "adapt.perturbation.degrees=-25"), world)
    assert type(uniform) is Rotation and uniform.degrees == -25.0
    pose = perturbation(_exp(), world)
    assert isinstance(pose, PoseRotation) and pose.degrees == 40.0 and pose.joint == 1
    assert (pose.lo, pose.hi) == elbow_range(world, centre, _exp().radial.radius_m)


def test_the_stage_refuses_an_experiment_of_another_task(tmp_path):
    exp = load_config(EXPERIMENTS / "radial.yaml", IDEAL_CAMERA)
    p = Pipeline(exp, root=tmp_path)
    with pytest.raises(ValueError, match="task: adapt; this one's task is 'radial'"):
        adapt_stage(p)
    assert p.ran == [] and not any(tmp_path.iterdir())
