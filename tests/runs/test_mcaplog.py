"""McapLogger round trips, checked with the official ``mcap`` reader."""

from __future__ import annotations

import base64
import json
from collections import Counter

import numpy as np
import pytest
from mcap.reader import make_reader

from neurocb.runs import McapLogger, SpikeBatcher, sim_time_ns, spike_raster

DT_S = 1e-3


def _messages(path, topic=None):
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        topics = None if topic is None else [topic]
        return [(s, c, m) for s, c, m in reader.iter_messages(topics=topics)]


def _random_spikes(rng, n_steps, n_neurons, p):
    """Per-step arrays of firing neuron indices, Bernoulli(p) per neuron and step."""
    fired = rng.random((n_steps, n_neurons)) < p
    return [np.flatnonzero(row) for row in fired]


def test_batched_spikes_reconstruct_exact_times(tmp_path, rng):
    n_steps = 1005
    pops = {
        "mf": _random_spikes(rng, n_steps, 40, 0.05),
        "pc": _random_spikes(rng, n_steps, 7, 0.2),
    }
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        batcher = log.spike_batcher(dt_s=DT_S, window_s=0.010)
        for step in range(n_steps):
            for pop, per_step in pops.items():
                batcher.add(pop, step, per_step[step])

    for pop, per_step in pops.items():
        topic = f"/snn/{pop}/spikes"
        records = _messages(path, topic)
        assert len(records) == 101
        assert {s.name for s, _, _ in records} == {"neurocb.SpikeBatch"}
        assert {s.encoding for s, _, _ in records} == {"jsonschema"}
        assert {c.message_encoding for _, c, _ in records} == {"json"}
        times, neurons = [], []
        for k, (_, _, msg) in enumerate(records):
            body = json.loads(msg.data)
            assert body["step0"] == 10 * k
            assert msg.log_time == msg.publish_time == sim_time_ns(body["t0"])
            assert max(body["step"], default=0) < 10
            times += [(body["step0"] + s) * body["dt"] for s in body["step"]]
            neurons += body["neuron"]
        expected_t = np.concatenate(
            [np.full(len(ids), step * DT_S) for step, ids in enumerate(per_step)]
        )
        expected_n = np.concatenate(per_step)
        np.testing.assert_array_equal(times, expected_t)
        np.testing.assert_array_equal(neurons, expected_n)
        raster_t, raster_n = spike_raster(path, pop)
        np.testing.assert_array_equal(raster_t, expected_t)
        np.testing.assert_array_equal(raster_n, expected_n)


def test_window_length_is_configurable_and_silent_windows_are_kept(tmp_path):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        batcher = log.spike_batcher(dt_s=DT_S, window_s=0.005)
        for step in range(100):
            batcher.add("gc", step, np.zeros(3, dtype=bool))
    records = _messages(path, "/snn/gc/spikes")
    assert len(records) == 20
    assert all(json.loads(m.data)["neuron"] == [] for _, _, m in records)


def test_batcher_accepts_masks_and_rejects_time_going_back(tmp_path):
    with McapLogger(tmp_path / "log.mcap") as log:
        batcher = log.spike_batcher()
        batcher.add("io", 12, np.array([True, False, True]))
        with pytest.raises(ValueError):
            batcher.add("io", 11, [0])
    t, n = spike_raster(tmp_path / "log.mcap", "io")
    np.testing.assert_array_equal(n, [0, 2])
    np.testing.assert_array_equal(t, [0.012, 0.012])


def test_batcher_window_must_be_whole_steps(tmp_path):
    with McapLogger(tmp_path / "log.mcap") as log:
        with pytest.raises(ValueError):
            SpikeBatcher(log, dt_s=1e-3, window_s=0.0105)


def test_direct_spike_messages_use_t0_and_dt(tmp_path):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.spikes("dcn", t0_s=0.25, dt_s=2.5e-4, neuron=np.array([3, 1, 4]), step=[0, 2, 2])
    t, n = spike_raster(path, "dcn")
    np.testing.assert_allclose(t, [0.25, 0.2505, 0.2505], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(n, [3, 1, 4])
    (_, _, msg), = _messages(path)
    assert msg.log_time == 250_000_000


def test_times_are_simulated_nanoseconds():
    assert sim_time_ns(0.3) == 300_000_000
    assert sim_time_ns(1.0 / 3.0) == 333_333_333
    with pytest.raises(ValueError):
        sim_time_ns(-0.001)
    with pytest.raises(ValueError):
        sim_time_ns(float("nan"))


FOXGLOVE_REQUIRED = {
    "foxglove.PoseInFrame": {
        (): {"timestamp", "frame_id", "pose"},
        ("pose",): {"position", "orientation"},
        ("pose", "position"): {"x", "y", "z"},
        ("pose", "orientation"): {"x", "y", "z", "w"},
    },
    "foxglove.CompressedImage": {(): {"timestamp", "frame_id", "data", "format"}},
}


def _schema_at(schema, keys):
    for key in keys:
        schema = schema["properties"][key]
    return schema


def test_pose_is_a_foxglove_pose_in_frame(tmp_path, schema_errors):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.pose("/arm/ee", 1.5 + 7e-9, [0.1, -0.2, 0.3])
        log.pose(
            "/target", 2.0, np.array([0.0, 0.05, 0.0]), frame_id="base",
            orientation_xyzw=(0, 0, 1, 0),
        )
    records = _messages(path)
    assert [c.topic for _, c, _ in records] == ["/arm/ee", "/target"]
    schema_record = records[0][0]
    assert schema_record.name == "foxglove.PoseInFrame"
    schema = json.loads(schema_record.data)
    for keys, required in FOXGLOVE_REQUIRED["foxglove.PoseInFrame"].items():
        assert set(_schema_at(schema, keys)["required"]) == required
    ee = json.loads(records[0][2].data)
    assert schema_errors(ee, schema) == []
    assert ee["timestamp"] == {"sec": 1, "nsec": 500_000_007}
    assert ee["frame_id"] == "world"
    assert ee["pose"]["position"] == {"x": 0.1, "y": -0.2, "z": 0.3}
    assert ee["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    target = json.loads(records[1][2].data)
    assert target["frame_id"] == "base"
    assert target["pose"]["orientation"]["z"] == 1.0
    assert schema_errors({"timestamp": {"sec": 0, "nsec": 0}, "frame_id": "w"}, schema) != []


def test_image_is_a_foxglove_compressed_image(tmp_path, schema_errors):
    png = b"\x89PNG\r\n\x1a\n fake image bytes \x00\xff"
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.image("/camera/image", 0.033, png)
        with pytest.raises(ValueError):
            log.image("/camera/image", 0.066, png, format="bmp")
    (schema, _, msg), = _messages(path)
    assert schema.name == "foxglove.CompressedImage"
    body = json.loads(msg.data)
    required = FOXGLOVE_REQUIRED["foxglove.CompressedImage"][()]
    assert set(json.loads(schema.data)["required"]) == required
    assert schema_errors(body, json.loads(schema.data)) == []
    assert base64.b64decode(body["data"]) == png
    assert body["format"] == "png" and body["frame_id"] == "camera"


def test_rates_joints_events_validate_against_their_schemas(tmp_path, schema_errors):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        for k in range(5):
            t = 0.01 * (k + 1)
            log.rates("pc", t, np.array([10.0, 20.0, 30.0 + k]), 0.01)
            log.joints(t, ["shoulder_lift", "elbow"], np.array([0.1, -0.2]), [0.0, np.float32(1.5)])
        log.rates("dcn", 0.06, [np.nan, 4.0], 0.02)
        with pytest.raises(ValueError, match="window_s"):
            log.rates("dcn", 0.07, [1.0, 2.0], 0.0)
        log.event("/protocol/phase", 0.0, {"phase": "babble", "trial": np.int64(3)})
    records = _messages(path)
    counts = Counter(c.topic for _, c, _ in records)
    assert counts == {"/snn/pc/rate": 5, "/arm/joints": 5, "/snn/dcn/rate": 1, "/protocol/phase": 1}
    names = {c.topic: s.name for s, c, _ in records}
    assert names == {
        "/snn/pc/rate": "neurocb.PopulationRate",
        "/snn/dcn/rate": "neurocb.PopulationRate",
        "/arm/joints": "foxglove.JointStates",
        "/protocol/phase": "neurocb.Event",
    }
    for schema, _, msg in records:
        assert schema_errors(json.loads(msg.data), json.loads(schema.data)) == []
    by_topic = {}
    for _, c, m in records:
        by_topic.setdefault(c.topic, []).append(json.loads(m.data))
    assert by_topic["/snn/pc/rate"][4] == {
        "t0": 0.05,
        "window": 0.01,
        "rate_hz": [10.0, 20.0, 34.0],
        "mean_hz": pytest.approx(64 / 3),
    }
    assert by_topic["/snn/dcn/rate"][0]["rate_hz"] == [None, 4.0]
    assert by_topic["/snn/dcn/rate"][0]["window"] == 0.02
    assert by_topic["/arm/joints"][0]["joints"] == [
        {"name": "shoulder_lift", "position": 0.1, "velocity": 0.0},
        {"name": "elbow", "position": -0.2, "velocity": 1.5},
    ]
    assert by_topic["/protocol/phase"][0] == {"phase": "babble", "trial": 3}


def test_attachments_and_metadata_come_back(tmp_path):
    config = "network:\n  dt_ms: 1.0\n  name: café\n"
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.attach_text("config.yaml", config, "application/yaml")
        log.metadata("seeds", {"root": 42, "babble": "7"})
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        (attachment,) = list(reader.iter_attachments())
        (metadata,) = list(reader.iter_metadata())
    assert attachment.name == "config.yaml"
    assert attachment.media_type == "application/yaml"
    assert attachment.data.decode("utf-8") == config
    assert metadata.name == "seeds"
    assert metadata.metadata == {"root": "42", "babble": "7"}


def test_close_is_idempotent_and_final(tmp_path):
    log = McapLogger(tmp_path / "log.mcap")
    log.event("/protocol/phase", 0.0, {"phase": "a"})
    log.close()
    log.close()
    assert log.closed
    with pytest.raises(RuntimeError):
        log.event("/protocol/phase", 1.0, {"phase": "b"})
    assert len(_messages(tmp_path / "log.mcap")) == 1


def test_a_topic_keeps_its_schema(tmp_path):
    with McapLogger(tmp_path / "log.mcap") as log:
        log.pose("/arm/ee", 0.0, [0, 0, 0])
        with pytest.raises(ValueError):
            log.event("/arm/ee", 0.1, {"x": 1})
        with pytest.raises(ValueError):
            log.rates("a/b", 0.1, [1.0], 0.01)


def test_rate_series_validates_and_keeps_window_times(tmp_path, schema_errors):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.rate_series("dcn", 2.0, 0.01, [2.0, 2.01, 2.02], [5.0, np.nan, 7.0], t_end_s=2.025,
                        assemblies={"x+": [1.0, 2.0, 3.0]}, rate_hz=[4.0, 8.0])
        log.rate_series("gc", 0.5, 0.01, [0.5], [3.0])
        with pytest.raises(ValueError, match="differ in length"):
            log.rate_series("gc", 0.6, 0.01, [0.6, 0.61], [3.0])
    records = _messages(path)
    for schema, _, msg in records:
        assert schema.name == "neurocb.PopulationRateSeries"
        assert schema_errors(json.loads(msg.data), json.loads(schema.data)) == []
    (dcn,), (gc,) = ([m for _, c, m in records if c.topic == f"/snn/{p}/rate"] for p in ("dcn", "gc"))
    assert dcn.log_time == sim_time_ns(2.0)
    assert json.loads(dcn.data) == {"t0": 2.0, "window": 0.01, "t_end": 2.025, "t": [2.0, 2.01, 2.02],
                                    "length": [0.01, 0.01, 0.005], "mean_hz": [5.0, None, 7.0],
                                    "assemblies": [{"name": "x+", "mean_hz": [1.0, 2.0, 3.0]}],
                                    "rate_hz": [4.0, 8.0]}
    assert json.loads(gc.data)["t_end"] == pytest.approx(0.51)


def test_population_channels_carry_their_description(tmp_path):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.population("PC", 6, dt_s=1e-3, window_s=0.01, assemblies={"x+": (0, 3), "x-": (3, 6)}, first_neuron=40)
        log.spikes("PC", 0.0, 1e-3, np.array([1, 4]), np.array([0, 2]), step0=0)
        with pytest.raises(ValueError, match="already registered"):
            log.population("PC", 6, dt_s=1e-3, window_s=0.01)
        with pytest.raises(ValueError, match="outside 0..4"):
            log.population("DCN", 4, dt_s=1e-3, window_s=0.01, assemblies={"x+": (2, 5)})
    with open(path, "rb") as fh:
        channels = {c.topic: c for c in make_reader(fh).get_summary().channels.values()}
    assert set(channels) == {"/snn/PC/spikes", "/snn/PC/rate"}
    meta = dict(channels["/snn/PC/spikes"].metadata)
    assert meta["n"] == "6" and meta["first_neuron"] == "40" and meta["population"] == "PC"
    assert float(meta["dt_s"]) == 1e-3 and float(meta["window_s"]) == 0.01
    assert json.loads(meta["assemblies"]) == {"x+": [0, 3], "x-": [3, 6]}
    assert json.loads(meta["units"])["step"] == "steps of dt after t0"
    assert json.loads(dict(channels["/snn/PC/rate"].metadata)["units"])["mean_hz"] == "Hz"


def test_segments_are_logged_at_their_stop_with_their_span(tmp_path, schema_errors):
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.segment(1.0, 2.5, "reach", {"direction": np.int64(3), "reached": True})
        with pytest.raises(ValueError, match="before its start"):
            log.segment(2.0, 1.0, "reach")
        with pytest.raises(ValueError, match="set by segment"):
            log.segment(0.0, 1.0, "reach", {"start": 5})
    ((schema, channel, msg),) = _messages(path)
    assert channel.topic == "/protocol/segment" and schema.name == "neurocb.Segment"
    assert msg.log_time == sim_time_ns(2.5)
    body = json.loads(msg.data)
    assert body == {"kind": "reach", "start": 1.0, "stop": 2.5, "direction": 3, "reached": True}
    assert schema_errors(body, json.loads(schema.data)) == []


def test_scene_shapes_of_every_kind_pass_the_official_schema(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    from pathlib import Path

    official = json.loads((Path(__file__).parents[1] / "data" / "foxglove_schemas"
                           / "foxglove.SceneUpdate.json").read_text())
    shapes = [
        {"kind": "sphere", "pos": [0, 0, 0.1], "quat_xyzw": [0, 0, 0, 1], "size": [0.02] * 3, "rgba": [1, 0, 0, 1]},
        {"kind": "cylinder", "pos": [0, 0, 0], "quat_xyzw": [0, 0, 0.7071, 0.7071], "size": [0.04, 0.04, 0.2],
         "rgba": [0.5, 0.5, 0.5, 1]},
        {"kind": "cube", "pos": [0.1, 0, 0], "quat_xyzw": [0, 0, 0, 1], "size": [0.1, 0.2, 0.3], "rgba": [0, 1, 0, 2]},
        {"kind": "line", "points": [[0, 0, 0], [0.1, 0.1, 0]], "thickness": 0.002, "rgba": [0, 0, 1, 0.5]},
    ]
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.scene(1.25, [{"id": "arm/link", "frame_id": "link", "shapes": shapes},
                         {"id": "target", "frame_id": "world", "shapes": shapes[:1], "frame_locked": False}])
        with pytest.raises(ValueError, match="shape kind"):
            log.scene(1.5, [{"id": "x", "frame_id": "world", "shapes": [{"kind": "cone"}]}])
    ((schema, _, msg),) = _messages(path)
    body = json.loads(msg.data)
    jsonschema.validators.validator_for(official)(official).validate(body)
    arm, target = body["entities"]
    assert [len(arm[k]) for k in ("spheres", "cylinders", "cubes", "lines")] == [1, 1, 1, 1]
    assert arm["timestamp"] == {"sec": 1, "nsec": 250_000_000} and arm["frame_locked"] and not target["frame_locked"]
    assert arm["cubes"][0]["color"]["a"] == 1.0
    assert arm["cylinders"][0]["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 0.7071, "w": 0.7071}
    assert arm["lines"][0]["points"][1] == {"x": 0.1, "y": 0.1, "z": 0.0}
