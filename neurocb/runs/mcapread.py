"""Read neurocb MCAP logs back: summaries, topics, spike rasters.

Reading uses the official ``mcap`` reader and its indexes when the file has a summary section
(every file :class:`~neurocb.runs.mcaplog.McapLogger` closes has one). A file without a summary,
or one cut short (e.g. the process was killed), is scanned record by record instead, keeping
everything up to the last complete chunk.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import McapReader, make_reader
from mcap.records import Attachment, Channel, Message, MessageIndex, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.summary import Summary

_READ_ERRORS = (McapError, struct.error, EOFError)


def _indexed_reader(fh: IO[bytes]) -> McapReader | None:
    """An official reader positioned on a file with a summary section, else None.

    None also covers files whose footer cannot be read, i.e. that were cut short.
    """
    try:
        reader = make_reader(fh)
        return reader if reader.get_summary() is not None else None
    except _READ_ERRORS:
        return None


def _scan(fh: IO[bytes], state: dict[str, bool]) -> Iterator[Any]:
    """Every record from the start of the file; sets ``state["truncated"]`` if it ends early."""
    fh.seek(0)
    try:
        yield from StreamReader(fh).records
    except _READ_ERRORS:
        state["truncated"] = True


def _seconds(ns: int | None) -> float | None:
    return None if ns is None else ns / 1e9


def summarize(path: str | Path) -> dict[str, Any]:
    """Describe an MCAP file: topics, message counts, schemas, times, attachments, metadata.

    Parameters
    ----------
    path
        MCAP file.

    Returns
    -------
    dict
        ``topics``: ``{topic: {"count", "schema", "encoding", "first_s", "last_s"}}`` (times in
        s of log time, ``None`` for a topic without messages); ``message_count``, ``start_s``,
        ``end_s``; ``attachments``: ``[{"name", "media_type", "size"}]``; ``metadata``: record
        names; ``indexed``: whether the summary section was used; ``truncated``: whether the
        scan stopped at an incomplete record.
    """
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        result = _from_summary(fh, reader.get_summary()) if reader is not None else None
        if result is None:
            result = _from_scan(fh)
    result["path"] = str(path)
    return result


def _message_index(fh: IO[bytes], offset: int, cache: dict[int, MessageIndex]) -> MessageIndex:
    if offset not in cache:
        fh.seek(offset)
        record = next(StreamReader(fh, skip_magic=True).records)
        if not isinstance(record, MessageIndex):
            raise McapError(f"expected a message index at offset {offset}")
        cache[offset] = record
    return cache[offset]


def _channel_time_range(fh, summary: Summary, channel_id: int, cache) -> tuple[int, int] | None:
    """First and last log time of one channel from the message indexes of the chunks holding it.

    Chunks are visited in order of their start (end) time and the search stops once no later
    chunk can hold an earlier (later) message, so only a few indexes are read.
    """
    chunks = [c for c in summary.chunk_indexes if channel_id in c.message_index_offsets]
    if not chunks:
        return None
    first = None
    for chunk in sorted(chunks, key=lambda c: c.message_start_time):
        if first is not None and chunk.message_start_time >= first:
            break
        entries = _message_index(fh, chunk.message_index_offsets[channel_id], cache).records
        if entries:
            t = min(e[0] for e in entries)
            first = t if first is None else min(first, t)
    last = None
    for chunk in sorted(chunks, key=lambda c: c.message_end_time, reverse=True):
        if last is not None and chunk.message_end_time <= last:
            break
        entries = _message_index(fh, chunk.message_index_offsets[channel_id], cache).records
        if entries:
            t = max(e[0] for e in entries)
            last = t if last is None else max(last, t)
    if first is None or last is None:
        return None
    return first, last


def _from_summary(fh: IO[bytes], summary: Summary) -> dict[str, Any] | None:
    """Summary from the indexes, or None if they are too incomplete to answer exactly."""
    stats = summary.statistics
    if stats is None or len(summary.attachment_indexes) != stats.attachment_count:
        return None
    known = sum(stats.channel_message_counts.get(cid, 0) for cid in summary.channels)
    if known != stats.message_count:
        return None
    cache: dict[int, MessageIndex] = {}
    topics: dict[str, dict[str, Any]] = {}
    try:
        for channel_id, channel in summary.channels.items():
            count = stats.channel_message_counts.get(channel_id, 0)
            span = _channel_time_range(fh, summary, channel_id, cache) if count else None
            if count and span is None:
                return None
            schema = summary.schemas.get(channel.schema_id)
            topics[channel.topic] = _topic_entry(
                count, schema, channel, *(span if span else (None, None))
            )
    except _READ_ERRORS:
        return None
    has_messages = stats.message_count > 0
    return {
        "indexed": True,
        "truncated": False,
        "message_count": stats.message_count,
        "start_s": _seconds(stats.message_start_time) if has_messages else None,
        "end_s": _seconds(stats.message_end_time) if has_messages else None,
        "topics": topics,
        "attachments": [
            {"name": a.name, "media_type": a.media_type, "size": a.data_size}
            for a in summary.attachment_indexes
        ],
        "metadata": [m.name for m in summary.metadata_indexes],
    }


def _topic_entry(count, schema, channel, first_ns, last_ns) -> dict[str, Any]:
    return {
        "count": count,
        "schema": schema.name if schema is not None else None,
        "encoding": channel.message_encoding,
        "first_s": _seconds(first_ns),
        "last_s": _seconds(last_ns),
    }


def _from_scan(fh: IO[bytes]) -> dict[str, Any]:
    state = {"truncated": False}
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] = {}
    spans: dict[int, list[int]] = {}
    attachments: list[dict[str, Any]] = []
    metadata: list[str] = []
    for record in _scan(fh, state):
        if isinstance(record, Message):
            counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
            span = spans.setdefault(record.channel_id, [record.log_time, record.log_time])
            span[0] = min(span[0], record.log_time)
            span[1] = max(span[1], record.log_time)
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Attachment):
            attachments.append(
                {"name": record.name, "media_type": record.media_type, "size": len(record.data)}
            )
        elif isinstance(record, Metadata):
            metadata.append(record.name)
    topics = {}
    for cid, channel in channels.items():
        first, last = spans.get(cid, (None, None))
        schema = schemas.get(channel.schema_id)
        topics[channel.topic] = _topic_entry(counts.get(cid, 0), schema, channel, first, last)
    all_spans = list(spans.values())
    return {
        "indexed": False,
        "truncated": state["truncated"],
        "message_count": sum(counts.values()),
        "start_s": _seconds(min(s[0] for s in all_spans)) if all_spans else None,
        "end_s": _seconds(max(s[1] for s in all_spans)) if all_spans else None,
        "topics": topics,
        "attachments": attachments,
        "metadata": metadata,
    }


def read_topic(path: str | Path, topic: str) -> Iterator[tuple[float, dict[str, Any]]]:
    """Yield ``(t_s, message)`` for every message on ``topic``, in log-time order.

    ``t_s`` is the log time (simulated time) in s; ``message`` the decoded JSON object.
    """
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        if reader is not None:
            for _, _, message in reader.iter_messages(topics=[topic]):
                yield message.log_time / 1e9, json.loads(message.data)
            return
        channel_ids: set[int] = set()
        found: list[Message] = []
        for record in _scan(fh, {}):
            if isinstance(record, Channel) and record.topic == topic:
                channel_ids.add(record.id)
            elif isinstance(record, Message) and record.channel_id in channel_ids:
                found.append(record)
        found.sort(key=lambda m: m.log_time)
        for message in found:
            yield message.log_time / 1e9, json.loads(message.data)


def spike_raster(path: str | Path, pop: str) -> tuple[np.ndarray, np.ndarray]:
    """Spike times and neuron indices of population ``pop``, sorted by time.

    Times are ``(step0 + step) * dt`` when the message carries ``step0`` (the
    :class:`~neurocb.runs.mcaplog.SpikeBatcher` does), which reproduces ``global_step * dt``
    exactly; otherwise ``t0 + step * dt``.

    Returns
    -------
    times_s : numpy.ndarray of float64
        Spike times in s of simulated time.
    neuron_ids : numpy.ndarray of int64
        Index of the neuron of each spike.
    """
    times: list[np.ndarray] = []
    neurons: list[np.ndarray] = []
    for _, msg in read_topic(path, f"/snn/{pop}/spikes"):
        step = np.asarray(msg["step"], dtype=np.int64)
        if "step0" in msg:
            times.append((msg["step0"] + step) * float(msg["dt"]))
        else:
            times.append(float(msg["t0"]) + step * float(msg["dt"]))
        neurons.append(np.asarray(msg["neuron"], dtype=np.int64))
    if not times:
        return np.empty(0, np.float64), np.empty(0, np.int64)
    t = np.concatenate(times).astype(np.float64)
    n = np.concatenate(neurons)
    order = np.argsort(t, kind="stable")
    return t[order], n[order]


def read_attachment(path: str | Path, name: str) -> bytes:
    """The data of the first attachment called ``name`` (e.g. ``"config.yaml"``).

    Raises
    ------
    KeyError
        If there is no such attachment.
    """
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        if reader is not None:
            records = reader.iter_attachments()
        else:
            records = (r for r in _scan(fh, {}) if isinstance(r, Attachment))
        for attachment in records:
            if attachment.name == name:
                return attachment.data
    raise KeyError(f"no attachment {name!r} in {path}")


def read_metadata(path: str | Path) -> dict[str, dict[str, str]]:
    """Every metadata record as ``{name: {key: value}}`` (values as stored, i.e. strings)."""
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        if reader is not None:
            records = reader.iter_metadata()
        else:
            records = (r for r in _scan(fh, {}) if isinstance(r, Metadata))
        return {m.name: dict(m.metadata) for m in records}


def repair(path: str | Path) -> dict[str, Any]:
    """Rewrite an MCAP file cut short (its process killed) into a complete, indexed one.

    Every record up to the last complete one is kept: schemas, channels, messages, attachments,
    metadata, in their order. The cut file is kept beside it as ``<name>.truncated``; the
    repaired file takes its name. A file that is already complete is left alone.

    Returns
    -------
    dict
        ``repaired`` (whether anything was rewritten), ``messages`` (how many the file now
        holds), ``kept_as`` (the cut file's new path, or None).
    """
    from mcap.writer import CompressionType, Writer

    path = Path(path)
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        if reader is not None:
            return {"repaired": False, "messages": reader.get_summary().statistics.message_count, "kept_as": None}
    fixed = path.with_name(path.name + ".repairing")
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    count = 0
    with open(path, "rb") as src, open(fixed, "wb") as dst:
        writer = Writer(dst, compression=CompressionType.ZSTD)
        writer.start(profile="", library="neurocb repair")
        for record in _scan(src, {}):
            if isinstance(record, Schema) and record.id not in schemas:
                schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
            elif isinstance(record, Channel) and record.id not in channels:
                channels[record.id] = writer.register_channel(record.topic, record.message_encoding,
                                                              schemas.get(record.schema_id, 0), dict(record.metadata))
            elif isinstance(record, Message) and record.channel_id in channels:
                writer.add_message(channels[record.channel_id], record.log_time, record.data, record.publish_time,
                                   record.sequence)
                count += 1
            elif isinstance(record, Attachment):
                writer.add_attachment(record.create_time, record.log_time, record.name, record.media_type, record.data)
            elif isinstance(record, Metadata):
                writer.add_metadata(record.name, dict(record.metadata))
        writer.finish()
    kept = path.with_name(path.name + ".truncated")
    path.replace(kept)
    fixed.replace(path)
    return {"repaired": True, "messages": count, "kept_as": str(kept)}
