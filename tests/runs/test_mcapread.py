"""Reading logs back: summaries from the index and by scanning, topics, truncated files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer

from neurocb.runs import (
    McapLogger,
    read_attachment,
    read_metadata,
    read_topic,
    spike_raster,
    summarize,
)


def _write_session(path, rng, chunk_size=1 << 20):
    """A small log like a protocol writes: batched spikes, rates, joints, poses, phases."""
    with McapLogger(path, chunk_size=chunk_size) as log:
        log.attach_text("config.yaml", "seed: 1\n", "application/yaml")
        log.metadata("seeds", {"root": "1"})
        log.metadata("git", {"commit": "abc", "dirty": "false"})
        log.event("/protocol/phase", 0.0, {"phase": "babble"})
        batcher = log.spike_batcher()
        for step in range(300):
            batcher.add("gc", step, np.flatnonzero(rng.random(50) < 0.1))
            if step % 10 == 9:
                log.rates("gc", (step - 9) * 1e-3, rng.random(50) * 20, 0.01)
            if step % 33 == 32:
                t = (step + 1) * 1e-3
                log.joints(t, ["a", "b"], rng.random(2), rng.random(2))
                log.pose("/arm/ee", t, rng.random(3))
        log.event("/protocol/phase", 0.25, {"phase": "train"})


def _rewrite_without_summary(src, dst):
    """Copy every schema, channel, message, attachment and metadata record into a file with no
    summary section, using only the official reader and writer."""
    with open(src, "rb") as fh_in, open(dst, "wb") as fh_out:
        reader = make_reader(fh_in)
        writer = Writer(
            fh_out,
            compression=CompressionType.ZSTD,
            index_types=IndexType.NONE,
            repeat_channels=False,
            repeat_schemas=False,
            use_statistics=False,
            use_summary_offsets=False,
        )
        writer.start()
        channel_ids = {}
        schema_ids = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if schema.id not in schema_ids:
                schema_ids[schema.id] = writer.register_schema(
                    schema.name, schema.encoding, schema.data
                )
            if channel.id not in channel_ids:
                channel_ids[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schema_ids[schema.id]
                )
            writer.add_message(
                channel_ids[channel.id], message.log_time, message.data, message.publish_time
            )
        for a in reader.iter_attachments():
            writer.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for m in reader.iter_metadata():
            writer.add_metadata(m.name, m.metadata)
        writer.finish()
    with open(dst, "rb") as fh:
        assert make_reader(fh).get_summary() is None


def test_summary_from_index(tmp_path, rng):
    path = tmp_path / "log.mcap"
    _write_session(path, rng)
    summary = summarize(path)
    assert summary["indexed"] and not summary["truncated"]
    topics = summary["topics"]
    assert {t: v["count"] for t, v in topics.items()} == {
        "/protocol/phase": 2,
        "/snn/gc/spikes": 30,
        "/snn/gc/rate": 30,
        "/arm/joints": 9,
        "/arm/ee": 9,
    }
    assert topics["/arm/ee"]["schema"] == "foxglove.PoseInFrame"
    assert topics["/snn/gc/spikes"]["schema"] == "neurocb.SpikeBatch"
    assert topics["/snn/gc/spikes"]["encoding"] == "json"
    assert topics["/snn/gc/spikes"]["first_s"] == 0.0
    assert topics["/snn/gc/spikes"]["last_s"] == pytest.approx(0.29)
    assert topics["/protocol/phase"]["last_s"] == pytest.approx(0.25)
    assert topics["/snn/gc/rate"]["first_s"] == pytest.approx(0.0)
    assert summary["message_count"] == 80
    assert summary["start_s"] == 0.0 and summary["end_s"] == pytest.approx(0.297)
    assert summary["attachments"] == [
        {"name": "config.yaml", "media_type": "application/yaml", "size": 8}
    ]
    assert summary["metadata"] == ["seeds", "git"]


def test_summary_by_scanning_matches_the_index(tmp_path, rng):
    path = tmp_path / "log.mcap"
    _write_session(path, rng, chunk_size=2048)
    bare = tmp_path / "bare.mcap"
    _rewrite_without_summary(path, bare)
    indexed, scanned = summarize(path), summarize(bare)
    assert indexed["indexed"] and not scanned["indexed"]
    assert not scanned["truncated"]
    for key in ("topics", "message_count", "start_s", "end_s", "attachments", "metadata"):
        assert scanned[key] == indexed[key], key
    assert list(read_topic(bare, "/arm/ee")) == list(read_topic(path, "/arm/ee"))
    for a, b in zip(spike_raster(bare, "gc"), spike_raster(path, "gc")):
        np.testing.assert_array_equal(a, b)
    assert read_attachment(bare, "config.yaml") == b"seed: 1\n"
    assert read_metadata(bare) == read_metadata(path)


def test_truncated_file_is_read_up_to_the_last_whole_chunk(tmp_path, rng):
    path = tmp_path / "log.mcap"
    _write_session(path, rng, chunk_size=2048)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    summary = summarize(cut)
    assert summary["truncated"] and not summary["indexed"]
    full = summarize(path)["topics"]["/snn/gc/spikes"]["count"]
    partial = summary["topics"]["/snn/gc/spikes"]["count"]
    assert 0 < partial < full
    times = [t for t, _ in read_topic(cut, "/snn/gc/spikes")]
    assert len(times) == partial and times == sorted(times)


def test_read_topic_is_in_time_order_and_decoded(tmp_path, rng):
    path = tmp_path / "log.mcap"
    _write_session(path, rng)
    phases = list(read_topic(path, "/protocol/phase"))
    assert phases == [(0.0, {"phase": "babble"}), (0.25, {"phase": "train"})]
    assert list(read_topic(path, "/nothing")) == []


def test_read_helpers(tmp_path, rng):
    path = tmp_path / "log.mcap"
    _write_session(path, rng)
    assert read_metadata(path) == {
        "seeds": {"root": "1"},
        "git": {"commit": "abc", "dirty": "false"},
    }
    with pytest.raises(KeyError):
        read_attachment(path, "missing.txt")
    t, n = spike_raster(path, "absent")
    assert t.size == 0 and n.size == 0


def test_empty_log(tmp_path):
    path = tmp_path / "log.mcap"
    McapLogger(path).close()
    summary = summarize(path)
    assert summary["message_count"] == 0 and summary["topics"] == {}
    assert summary["start_s"] is None and summary["end_s"] is None
    assert json.loads(json.dumps(summary)) == summary


def _described_session(path, rng):
    """Two reaches of population P (5 neurons, assemblies a, b), each logged as one batch, with a
    gap between them that was not recorded; returns the spikes fed in, (time, neuron) per reach."""
    from neurocb.runs import McapLogger

    fed = []
    with McapLogger(path) as log:
        log.population("P", 5, dt_s=1e-3, window_s=0.01, assemblies={"a": (0, 2), "b": (2, 5)})
        for start_ms, stop_ms in ((0, 25), (40, 63)):
            steps = np.sort(rng.integers(0, stop_ms - start_ms, 30))
            neurons = rng.integers(0, 5, 30)
            log.spikes("P", start_ms * 1e-3, 1e-3, neurons, steps, step0=start_ms)
            t = np.arange(start_ms, stop_ms, 10) * 1e-3
            log.rate_series("P", start_ms * 1e-3, 0.01, t, np.full(t.size, 7.0), t_end_s=stop_ms * 1e-3,
                            assemblies={"a": np.ones(t.size), "b": np.zeros(t.size)})
            log.segment(start_ms * 1e-3, stop_ms * 1e-3, "reach", {"direction": len(fed)})
            fed.append(((start_ms + steps) * 1e-3, neurons))
    return fed


def test_rates_come_back_with_each_window_length(tmp_path, rng):
    from neurocb.runs import read_rates

    path = tmp_path / "log.mcap"
    _described_session(path, rng)
    rates = read_rates(path, "P")
    np.testing.assert_allclose(rates["t_s"], [0.0, 0.01, 0.02, 0.04, 0.05, 0.06])
    np.testing.assert_allclose(rates["length_s"], [0.01, 0.01, 0.005, 0.01, 0.01, 0.003])
    assert set(rates["assemblies"]) == {"a", "b"} and rates["mean_hz"].tolist() == [7.0] * 6


def test_rates_logged_one_window_a_message_read_back_alike(tmp_path):
    from neurocb.runs import read_rates

    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        for k, rates in enumerate(([1.0, 3.0, 5.0], [np.nan, 4.0, 8.0], [0.0, 0.0, 0.0])):
            log.rates("pc", 0.02 * k, np.array(rates), 0.02)
    read = read_rates(path, "pc")
    np.testing.assert_allclose(read["t_s"], [0.0, 0.02, 0.04])
    np.testing.assert_allclose(read["length_s"], [0.02] * 3)
    # a window with a NaN neuron has no population mean
    np.testing.assert_allclose(read["mean_hz"], [3.0, np.nan, 0.0])
    assert read["n"] == 3 and read["assemblies"] == {}


def test_a_population_s_recorded_spans_are_its_rate_batches_however_its_spikes_were_batched(tmp_path):
    """Spikes logged in several messages within one recorded span (a `SpikeBatcher` flushing
    every window) still give one span per rate batch, and a neo segment for it."""
    from neurocb.runs import McapLogger, read_population

    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        log.population("P", 3, dt_s=1e-3, window_s=0.01, assemblies={"a": (0, 3)})
        for start_ms in (0, 10, 20):
            log.spikes("P", start_ms * 1e-3, 1e-3, np.array([0, 2]), np.array([1, 5]), step0=start_ms)
        t = np.array([0.0, 0.01, 0.02])
        log.rate_series("P", 0.0, 0.01, t, np.ones(3), t_end_s=0.03)
    pop = read_population(path, "P")
    np.testing.assert_allclose(pop.batches, [[0.0, 0.03]])
    assert pop.times_s.size == 6


def test_described_populations_are_what_the_channels_say(tmp_path, rng):
    from neurocb.runs import described_populations

    path = tmp_path / "log.mcap"
    _described_session(path, rng)
    described = described_populations(path)
    assert list(described) == ["P"]
    assert described["P"]["n"] == 5 and described["P"]["assemblies"] == {"a": (0, 2), "b": (2, 5)}
    old = tmp_path / "old.mcap"
    _write_session(old, rng)
    assert described_populations(old) == {}


def test_neo_block_has_a_segment_per_reach_and_a_train_per_neuron(tmp_path, rng):
    neo = pytest.importorskip("neo")
    from neurocb.runs import read_segments, to_neo

    path = tmp_path / "log.mcap"
    fed = _described_session(path, rng)
    block = to_neo(path)
    assert isinstance(block, neo.Block)
    assert [g.name for g in block.groups] == ["P"] and len(block.groups[0].spiketrains) == 10
    assert len(block.segments) == 2 == len(read_segments(path, "reach"))
    for seg, (times, neurons), (t0, t1) in zip(block.segments, fed, ((0.0, 0.025), (0.04, 0.063))):
        assert seg.annotations["direction"] == block.segments.index(seg)
        assert len(seg.spiketrains) == 5
        for i, train in enumerate(seg.spiketrains):
            assert train.annotations["neuron"] == i and train.annotations["assembly"] == ("a" if i < 2 else "b")
            assert float(train.t_start) == pytest.approx(t0) and float(train.t_stop) == pytest.approx(t1)
            np.testing.assert_allclose(np.sort(train.rescale("s").magnitude), np.sort(times[neurons == i]))


def test_a_log_without_descriptions_says_what_is_missing(tmp_path, rng):
    from neurocb.runs import read_population

    path = tmp_path / "log.mcap"
    _write_session(path, rng)
    with pytest.raises(ValueError, match="does not describe its population"):
        read_population(path, "gc")
    with pytest.raises(KeyError):
        read_population(path, "dcn")
