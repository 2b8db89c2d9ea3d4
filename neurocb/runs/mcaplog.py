"""MCAP logging of one run (docs/architecture.md, "MCAP logs").

Every channel is JSON-encoded with a ``jsonschema`` schema and written in zstd-compressed chunks.
Time stamps are *simulated* time: ``log_time = publish_time = round(t_s * 1e9)`` ns, so a log
replays identically however fast the simulation ran. Topics:

``/snn/<pop>/spikes``  ``neurocb.SpikeBatch``, one message per population per batch (the
                       network recorder: 1 s, or up to the end of a reach; the
                       :class:`SpikeBatcher`: 10 ms windows)
``/snn/<pop>/rate``    ``neurocb.PopulationRateSeries`` (:meth:`McapLogger.rate_series`: mean
                       rates per 10 ms window over a batch, with their times and lengths) or
                       ``neurocb.PopulationRate`` (:meth:`McapLogger.rates`: one rate vector
                       over the window that starts at the log time)
``/arm/joints``        ``foxglove.JointStates``
``/arm/ee``, ``/target`` (any pose topic)  ``foxglove.PoseInFrame``
``/tf``                ``foxglove.FrameTransforms`` (the arm's bodies in the world frame)
``/scene``             ``foxglove.SceneUpdate`` (the arm's shapes, the marker, the target)
camera topics          ``foxglove.CompressedImage``
``/protocol/phase`` (any event topic)      ``neurocb.Event``
``/protocol/segment``  ``neurocb.Segment``: a reach (or babbling move) that ended, with its start
                       and stop, logged at its stop

Self-description: :meth:`McapLogger.population` registers a population's spike and rate
channels with MCAP channel metadata (:data:`POPULATION_KEYS`: size, assemblies, step, window,
units), so a reader needs nothing but the log (:func:`neurocb.runs.mcapread.read_population`).
"""

from __future__ import annotations

import base64
import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata as _metadata
from pathlib import Path
from typing import Any

import numpy as np
from mcap.writer import CompressionType, Writer

from . import schemas
from .jsonio import dumps_compact, to_jsonable

IMAGE_FORMATS = ("jpeg", "png", "webp", "avif")

SEGMENT_TOPIC = "/protocol/segment"

POPULATION_KEYS = ("population", "n", "assemblies", "dt_s", "window_s", "first_neuron", "units")
"""Channel metadata of ``/snn/<pop>/spikes`` and ``/snn/<pop>/rate`` (MCAP metadata values are
strings; numbers and maps are their JSON text): ``n`` neurons, indexed 0..n-1 in the messages;
``assemblies`` ``{name: [start, stop)}`` in those indices; ``dt_s`` the simulation step;
``window_s`` the rate window; ``first_neuron`` the population's first index in the whole network;
``units`` what each message field is measured in."""

_UNITS = {
    "/spikes": {"t0": "s", "dt": "s", "step0": "steps of dt", "step": "steps of dt after t0",
                "neuron": "index within the population"},
    "/rate": {"t0": "s", "window": "s", "t_end": "s", "t": "s", "length": "s", "mean_hz": "Hz",
              "rate_hz": "Hz"},
}


def sim_time_ns(t_s: float) -> int:
    """Simulated time in s → MCAP time stamp in ns (rounded, so 0.3 s is exactly 300 000 000).

    Raises
    ------
    ValueError
        If ``t_s`` is negative or not finite (MCAP times are unsigned 64-bit).
    """
    t = float(t_s)
    if not math.isfinite(t) or t < 0:
        raise ValueError(f"simulated time must be finite and >= 0 s, got {t_s!r}")
    return int(round(t * 1e9))


def _stamp(ns: int) -> dict[str, int]:
    sec, nsec = divmod(ns, 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _floats(values: Any, n: int | None, what: str) -> list:
    arr = np.asarray(values, dtype=np.float64).ravel()
    if n is not None and arr.size != n:
        raise ValueError(f"{what} needs {n} values, got {arr.size}")
    return to_jsonable(arr)


def _check_name(pop: str) -> str:
    if not pop or "/" in pop:
        raise ValueError(f"population name must be non-empty without '/', got {pop!r}")
    return pop


def _library_id() -> str:
    try:
        return f"neurocb/{_metadata.version('neurocb')}"
    except _metadata.PackageNotFoundError:
        return "neurocb"


class McapLogger:
    """Write one run's time series to an MCAP file.

    Channels are registered lazily, the first time a topic is written; a topic keeps the schema
    it was created with. The file is valid MCAP only after :meth:`close` (which flushes spike
    batchers and writes the summary), so use the logger as a context manager or close it in a
    ``finally``; :func:`neurocb.runs.start_run` does.

    Parameters
    ----------
    path
        Output file; created or truncated.
    chunk_size
        Uncompressed bytes per chunk before it is compressed and written.
    """

    def __init__(self, path: str | Path, *, chunk_size: int = 1 << 20) -> None:
        self.path = Path(path)
        self._file = open(self.path, "wb")
        try:
            self._writer = Writer(
                self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD
            )
            self._writer.start(profile="", library=_library_id())
        except BaseException:
            self._file.close()
            raise
        self._schema_ids: dict[str, int] = {}
        self._channels: dict[str, tuple[int, str]] = {}
        self._sequence: dict[int, int] = {}
        self._batchers: list[SpikeBatcher] = []
        self._closed = False

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._closed

    def _channel(self, topic: str, schema_name: str, metadata: Mapping[str, str] | None = None) -> int:
        known = self._channels.get(topic)
        if known is not None:
            if known[1] != schema_name:
                raise ValueError(f"topic {topic!r} already carries {known[1]}, not {schema_name}")
            return known[0]
        schema_id = self._schema_ids.get(schema_name)
        if schema_id is None:
            data = json.dumps(schemas.SCHEMAS[schema_name]).encode()
            schema_id = self._writer.register_schema(schema_name, "jsonschema", data)
            self._schema_ids[schema_name] = schema_id
        channel_id = self._writer.register_channel(topic, "json", schema_id, dict(metadata or {}))
        self._channels[topic] = (channel_id, schema_name)
        return channel_id

    def population(
        self,
        pop: str,
        n: int,
        *,
        dt_s: float,
        window_s: float,
        assemblies: Mapping[str, tuple[int, int]] | None = None,
        first_neuron: int | None = None,
    ) -> None:
        """Register ``/snn/<pop>/spikes`` and ``/snn/<pop>/rate`` with what they describe as
        channel metadata (:data:`POPULATION_KEYS`); call before the population's first message.

        Parameters
        ----------
        pop
            Population name.
        n
            Number of neurons; messages index them 0..n-1.
        dt_s, window_s
            Simulation step and rate window, s.
        assemblies
            ``{name: (start, stop)}``, half-open ranges of population indices.
        first_neuron
            Index of the population's neuron 0 in the whole network, if it is part of one.

        Raises
        ------
        ValueError
            If a channel of ``pop`` already exists (its metadata can no longer be set), or an
            assembly lies outside 0..n.
        """
        name = _check_name(pop)
        ranges = {}
        for aname, (start, stop) in (assemblies or {}).items():
            if not 0 <= int(start) <= int(stop) <= n:
                raise ValueError(f"{pop}: assembly {aname!r} [{start}, {stop}) lies outside 0..{n}")
            ranges[str(aname)] = [int(start), int(stop)]
        common = {"population": name, "n": str(int(n)), "assemblies": json.dumps(ranges),
                  "dt_s": repr(float(dt_s)), "window_s": repr(float(window_s))}
        if first_neuron is not None:
            common["first_neuron"] = str(int(first_neuron))
        for suffix, schema_name in (("/spikes", schemas.SPIKE_BATCH), ("/rate", schemas.POPULATION_RATE_SERIES)):
            topic = f"/snn/{name}{suffix}"
            if topic in self._channels:
                raise ValueError(f"topic {topic!r} is already registered; describe {pop!r} before logging it")
            self._channel(topic, schema_name, {**common, "units": json.dumps(_UNITS[suffix])})

    def _emit(self, topic: str, schema_name: str, ns: int, payload: dict) -> None:
        if self._closed:
            raise RuntimeError(f"McapLogger for {self.path} is closed")
        channel_id = self._channel(topic, schema_name)
        seq = self._sequence.get(channel_id, 0)
        self._sequence[channel_id] = seq + 1
        self._writer.add_message(
            channel_id, log_time=ns, data=dumps_compact(payload), publish_time=ns, sequence=seq
        )

    def spikes(
        self,
        pop: str,
        t0_s: float,
        dt_s: float,
        neuron: np.ndarray,
        step: np.ndarray,
        *,
        step0: int | None = None,
    ) -> None:
        """Log a window of spikes of population ``pop`` on ``/snn/<pop>/spikes``.

        Parameters
        ----------
        pop
            Population name.
        t0_s
            Window start in s of simulated time; the message's log time.
        dt_s
            Simulation step in s.
        neuron, step
            Equal-length integer arrays: spike ``k`` is neuron ``neuron[k]`` at
            ``t0_s + step[k] * dt_s``.
        step0
            Global step index of ``t0_s``, when known; lets readers recover spike times as
            ``(step0 + step) * dt`` exactly.
        """
        neuron = np.asarray(neuron).ravel()
        step = np.asarray(step).ravel()
        if neuron.shape != step.shape:
            raise ValueError(f"neuron ({neuron.size}) and step ({step.size}) differ in length")
        if neuron.size and (neuron.min() < 0 or step.min() < 0):
            raise ValueError("neuron and step indices must be >= 0")
        payload: dict[str, Any] = {"t0": float(t0_s), "dt": float(dt_s)}
        if step0 is not None:
            payload["step0"] = int(step0)
        payload["neuron"] = neuron.astype(np.int64).tolist()
        payload["step"] = step.astype(np.int64).tolist()
        topic = f"/snn/{_check_name(pop)}/spikes"
        self._emit(topic, schemas.SPIKE_BATCH, sim_time_ns(t0_s), payload)

    def spike_batcher(self, dt_s: float = 1e-3, window_s: float = 0.01) -> SpikeBatcher:
        """A :class:`SpikeBatcher` writing to this logger, flushed by :meth:`close`."""
        batcher = SpikeBatcher(self, dt_s=dt_s, window_s=window_s)
        self._batchers.append(batcher)
        return batcher

    def rates(self, pop: str, t_s: float, rates_hz: np.ndarray, window_s: float) -> None:
        """Log per-neuron firing rates in Hz of ``pop`` over ``[t_s, t_s + window_s)`` on
        ``/snn/<pop>/rate``, at log time ``t_s`` (the window's start)."""
        if not window_s > 0:
            raise ValueError(f"window_s must be > 0, got {window_s!r}")
        rates = np.asarray(rates_hz, dtype=np.float64).ravel()
        mean = float(rates.mean()) if rates.size else None
        payload = {"t0": float(t_s), "window": float(window_s), "rate_hz": to_jsonable(rates),
                   "mean_hz": to_jsonable(mean)}
        topic = f"/snn/{_check_name(pop)}/rate"
        self._emit(topic, schemas.POPULATION_RATE, sim_time_ns(t_s), payload)

    def rate_series(
        self,
        pop: str,
        t0_s: float,
        window_s: float,
        t_s: np.ndarray,
        mean_hz: np.ndarray,
        *,
        t_end_s: float | None = None,
        assemblies: Mapping[str, np.ndarray] | None = None,
        rate_hz: np.ndarray | None = None,
    ) -> None:
        """Log a batch of windowed rates of ``pop`` on ``/snn/<pop>/rate``, at log time ``t0_s``.

        One message carries a short series instead of one message per window: the windows'
        start times ``t`` make it a time series in Foxglove's Plot panel ("Message path" x-axis,
        x ``.t[:]``, y ``.mean_hz[:]``) although the batch has a single log time.

        Parameters
        ----------
        pop
            Population name.
        t0_s
            Batch start in s of simulated time.
        window_s
            Rate window in s.
        t_s, mean_hz
            Start time of each window (s) and the population's mean rate in it (Hz).
        t_end_s
            End of the batch (s); window k spans ``[t[k], t[k+1])``, the last ends here (so it
            may be shorter than `window_s`; each window's length is logged as ``length``).
            Default: the last window's start + `window_s`.
        assemblies
            ``{assembly: mean rate per window}`` (Hz), listed as ``{"name", "mean_hz"}``
            objects so Foxglove paths can filter them (``.assemblies[:]{name=="x+"}``).
        rate_hz
            Each neuron's rate over the whole batch (Hz).
        """
        t = np.asarray(t_s, dtype=np.float64).ravel()
        mean = np.asarray(mean_hz, dtype=np.float64).ravel()
        if t.shape != mean.shape:
            raise ValueError(f"t_s ({t.size}) and mean_hz ({mean.size}) differ in length")
        end = float(t[-1] + window_s) if t_end_s is None and t.size else float(t0_s if t_end_s is None else t_end_s)
        payload: dict[str, Any] = {
            "t0": float(t0_s),
            "window": float(window_s),
            "t_end": end,
            "t": to_jsonable(t),
            "length": to_jsonable(np.round(np.diff(np.append(t, end)), 9)),
            "mean_hz": to_jsonable(mean),
            "assemblies": [
                {"name": str(name), "mean_hz": _floats(values, t.size, f"assembly {name!r}")}
                for name, values in (assemblies or {}).items()
            ],
        }
        if rate_hz is not None:
            payload["rate_hz"] = _floats(rate_hz, None, "rate_hz")
        topic = f"/snn/{_check_name(pop)}/rate"
        self._emit(topic, schemas.POPULATION_RATE_SERIES, sim_time_ns(t0_s), payload)

    def joints(
        self, t_s: float, names: Sequence[str], position: np.ndarray, velocity: np.ndarray
    ) -> None:
        """Log the arm's joint angles (rad) and velocities (rad/s) on ``/arm/joints`` as
        ``foxglove.JointStates`` (plot ``/arm/joints.joints[:]{name=="shoulder_pan_joint"}.position``)."""
        names = [str(n) for n in names]
        ns = sim_time_ns(t_s)
        q = _floats(position, len(names), "position")
        qdot = _floats(velocity, len(names), "velocity")
        payload = {
            "timestamp": _stamp(ns),
            "joints": [{"name": n, "position": a, "velocity": v} for n, a, v in zip(names, q, qdot)],
        }
        self._emit("/arm/joints", schemas.JOINT_STATES, ns, payload)

    def transforms(
        self,
        t_s: float,
        children: Sequence[str],
        translation: np.ndarray,
        rotation_xyzw: np.ndarray,
        parent: str = "world",
        topic: str = "/tf",
    ) -> None:
        """Log ``foxglove.FrameTransforms``: frame ``children[k]`` at ``translation[k]`` (m) and
        ``rotation_xyzw[k]`` (unit quaternion) in frame ``parent``; Foxglove's 3-D panel places
        everything logged in those frames (e.g. :meth:`scene` entities) by them."""
        children = [str(c) for c in children]
        ns = sim_time_ns(t_s)
        p = np.asarray(translation, np.float64).reshape(len(children), 3)
        r = np.asarray(rotation_xyzw, np.float64).reshape(len(children), 4)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(r))):
            raise ValueError("transforms must be finite")
        stamp = _stamp(ns)
        payload = {"transforms": [
            {"timestamp": stamp, "parent_frame_id": str(parent), "child_frame_id": c,
             "translation": dict(zip("xyz", pk.tolist())), "rotation": dict(zip("xyzw", rk.tolist()))}
            for c, pk, rk in zip(children, p, r)]}
        self._emit(topic, schemas.FRAME_TRANSFORMS, ns, payload)

    def scene(self, t_s: float, entities: Sequence[Mapping[str, Any]], topic: str = "/scene") -> None:
        """Log a ``foxglove.SceneUpdate`` that adds or replaces `entities`, stamped ``t_s``.

        Each entity is a mapping ``{"id", "frame_id", "shapes", "frame_locked"}`` (the last
        optional, default True), drawn as :func:`scene_entity` says.
        """
        ns = sim_time_ns(t_s)
        stamp = _stamp(ns)
        built = [scene_entity(e["id"], e["frame_id"], e["shapes"], frame_locked=e.get("frame_locked", True))
                 for e in entities]
        self._emit(topic, schemas.SCENE_UPDATE, ns, {"deletions": [], "entities": [{**e, "timestamp": stamp} for e in built]})

    def pose(
        self,
        topic: str,
        t_s: float,
        position_xyz: Sequence[float],
        frame_id: str = "world",
        orientation_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    ) -> None:
        """Log a ``foxglove.PoseInFrame`` (position in m) on ``topic``, e.g. ``/arm/ee``."""
        ns = sim_time_ns(t_s)
        payload = {"timestamp": _stamp(ns), "frame_id": str(frame_id),
                   "pose": _pose(position_xyz, orientation_xyzw, ("position_xyz", "orientation_xyzw"))}
        self._emit(topic, schemas.POSE_IN_FRAME, ns, payload)

    def image(
        self,
        topic: str,
        t_s: float,
        data: bytes,
        format: str = "png",
        frame_id: str = "camera",
    ) -> None:
        """Log an encoded camera frame as ``foxglove.CompressedImage`` (base64 ``data``)."""
        if format not in IMAGE_FORMATS:
            raise ValueError(f"image format must be one of {IMAGE_FORMATS}, got {format!r}")
        ns = sim_time_ns(t_s)
        payload = {
            "timestamp": _stamp(ns),
            "frame_id": str(frame_id),
            "data": base64.b64encode(bytes(data)).decode("ascii"),
            "format": format,
        }
        self._emit(topic, schemas.COMPRESSED_IMAGE, ns, payload)

    def event(self, topic: str, t_s: float, payload: Mapping[str, Any]) -> None:
        """Log a free-form JSON object on ``topic``, e.g. ``/protocol/phase``."""
        self._emit(topic, schemas.EVENT, sim_time_ns(t_s), to_jsonable(dict(payload)))

    def segment(self, start_s: float, stop_s: float, kind: str, fields: Mapping[str, Any] | None = None) -> None:
        """Log a finished segment of the protocol (a reach, a babbling move) on
        ``/protocol/segment``, at its stop: ``{"kind", "start", "stop", **fields}`` (times in s).

        Raises
        ------
        ValueError
            If ``stop_s`` is before ``start_s`` or ``fields`` reuses ``kind``, ``start`` or ``stop``.
        """
        if not stop_s >= start_s:
            raise ValueError(f"segment stop {stop_s!r} s is before its start {start_s!r} s")
        extra = dict(fields or {})
        clash = {"kind", "start", "stop"}.intersection(extra)
        if clash:
            raise ValueError(f"segment fields {sorted(clash)} are set by segment() itself")
        payload = {"kind": str(kind), "start": float(start_s), "stop": float(stop_s), **to_jsonable(extra)}
        self._emit(SEGMENT_TOPIC, schemas.SEGMENT, sim_time_ns(stop_s), payload)

    def attach(self, name: str, data: bytes, media_type: str) -> None:
        """Attach a file (e.g. the resolved config) to the log, at simulated time 0."""
        if self._closed:
            raise RuntimeError(f"McapLogger for {self.path} is closed")
        self._writer.add_attachment(
            create_time=time.time_ns(), log_time=0, name=name, media_type=media_type, data=data
        )

    def attach_text(self, name: str, text: str, media_type: str = "text/plain") -> None:
        """Attach UTF-8 text, e.g. ``attach_text("config.yaml", yaml, "application/yaml")``."""
        self.attach(name, text.encode("utf-8"), media_type)

    def metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """Record a named metadata map; non-string values are stored as their JSON text."""
        if self._closed:
            raise RuntimeError(f"McapLogger for {self.path} is closed")
        record = {
            str(k): v if isinstance(v, str) else dumps_compact(to_jsonable(v)).decode()
            for k, v in data.items()
        }
        self._writer.add_metadata(name, record)

    def close(self) -> None:
        """Flush spike batchers, write the summary and close the file. Safe to call twice."""
        if self._closed:
            return
        try:
            for batcher in self._batchers:
                batcher.flush()
        finally:
            self._closed = True
            try:
                self._writer.finish()
            finally:
                self._file.close()

    def __enter__(self) -> McapLogger:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _pose(pos: Sequence[float], quat_xyzw: Sequence[float], names: tuple[str, str] = ("pos", "quat_xyzw")) -> dict:
    """A ``foxglove.Pose``; `names` are the arguments an error about them names."""
    return {"position": dict(zip("xyz", _floats(pos, 3, names[0]))),
            "orientation": dict(zip("xyzw", _floats(quat_xyzw, 4, names[1])))}


def _color(rgba: Sequence[float]) -> dict:
    return dict(zip("rgba", _floats(np.clip(np.asarray(rgba, float), 0.0, 1.0), 4, "rgba")))


SHAPES = {"sphere": "spheres", "cylinder": "cylinders", "cube": "cubes", "line": "lines"}
"""Shape kinds :func:`scene_entity` draws, and the ``foxglove.SceneEntity`` field of each."""


def scene_entity(entity_id: str, frame_id: str, shapes: Sequence[Mapping[str, Any]], *,
                 frame_locked: bool = True) -> dict:
    """A ``foxglove.SceneEntity`` (without its time stamp, which :meth:`McapLogger.scene` adds).

    The shapes are plain mappings, so that whoever describes a scene (``neurocb.robot.bodies``,
    the protocols) needs to know nothing of Foxglove's messages.

    Parameters
    ----------
    entity_id
        Identifier; a later entity with the same id replaces this one.
    frame_id
        Frame the shapes' poses are given in (e.g. a body's frame of :meth:`McapLogger.transforms`).
    shapes
        Mappings with ``kind`` (:data:`SHAPES`), ``rgba`` (0-1) and, for a solid, ``pos``,
        ``quat_xyzw`` and ``size`` (m: a sphere's or a cylinder's diameters and length, a cube's
        edges); for a ``line``, ``points`` (m, an (n, 3) strip) and ``thickness`` (m).
    frame_locked
        Follow the frame as it moves (the arm's links), rather than stay where it was.
    """
    entity: dict[str, Any] = {"frame_id": str(frame_id), "id": str(entity_id), "lifetime": {"sec": 0, "nsec": 0},
                              "frame_locked": bool(frame_locked), "metadata": [],
                              **{k: [] for k in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles",
                                                 "texts", "models")}}
    for shape in shapes:
        kind = shape["kind"]
        if kind not in SHAPES:
            raise ValueError(f"shape kind must be one of {sorted(SHAPES)}, got {kind!r}")
        if kind == "line":
            points = np.asarray(shape["points"], float).reshape(-1, 3)
            entity["lines"].append({
                "type": 0, "pose": _pose((0, 0, 0), (0, 0, 0, 1)), "thickness": float(shape["thickness"]),
                "scale_invariant": False, "points": [dict(zip("xyz", _floats(pt, 3, "point"))) for pt in points],
                "color": _color(shape["rgba"]), "colors": [], "indices": []})
            continue
        primitive = {"pose": _pose(shape["pos"], shape["quat_xyzw"]),
                     "size": dict(zip("xyz", _floats(shape["size"], 3, "size"))), "color": _color(shape["rgba"])}
        if kind == "cylinder":
            primitive.update(bottom_scale=1.0, top_scale=1.0)
        entity[SHAPES[kind]].append(primitive)
    return entity


@dataclass
class _Window:
    index: int
    last_step: int
    neurons: list[np.ndarray] = field(default_factory=list)
    steps: list[np.ndarray] = field(default_factory=list)


class SpikeBatcher:
    """Collect per-step spikes and write one message per population per window.

    Logging every 1 ms step as its own message would cost a record header per step per
    population; batching into windows (10 ms by default, docs/architecture.md "MCAP logs") keeps logs small and
    still exact. A window is written when a later window's step arrives for that population, or
    on :meth:`flush`. A window in which :meth:`add` was called but nothing fired is written with
    empty arrays, so "silent" and "not recorded" stay distinguishable.

    Parameters
    ----------
    logger
        Destination.
    dt_s
        Simulation step in s.
    window_s
        Window length in s; must be a whole number of steps.
    """

    def __init__(self, logger: McapLogger, dt_s: float = 1e-3, window_s: float = 0.01) -> None:
        if dt_s <= 0 or window_s <= 0:
            raise ValueError("dt_s and window_s must be > 0")
        ratio = window_s / dt_s
        steps = int(round(ratio))
        if steps < 1 or abs(steps - ratio) > 1e-9 * ratio:
            raise ValueError(f"window_s={window_s} is not a whole number of dt_s={dt_s} steps")
        self.logger = logger
        self.dt_s = float(dt_s)
        self.window_steps = steps
        self._pending: dict[str, _Window] = {}

    def add(self, pop: str, step: int, neurons: np.ndarray) -> None:
        """Record the spikes of ``pop`` at global step ``step``.

        Parameters
        ----------
        pop
            Population name.
        step
            Global step index (time ``step * dt_s``); non-decreasing per population.
        neurons
            Indices of the neurons that fired, or a boolean mask over the population.
        """
        step = int(step)
        if step < 0:
            raise ValueError(f"step must be >= 0, got {step}")
        index = step // self.window_steps
        window = self._pending.get(pop)
        if window is not None and step < window.last_step:
            raise ValueError(f"{pop}: step {step} is before step {window.last_step}")
        if window is not None and index != window.index:
            self._write(pop, window)
            window = None
        if window is None:
            window = self._pending[pop] = _Window(index=index, last_step=step)
        window.last_step = step
        ids = np.asarray(neurons)
        if ids.dtype == bool:
            ids = np.flatnonzero(ids)
        ids = ids.ravel().astype(np.int64)
        if ids.size:
            window.neurons.append(ids)
            window.steps.append(np.full(ids.size, step - index * self.window_steps, np.int64))

    def _write(self, pop: str, window: _Window) -> None:
        step0 = window.index * self.window_steps
        empty = np.empty(0, np.int64)
        self.logger.spikes(
            pop,
            t0_s=step0 * self.dt_s,
            dt_s=self.dt_s,
            neuron=np.concatenate(window.neurons) if window.neurons else empty,
            step=np.concatenate(window.steps) if window.steps else empty,
            step0=step0,
        )

    def flush(self) -> None:
        """Write every pending (partial) window."""
        pending, self._pending = self._pending, {}
        for pop, window in pending.items():
            self._write(pop, window)
