"""A real run's log, read as Foxglove and a neuroscientist would: every foxglove.* message valid
under Foxglove's official JSON schemas, the arm's frames where MuJoCo puts its bodies, the spike
channels describing themselves as the network config does, the spike counts the simulator
tallied, and one segment per reach with the reach's own times."""

from __future__ import annotations

import itertools
import json
import re
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader

from neurocb.runs import channel_metadata, read_populations, read_segments, read_topic, schemas

jsonschema = pytest.importorskip("jsonschema")

OFFICIAL = Path(__file__).parent / "data" / "foxglove_schemas"


def _official() -> dict[str, dict]:
    return {p.stem: json.loads(p.read_text()) for p in sorted(OFFICIAL.glob("foxglove.*.json"))}


def _messages(path: Path):
    with open(path, "rb") as fh:
        for schema, channel, message in make_reader(fh).iter_messages():
            yield schema, channel, message


def test_every_foxglove_message_of_a_run_passes_the_official_schema(rendered_radial_run):
    official = _official()
    declared = {name for name in schemas.SCHEMAS if name.startswith("foxglove.")}
    assert declared <= set(official), "vendor the official schema of every foxglove type neurocb writes"
    validators = {name: jsonschema.validators.validator_for(s)(s) for name, s in official.items()}
    for s in official.values():
        jsonschema.validators.validator_for(s).check_schema(s)
    seen, problems = Counter(), []
    for schema, channel, message in _messages(rendered_radial_run / "log.mcap"):
        if not schema.name.startswith("foxglove."):
            continue
        seen[schema.name] += 1
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        embedded = json.loads(schema.data)
        assert embedded["title"] == schema.name
        assert set(embedded["required"]) == set(official[schema.name]["required"])
        assert set(embedded["properties"]) <= set(official[schema.name]["properties"])
        problems += [f"{channel.topic}: {e.message}" for e in validators[schema.name].iter_errors(json.loads(message.data))]
    assert problems == []
    assert set(seen) == declared, "every foxglove type neurocb declares is exercised by a real run"


def test_neurocb_messages_pass_their_own_embedded_schemas(rendered_radial_run):
    problems = []
    for schema, channel, message in _messages(rendered_radial_run / "log.mcap"):
        if schema.name.startswith("neurocb."):
            embedded = json.loads(schema.data)
            problems += [f"{channel.topic}: {e.message}"
                         for e in jsonschema.Draft202012Validator(embedded).iter_errors(json.loads(message.data))]
    assert problems == []


def test_the_arm_frames_are_mujocos_bodies_at_the_logged_joint_angles(rendered_radial_run):
    """Independent forward kinematics: a fresh MuJoCo model posed at each logged /arm/joints state
    (the joints it does not log held at the config's pose) puts every body where /tf says it was,
    within the held joints' servo error."""
    import mujoco

    from neurocb.config import load_config
    from neurocb.robot.scene import load_model

    exp = load_config(rendered_radial_run / "config.yaml")
    model = load_model(exp.robot.scene, exp.robot.physics.timestep_ms / 1000)
    log = rendered_radial_run / "log.mcap"
    joints = {t: m for t, m in read_topic(log, "/arm/joints")}
    tf = list(read_topic(log, "/tf"))
    assert len(tf) == len(joints) > 20
    data = mujoco.MjData(model)
    compared = 0
    for t, message in tf[:: max(1, len(tf) // 25)]:
        mujoco.mj_resetData(model, data)
        angles = {name: np.deg2rad(deg) for name, deg in exp.robot.joints.pose_deg.items()}
        angles.update({j["name"]: j["position"] for j in joints[t]["joints"]})
        for name, angle in angles.items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = angle
        mujoco.mj_kinematics(model, data)
        for frame in message["transforms"]:
            body = model.body(frame["child_frame_id"]).id
            p, q = frame["translation"], frame["rotation"]
            np.testing.assert_allclose([p["x"], p["y"], p["z"]], data.xpos[body], atol=2e-3)
            assert abs(np.dot([q["w"], q["x"], q["y"], q["z"]], data.xquat[body])) == pytest.approx(1, abs=1e-3)
            compared += 1
    assert compared >= 25 * 9
    scene = list(read_topic(log, "/scene"))
    frames = {f["child_frame_id"] for f in tf[0][1]["transforms"]} | {"world"}
    assert {e["frame_id"] for _, m in scene for e in m["entities"]} <= frames
    drawn = {e["frame_id"] for e in scene[0][1]["entities"] if e["id"].startswith("arm/")}
    with_geoms = {model.body(int(model.geom_bodyid[g])).name for g in range(model.ngeom)
                  if model.geom_group[g] != 0 and model.geom_bodyid[g] != 0}
    assert drawn == with_geoms and len(drawn) >= 7
    assert {e["id"] for e in scene[0][1]["entities"]} >= {"target"}


def test_spike_channels_describe_the_network_of_the_config(rendered_radial_run):
    """The config gives each population's size and its assemblies' sizes, laid out in order."""
    config = yaml.safe_load((rendered_radial_run / "config.yaml").read_text())
    assert config["cerebellum"]["scale"] == 1.0
    sizes = config["cerebellum"]["populations"]
    meta = channel_metadata(rendered_radial_run / "log.mcap")
    pops = read_populations(rendered_radial_run / "log.mcap")
    assert set(pops) == set(sizes)
    start = 0
    for name, spec in sizes.items():
        p = pops[name]
        assert p.n == spec["N"] and p.first_neuron == start
        assert p.dt_s == 1e-3 and p.window_s == 0.01
        assert meta[f"/snn/{name}/rate"]["n"] == str(spec["N"])
        assert json.loads(meta[f"/snn/{name}/spikes"]["units"])["t0"] == "s"
        widths = dict(spec.get("assemblies") or {})
        ends = np.cumsum(list(widths.values()), dtype=int).tolist()
        assert p.assemblies == {a: (e - w, e) for (a, w), e in zip(widths.items(), ends)}
        start += spec["N"]


def test_logged_spikes_are_the_spikes_the_simulator_counted(rendered_radial_run):
    metrics = json.loads((rendered_radial_run / "metrics.json").read_text())
    counted = metrics["rates"]["cerebellum_test"]
    pops = read_populations(rendered_radial_run / "log.mcap")
    for name, p in pops.items():
        assert len(p.times_s) == counted[name]["spikes"]
        assert np.all(np.diff(p.times_s) >= 0)
    recorded = sum(b - a for a, b in next(iter(pops.values())).batches)
    assert recorded == pytest.approx(counted["MF"]["duration_s"], abs=1e-6)


def test_one_segment_per_reach_with_the_reach_times(rendered_radial_run):
    log = rendered_radial_run / "log.mcap"
    reaches = read_segments(log, "reach")
    phases = [(t, m) for t, m in read_topic(log, "/protocol/phase")]
    assert len(reaches) == len(phases)
    with np.load(rendered_radial_run / "radial.npz") as npz:
        for seg, (t, phase) in zip(reaches, phases):
            assert seg["start"] == pytest.approx(t)
            assert (seg["condition"], seg["direction"], seg["repetition"]) == (
                phase["phase"], phase["direction"], phase["repetition"])
            t_s = npz[f"{seg['condition']}/{seg['direction']}/{seg['repetition']}/t_s"]
            assert seg["stop"] - seg["start"] == pytest.approx(t_s[-1], abs=1e-9)
    assert all(a["stop"] <= b["start"] for a, b in zip(reaches, reaches[1:]))
    frames = [t for t, _ in read_topic(log, "/camera/image")]
    assert frames and all(any(s["start"] - 1e-9 <= t <= s["stop"] + 1e-9 for s in reaches) for t in frames)


LAYOUT = Path(__file__).resolve().parents[1] / "docs" / "foxglove" / "neurocb.json"
_STEP = re.compile(r'\.(?P<field>\w+)|(?P<all>\[:\])|\{(?P<key>\w+)=="(?P<value>[^"]*)"\}')


def _paths(node) -> list[str]:
    """Every topic or message path the layout reads: series values, x-axis paths, image topics,
    3-D topics."""
    found = []
    if isinstance(node, dict):
        for key, value in node.items():
            if key in ("value", "imageTopic") and isinstance(value, str) and value.startswith("/"):
                found.append(value)
            elif key == "topics" and isinstance(value, dict):
                found += list(value)
            else:
                found += _paths(value)
    elif isinstance(node, list):
        for item in node:
            found += _paths(item)
    return found


def _resolve(message: dict, path: str) -> list:
    """The values a Foxglove message path (fields, ``[:]``, ``{key=="value"}`` filters) selects."""
    values, at = [message], 0
    for step in _STEP.finditer(path):
        assert step.start() == at, f"cannot read {path!r} from {path[at:]!r}"
        at = step.end()
        if step["field"]:
            values = [v[step["field"]] for v in values if isinstance(v, dict) and step["field"] in v]
        elif step["all"]:
            values = [x for v in values if isinstance(v, list) for x in v]
        else:
            values = [v for v in values if isinstance(v, dict) and v.get(step["key"]) == step["value"]]
    assert at == len(path), f"cannot read {path[at:]!r}"
    return values


def test_every_panel_of_the_shipped_layout_is_fed_by_a_run(rendered_radial_run):
    layout = json.loads(LAYOUT.read_text())
    paths = _paths(layout)
    assert len(paths) > 20
    log = rendered_radial_run / "log.mcap"
    topics = set(channel_metadata(log))
    for path in paths:
        topic, _, rest = path.partition(".")
        assert topic in topics, f"the layout reads {topic}, which the run does not log"
        if rest:
            selected = [v for _, m in itertools.islice(read_topic(log, topic), 50) for v in _resolve(m, "." + rest)]
            assert selected and all(isinstance(v, (int, float, str)) for v in selected), path


def test_the_seen_point_and_the_target_lie_in_the_markers_plane(rendered_radial_run):
    """Foxglove draws /arm/ee, /target and the target sphere where the marker really moves: at the
    height of the marker (the tool body's pose from /tf, composed with the marker's shape)."""
    from scipy.spatial.transform import Rotation

    log = rendered_radial_run / "log.mcap"
    (_, scene), = itertools.islice(read_topic(log, "/scene"), 1)
    tool = next(e for e in scene["entities"] if e["id"] == "arm/tool")
    marker = tool["spheres"][-1]["pose"]["position"]
    target = next(e for e in scene["entities"] if e["id"] == "target")["spheres"][0]["pose"]["position"]
    heights = []
    for (_, tf), (_, ee) in zip(itertools.islice(read_topic(log, "/tf"), 0, 200, 20),
                                itertools.islice(read_topic(log, "/arm/ee"), 0, 200, 20)):
        frame = next(f for f in tf["transforms"] if f["child_frame_id"] == "tool")
        rot = Rotation.from_quat([frame["rotation"][k] for k in "xyzw"])
        world = np.array([frame["translation"][k] for k in "xyz"]) + rot.apply([marker[k] for k in "xyz"])
        heights.append(world[2])
        assert ee["pose"]["position"]["z"] == pytest.approx(world[2], abs=1e-3)
        assert np.hypot(ee["pose"]["position"]["x"] - world[0], ee["pose"]["position"]["y"] - world[1]) < 0.03
    (_, first_target), = itertools.islice(read_topic(log, "/target"), 1)
    assert first_target["pose"]["position"]["z"] == pytest.approx(np.mean(heights), abs=1e-3) == target["z"]


def test_training_reaches_are_segments_too(rendered_radial_run):
    """The cerebellum's training stage logs its reaches like the test: phase, target, scene and a
    segment each, with the reach's own duration (cb_training.npz)."""
    runs = [d for d in rendered_radial_run.parent.iterdir() if (d / "run.json").is_file()]
    (cb,) = [d for d in runs if json.loads((d / "run.json").read_text())["stage"] == "cb"]
    config = yaml.safe_load((cb / "config.yaml").read_text())["radial"]
    segments = read_segments(cb / "log.mcap", "reach")
    assert len(segments) == config["directions"] * config["train_repetitions"]
    assert len(list(read_topic(cb / "log.mcap", "/scene"))) == len(segments)
    with np.load(cb / "cb_training.npz") as npz:
        for s in segments:
            t_s = npz[f"{s['direction']}/{s['repetition']}/t_s"]
            assert s["stop"] - s["start"] == pytest.approx(t_s[-1], abs=1e-9)


def test_babbling_moves_are_segments_that_tile_the_babble(rendered_radial_run):
    runs = [d for d in rendered_radial_run.parent.iterdir() if (d / "run.json").is_file()]
    (babble,) = [d for d in runs if json.loads((d / "run.json").read_text())["stage"] == "babble"]
    n_targets = yaml.safe_load((babble / "config.yaml").read_text())["babble"]["n_targets"]
    moves = read_segments(babble / "log.mcap", "babble")
    assert [m["target"] for m in moves] == list(range(n_targets))
    assert moves[0]["start"] == 0.0 and all(a["stop"] == b["start"] for a, b in zip(moves, moves[1:]))
    with np.load(babble / "babble.npz") as npz:
        assert moves[-1]["stop"] == pytest.approx(float(npz["t_s"][-1]))
