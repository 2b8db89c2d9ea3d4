"""Read neurocb MCAP logs back: summaries, topics, spike rasters, and a run as plain arrays.

Reading uses the official ``mcap`` reader and its indexes when the file has a summary section
(every file :class:`~neurocb.runs.mcaplog.McapLogger` closes has one). A file without a summary,
or one cut short (e.g. the process was killed), is scanned record by record instead, keeping
everything up to the last complete chunk.

A run as arrays, from its log alone (the channels describe themselves, see
:data:`neurocb.runs.mcaplog.POPULATION_KEYS`)::

    from neurocb.runs import mcapread
    log = "runs/radial/<stamp>-radial/log.mcap"
    pops = mcapread.read_populations(log)        # {"DCN": Population(n, assemblies, times_s, neurons, ...)}
    dcn = pops["DCN"]
    dcn.spike_counts()                           # spikes per neuron
    dcn.neurons_of("x+")                         # the neurons of assembly x+ (population indices)
    reaches = mcapread.read_segments(log, "reach")  # [{"start", "stop", "condition", "direction", ...}]
    rates = mcapread.read_rates(log, "DCN")      # {"t_s", "length_s", "mean_hz", "assemblies": {...}, "n"}
    block = mcapread.to_neo(log)                 # neo.Block, one neo.Segment per recorded reach

Times are simulated time in s; neuron indices run 0..n-1 within their population.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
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
    yield from read_topics(path, [topic])[topic]


def read_topics(path: str | Path, topics: Sequence[str]) -> dict[str, list[tuple[float, dict[str, Any]]]]:
    """`read_topic` of several topics from one pass over the file (every topic sits in nearly
    every chunk, so each pass decompresses nearly all of it): ``{topic: [(t_s, message), ...]}``."""
    out: dict[str, list[tuple[float, dict[str, Any]]]] = {topic: [] for topic in topics}
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        if reader is not None:
            for _, channel, message in reader.iter_messages(topics=list(out)):
                out[channel.topic].append((message.log_time / 1e9, json.loads(message.data)))
            return out
        topic_of: dict[int, str] = {}
        found: list[Message] = []
        for record in _scan(fh, {}):
            if isinstance(record, Channel) and record.topic in out:
                topic_of[record.id] = record.topic
            elif isinstance(record, Message) and record.channel_id in topic_of:
                found.append(record)
        found.sort(key=lambda m: m.log_time)
        for message in found:
            out[topic_of[message.channel_id]].append((message.log_time / 1e9, json.loads(message.data)))
    return out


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
    return _spike_arrays(read_topic(path, f"/snn/{pop}/spikes"))


def _spike_arrays(messages) -> tuple[np.ndarray, np.ndarray]:
    times: list[np.ndarray] = []
    neurons: list[np.ndarray] = []
    for _, msg in messages:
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


MAGIC = b"\x89MCAP0\r\n"
"""The 8 bytes every MCAP file begins with."""


def is_mcap(path: str | Path) -> bool:
    """Whether the file at `path` begins as an MCAP file does (its magic bytes)."""
    with open(path, "rb") as fh:
        return fh.read(len(MAGIC)) == MAGIC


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

    Raises
    ------
    ValueError
        If the file is not an MCAP file at all (its first bytes are not MCAP's magic): there is
        nothing to recover, and the file is left as it is.
    """
    from mcap.writer import CompressionType, Writer

    path = Path(path)
    if not is_mcap(path):
        raise ValueError(f"{path}: not an MCAP file (it does not begin with MCAP's magic bytes); nothing to "
                         "repair, the file is left as it is")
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


def channel_metadata(path: str | Path) -> dict[str, dict[str, str]]:
    """Each topic's MCAP channel metadata, ``{topic: {key: value}}`` (strings, as stored)."""
    with open(path, "rb") as fh:
        reader = _indexed_reader(fh)
        if reader is not None:
            channels = reader.get_summary().channels.values()
        else:
            channels = [r for r in _scan(fh, {}) if isinstance(r, Channel)]
        return {c.topic: dict(c.metadata) for c in channels}


@dataclass
class Population:
    """One population's spikes as its log describes them.

    Attributes
    ----------
    name : str
    n : int
        Neurons, indexed 0..n-1.
    dt_s, window_s : float
        Simulation step and rate window (s).
    assemblies : dict
        ``{name: (start, stop)}``, half-open ranges of neuron indices, in config order.
    first_neuron : int or None
        Index of neuron 0 in the whole network.
    times_s : numpy.ndarray
        Every spike's time (s), sorted.
    neurons : numpy.ndarray
        The neuron of each spike.
    batches : numpy.ndarray
        (k, 2) start and end (s) of each logged rate batch (`read_rates`): the spans that were
        recorded (a span without spikes in it was silent, a span outside every batch was not
        recorded).
    """

    name: str
    n: int
    dt_s: float
    window_s: float
    assemblies: dict[str, tuple[int, int]]
    first_neuron: int | None
    times_s: np.ndarray
    neurons: np.ndarray
    batches: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))

    def spike_counts(self) -> np.ndarray:
        """Spikes per neuron (length n)."""
        return np.bincount(self.neurons, minlength=self.n)

    def neurons_of(self, assembly: str) -> np.ndarray:
        """Indices of the neurons of `assembly`."""
        start, stop = self.assemblies[assembly]
        return np.arange(start, stop)

    def assembly_labels(self) -> np.ndarray:
        """Each neuron's assembly name ('' where it belongs to none)."""
        labels = np.full(self.n, "", dtype=object)
        for name, (start, stop) in self.assemblies.items():
            labels[start:stop] = name
        return labels

    def trains(self, start: float | None = None, stop: float | None = None) -> list[np.ndarray]:
        """Each neuron's spike times (s, sorted), within ``[start, stop)`` where given."""
        inside = np.ones(self.times_s.size, bool)
        if start is not None:
            inside &= self.times_s >= start
        if stop is not None:
            inside &= self.times_s < stop
        t, n = self.times_s[inside], self.neurons[inside]
        order = np.lexsort((t, n))
        bounds = np.searchsorted(n[order], np.arange(self.n + 1))
        return [t[order[bounds[i]:bounds[i + 1]]] for i in range(self.n)]


def merged_spans(spans) -> np.ndarray:
    """``(K, 2)`` spans ``[start, end)`` (s) joined where one ends as the next begins (within 1 µs):
    one span per stretch of recording, e.g. per reach from a population's rate batches."""
    out: list[list[float]] = []
    for start, stop in sorted(map(tuple, np.asarray(spans, float).reshape(-1, 2))):
        if out and start <= out[-1][1] + 1e-6:
            out[-1][1] = max(out[-1][1], float(stop))
        else:
            out.append([float(start), float(stop)])
    return np.asarray(out, float).reshape(-1, 2)


_DESCRIBED_KEYS = {"n", "dt_s", "window_s", "assemblies"}


def _described(meta: dict[str, str], topic: str) -> dict[str, Any]:
    try:
        return {"n": int(meta["n"]), "dt_s": float(meta["dt_s"]), "window_s": float(meta["window_s"]),
                "assemblies": {k: (int(a), int(b)) for k, (a, b) in json.loads(meta["assemblies"]).items()},
                "first_neuron": int(meta["first_neuron"]) if "first_neuron" in meta else None}
    except (KeyError, ValueError, TypeError) as exc:
        raise ValueError(f"{topic}: the channel does not describe its population ({exc!r}); a log written "
                         f"before self-describing channels needs the run's config.yaml") from None


def read_population(path: str | Path, pop: str, metadata: dict[str, dict[str, str]] | None = None) -> Population:
    """Population `pop`'s spikes and what its channel says of it.

    Raises
    ------
    KeyError
        If the log has no ``/snn/<pop>/spikes``.
    ValueError
        If the channel carries no description (a log of an older version).
    """
    topic = f"/snn/{pop}/spikes"
    meta = (metadata if metadata is not None else channel_metadata(path))
    if topic not in meta:
        raise KeyError(f"no {topic} in {path}")
    return _population(pop, _described(meta[topic], topic),
                       read_topics(path, [topic, f"/snn/{pop}/rate"]))


def _population(pop: str, described: dict[str, Any], messages: dict[str, list]) -> Population:
    times, neurons = _spike_arrays(messages[f"/snn/{pop}/spikes"])
    return Population(name=pop, times_s=times, neurons=neurons,
                      batches=_rates(messages[f"/snn/{pop}/rate"])["batches"], **described)


def described_populations(path: str | Path, metadata: dict[str, dict[str, str]] | None = None) -> dict[str, dict]:
    """What each spike channel that describes itself says of its population, in channel order:
    ``{pop: {"n", "dt_s", "window_s", "assemblies", "first_neuron"}}`` (a log of an older
    version, whose channels carry no full description, gives ``{}``)."""
    meta = metadata if metadata is not None else channel_metadata(path)
    return {topic.split("/")[2]: _described(m, topic) for topic, m in meta.items()
            if topic.startswith("/snn/") and topic.endswith("/spikes") and _DESCRIBED_KEYS <= m.keys()}


def read_populations(path: str | Path) -> dict[str, Population]:
    """Every described population of the log (:func:`read_population`), in channel order."""
    described = described_populations(path)
    messages = read_topics(path, [f"/snn/{pop}/{kind}" for pop in described for kind in ("spikes", "rate")])
    return {pop: _population(pop, d, messages) for pop, d in described.items()}


def read_segments(path: str | Path, kind: str | None = None) -> list[dict[str, Any]]:
    """The protocol's segments (``/protocol/segment``: reaches, babbling moves), by start time,
    each ``{"kind", "start", "stop", ...}`` (s); only those of `kind` if given."""
    from .mcaplog import SEGMENT_TOPIC

    found = [msg for _, msg in read_topic(path, SEGMENT_TOPIC) if kind is None or msg.get("kind") == kind]
    return sorted(found, key=lambda m: m["start"])


def read_rates(path: str | Path, pop: str) -> dict[str, Any]:
    """Population `pop`'s windowed rates as arrays, from either rate schema on ``/snn/<pop>/rate``
    (``neurocb.PopulationRateSeries`` batches, or one ``neurocb.PopulationRate`` message per
    window): ``t_s`` (window starts), ``length_s``, ``mean_hz``, ``assemblies``
    ``{name: mean_hz}`` (batches only; a topic carries one schema) and ``n``, the neurons a
    message's ``rate_hz`` lists (None if none does); NaN where a window had no value; and
    ``batches``, ``(k, 2)`` start and end (s) of each batch: the spans in which `pop` ran and was
    recorded. A
    ``PopulationRate`` message of a version that logged no ``t0`` counts from its log time."""
    return _rates(read_topic(path, f"/snn/{pop}/rate"))


def _rates(messages) -> dict[str, Any]:
    t, length, mean, assemblies, n, batches = [], [], [], {}, None, []
    for log_t, msg in messages:
        if n is None and msg.get("rate_hz") is not None:
            n = len(msg["rate_hz"])
        if "t" not in msg:
            t.append(msg.get("t0", log_t))
            length.append(msg.get("window", np.nan))
            mean.append(msg.get("mean_hz"))
            continue
        batches.append((msg["t0"], msg["t_end"]))
        t += msg["t"]
        length += msg.get("length") or list(np.diff(np.append(msg["t"], msg["t_end"])))
        mean += msg["mean_hz"]
        for a in msg["assemblies"]:
            assemblies.setdefault(a["name"], []).extend(a["mean_hz"])
    as_float = lambda v: np.array([np.nan if x is None else x for x in v], float)  # noqa: E731
    return {"t_s": np.asarray(t, float), "length_s": np.asarray(length, float), "mean_hz": as_float(mean),
            "assemblies": {k: as_float(v) for k, v in assemblies.items()}, "n": n,
            "batches": np.asarray(batches, float).reshape(-1, 2)}


def to_neo(path: str | Path):
    """The log's spikes as a ``neo.Block`` (needs the optional ``neo`` package).

    One ``neo.Segment`` per logged segment (a reach) during which spikes were recorded, or one
    over everything recorded if the log has no segments; in it one ``SpikeTrain`` per neuron of
    each population (annotated ``population``, ``neuron``, ``assembly``), ``t_start``/``t_stop``
    the segment's. The block has one ``neo.Group`` per population gathering its trains, and the
    segments carry the segment's fields as annotations.

    Raises
    ------
    ImportError
        If neo is not installed (``pip install neo``).
    """
    try:
        import neo
        import quantities as pq
    except ImportError as exc:
        raise ImportError("to_neo needs the optional package neo (pip install neo)") from exc
    from neo.core.spiketrainlist import SpikeTrainList

    pops = read_populations(path)
    block = neo.Block(name=str(path), file_origin=str(path))
    by_population: dict[str, list] = {name: [] for name in pops}
    spans = read_segments(path)
    recorded = [b for p in pops.values() for b in p.batches]
    labels = {name: p.assembly_labels() for name, p in pops.items()}
    if not spans and recorded:
        spans = [{"kind": "recording", "start": min(b[0] for b in recorded), "stop": max(b[1] for b in recorded)}]
    for span in spans:
        start, stop = float(span["start"]), float(span["stop"])
        if not any(b[0] < stop and b[1] > start for b in recorded):
            continue
        fields = {k: v for k, v in span.items() if k not in ("start", "stop") and isinstance(v, (str, int, float, bool))}
        seg = neo.Segment(name=f"{span.get('kind', 'segment')} {len(block.segments)}", **fields)
        trains = []
        for name, p in pops.items():
            for i, train in enumerate(p.trains(start, stop)):
                trains.append(neo.SpikeTrain(train, units=pq.s, t_start=start * pq.s, t_stop=stop * pq.s,
                                             name=f"{name}[{i}]", population=name, neuron=i, assembly=labels[name][i]))
                by_population[name].append(trains[-1])
        seg.spiketrains = SpikeTrainList(items=trains)
        block.segments.append(seg)
    for name, trains in by_population.items():
        group = neo.Group(name=name, allowed_types=[neo.SpikeTrain], n=pops[name].n)
        group.spiketrains = SpikeTrainList(items=trains)
        block.groups.append(group)
    block.create_relationship()
    block.check_relationships()
    return block
