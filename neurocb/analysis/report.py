"""Figures of a run directory: read ``log.mcap`` and ``config.yaml``, write PNGs to ``figures/``.

The reading goes through :mod:`neurocb.runs` (``summarize``, ``described_populations``, ``spike_raster``,
``read_rates``, ``read_topic``);
the drawing through the pure functions of :mod:`neurocb.analysis.plots`. Population sizes and
assemblies come from the run's resolved ``config.yaml``: a ``kind: network`` config, a
``kind: dm`` one (network under ``network:``) or a ``kind: experiment`` one (cerebellum under
``cerebellum:``, DM under ``dm:``); populations the config does not name get their size from
their spike channel's description (``n``, ``assemblies``), or, in a log too old to have one, from the spikes
(largest neuron id + 1).

Files written (``RUN_DIR/figures/``), for a run without reaches (e.g. ``neurocb simulate``):

``raster.png``           stacked population rasters, assemblies shaded
``rates_over_time.png``  population mean rate and busiest neuron's rate, both averaged over a
                         window that grows with the span (50 ms for 2 s, 200 ms for 10 s; see
                         :func:`smoothing_for`), against the paper's values (docs/model.md §10)
``trajectory.png``       only if ``/arm/ee`` poses were logged: path in the motion plane (world
                         x, y) and distance to ``/target``

For an experiment stage made of reaches (a radial test, a cerebellar training; `phases`), per
phase instead (the test's conditions; the start, middle and end of training), each drawn over
one reach so that it can be read: ``raster_<phase>.png`` and ``rates_over_time_<phase>.png`` of
the phase's first reach the network ran in, and ``distance_to_target.png`` with every reach, a
panel per phase. The rates printed beside the paper's are :mod:`neurocb.analysis.rates` over the
network time recorded, the windows metrics.json's rates are over.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..runs import described_populations, merged_spans, peek_run, read_rates, read_topic, spike_raster, summarize
from ..runs.atomic import save_figure
from .phases import Reach, phase_order, radial_test_reaches, training_reaches
from .rates import RunRates, clip_spans, rates_over, what_was_recorded

FIGURES_DIR = "figures"
RATE_BIN_S = 0.01
MEAN_RATE_SMOOTH_S = 0.05
RAW_RATES_UP_TO_S = 4.0
_NICE_S = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)


def smoothing_for(span_s: float) -> float:
    """Rate smoothing window for a plot spanning ``span_s``: about span/50, at least 50 ms.

    2 s → 50 ms, 10 s → 200 ms, 60 s → 1 s: enough samples to follow changes of input
    (held 200–500 ms by the default schedules) without drawing 10 ms sampling noise.
    """
    target = max(MEAN_RATE_SMOOTH_S, span_s / 50.0)
    return next((v for v in _NICE_S if v >= target * 0.999), _NICE_S[-1])
DPI = 130


@dataclass
class RunData:
    """What the figures of one run need, read from its directory.

    Attributes
    ----------
    run_dir
        The run directory.
    populations
        Populations shown, in config order.
    sizes
        ``{pop: N}``.
    assemblies
        ``{pop: {name: (start, stop)}}`` neuron index ranges, ``stop`` exclusive.
    spikes
        ``{pop: (times_s, neuron_ids)}`` inside ``[t0, t1]``.
    rate_times, rates
        ``{pop: window times (s)}`` and ``{pop: population mean rate (Hz)}`` from
        ``/snn/<pop>/rate`` inside ``[t0, t1]``.
    t0, t1
        Time window in s.
    ee, target
        ``(times_s, (N, 3) positions in m)`` of ``/arm/ee`` and ``/target``, or ``None``.
    spans, spans_what
        ``(K, 2)`` log-time spans (s) in which the network ran and was recorded, inside
        ``[t0, t1]`` (:func:`~neurocb.analysis.rates.recorded_spans`), and what they are.
    reaches
        The reaches of an experiment stage inside ``[t0, t1]`` (:mod:`~neurocb.analysis.phases`),
        empty for other runs.
    """

    run_dir: Path
    populations: list[str]
    sizes: dict[str, int]
    assemblies: dict[str, dict[str, tuple[int, int]]]
    spikes: dict[str, tuple[np.ndarray, np.ndarray]]
    rate_times: dict[str, np.ndarray]
    rates: dict[str, np.ndarray]
    t0: float
    t1: float
    ee: tuple[np.ndarray, np.ndarray] | None = None
    target: tuple[np.ndarray, np.ndarray] | None = None
    experiment: str = ""
    name: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    spans: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    spans_what: str = "all recorded network time"
    reaches: list[Reach] = field(default_factory=list)


def _network_sections(config: Any) -> list[dict[str, Any]]:
    """Every network config inside a resolved run config, cerebellum first.

    A ``kind: network`` config is its own; a ``kind: dm`` config holds one under ``network:``;
    a ``kind: experiment`` config holds the cerebellum under ``cerebellum:`` and the DM under
    ``dm:`` (itself a dm config).
    """
    if not isinstance(config, dict):
        return []
    found: list[dict[str, Any]] = []
    if isinstance(config.get("populations"), dict):
        found.append(config)
    for key in ("cerebellum", "network", "dm"):
        inner = config.get(key)
        if isinstance(inner, dict) and inner is not config:
            found.extend(_network_sections(inner))
    return found


def _layout(config: Any) -> tuple[dict[str, int], dict[str, dict[str, tuple[int, int]]]]:
    """Sizes and assembly ranges, in config order, from a resolved run config."""
    sizes: dict[str, int] = {}
    assemblies: dict[str, dict[str, tuple[int, int]]] = {}
    for section in _network_sections(config):
        for name, spec in section["populations"].items():
            if not isinstance(spec, dict) or "N" not in spec or str(name) in sizes:
                continue
            sizes[str(name)] = int(spec["N"])
            start = 0
            ranges = {}
            for aname, size in (spec.get("assemblies") or {}).items():
                ranges[str(aname)] = (start, start + int(size))
                start += int(size)
            if ranges:
                assemblies[str(name)] = ranges
    return sizes, assemblies


def _poses(log: Path, topic: str, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray] | None:
    times, xyz = [], []
    for t, msg in read_topic(log, topic):
        p = msg.get("pose", {}).get("position", {})
        times.append(t)
        xyz.append([p.get("x", np.nan), p.get("y", np.nan), p.get("z", np.nan)])
    if not times:
        return None
    t = np.asarray(times)
    keep = (t >= t0) & (t <= t1)
    return t[keep], np.asarray(xyz, dtype=np.float64).reshape(-1, 3)[keep]


def _parse_populations(populations: Sequence[str] | str | None) -> list[str] | None:
    if populations is None:
        return None
    if isinstance(populations, str):
        populations = populations.split(",")
    names = [p.strip() for p in populations if p.strip()]
    return names or None


def load_run_data(
    run_dir: str | Path,
    populations: Sequence[str] | str | None = None,
    t0: float | None = None,
    t1: float | None = None,
) -> RunData:
    """Read what the figures need from a run directory.

    Parameters
    ----------
    run_dir
        A run directory holding ``log.mcap`` (and normally ``config.yaml``).
    populations
        Populations to show (names or one comma-separated string); default all logged ones.
    t0, t1
        Time window in s; default the whole run (0 to the run's duration, or to the last
        logged window's end).

    Raises
    ------
    ValueError
        If the run has no ``log.mcap``, a requested population was not logged, or
        ``t1 <= t0``.
    """
    run_dir = Path(run_dir)
    log = run_dir / "log.mcap"
    if not log.is_file():
        raise ValueError(f"{log}: no such file: this run has no MCAP log to plot "
                         "(was it run with --no-mcap, or is this not a run directory?)")
    config = None
    config_path = run_dir / "config.yaml"
    if config_path.is_file():
        config = yaml.safe_load(config_path.read_text(encoding="utf-8"))
    sizes, assemblies = _layout(config)

    summary = summarize(log)
    topics = summary["topics"]
    logged = [t.split("/")[2] for t in topics if t.startswith("/snn/") and t.endswith("/spikes")]
    for pop, described in described_populations(log).items():
        if pop not in sizes:
            sizes[pop] = described["n"]
            assemblies.setdefault(pop, described["assemblies"])
    logged_rates = [t.split("/")[2] for t in topics if t.startswith("/snn/") and t.endswith("/rate")]
    available = list(dict.fromkeys(
        [p for p in sizes if p in logged or p in logged_rates]
        + [p for p in [*logged, *logged_rates] if p not in sizes]
    ))
    wanted = _parse_populations(populations)
    if wanted is not None:
        unknown = [p for p in wanted if p not in available]
        if unknown:
            raise ValueError(f"{log}: population(s) {', '.join(unknown)} not logged; "
                             f"available: {', '.join(available) or 'none'}")
        available = wanted

    duration = None
    metrics_path = run_dir / "metrics.json"
    metrics = json.loads(metrics_path.read_text()) if metrics_path.is_file() else {}
    try:
        duration = float(metrics["duration_s"])
    except (KeyError, TypeError, ValueError):
        duration = None
    spikes_all = {p: spike_raster(log, p) for p in available if p in logged}
    if duration is None:
        ends = [summary.get("end_s") or 0.0]
        ends += [float(t[-1]) + 1e-3 for t, _ in spikes_all.values() if t.size]
        duration = max(ends) if ends else 1.0
    lo = 0.0 if t0 is None else float(t0)
    hi = duration if t1 is None else float(t1)
    if hi <= lo:
        raise ValueError(f"{log}: empty time window t0={lo:g} s, t1={hi:g} s")

    spikes = {}
    for pop, (t, n) in spikes_all.items():
        keep = (t >= lo) & (t < hi)
        spikes[pop] = (t[keep], n[keep])
        if pop not in sizes:
            sizes[pop] = int(n.max()) + 1 if n.size else 1
    rate_times, rates, batches = {}, {}, {}
    for pop in (p for p in available if p in logged_rates):
        series = read_rates(log, pop)
        batches[pop] = series["batches"]
        keep = (series["t_s"] >= lo) & (series["t_s"] < hi)
        rate_times[pop], rates[pop] = series["t_s"][keep], series["mean_hz"][keep]
        if pop not in sizes and series["n"] is not None:
            sizes[pop] = series["n"]

    info = peek_run(run_dir)
    recorded = next((p for p in logged_rates if p in logged), None)
    if recorded is None:
        all_spans = np.empty((0, 2))
    else:
        all_spans = merged_spans(batches[recorded] if recorded in batches else read_rates(log, recorded)["batches"])
    ee = _poses(log, "/arm/ee", lo, hi) if "/arm/ee" in topics else None
    reaches: list[Reach] = []
    if isinstance(metrics.get("trials"), list) and len(all_spans) and config is not None:
        reaches = training_reaches(run_dir, all_spans)
    elif "/protocol/phase" in topics and ee is not None:
        reaches = radial_test_reaches(log, ee[0])
    return RunData(
        run_dir=run_dir,
        populations=list(available),
        sizes={p: sizes[p] for p in available if p in sizes},
        assemblies={p: a for p, a in assemblies.items() if p in available},
        spikes=spikes,
        rate_times=rate_times,
        rates=rates,
        t0=lo,
        t1=hi,
        ee=ee,
        target=_poses(log, "/target", lo, hi) if "/target" in topics else None,
        experiment=str(info.get("experiment", "")),
        name=str(info.get("name", "")),
        spans=clip_spans(all_spans, lo, hi) if len(all_spans) else np.array([[lo, hi]]),
        spans_what=what_was_recorded(metrics) if len(all_spans) else f"{lo:g}–{hi:g} s of log time",
        reaches=[r for r in reaches if lo <= r.start_s < hi],
    )


def window_rates(
    times_s: np.ndarray, neuron_ids: np.ndarray, n: int, t0: float, t1: float, window_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per-neuron rates in consecutive windows: ``(window starts (W,), rates (W, n) in Hz)``.

    The last window is shortened to end at ``t1`` (and its rate divided by its own length).
    """
    count = max(1, int(np.ceil((t1 - t0) / window_s - 1e-9)))
    edges = t0 + window_s * np.arange(count)
    lengths = np.diff(np.append(edges, t1))
    # + 1e-9: a spike at exactly a window edge (0.03 s / 0.01 s = 2.9999…) opens that window
    idx = np.floor((np.asarray(times_s, dtype=np.float64) - t0) / window_s + 1e-9)
    idx = np.clip(idx.astype(np.int64), 0, edges.size - 1)
    ids = np.asarray(neuron_ids, dtype=np.int64)
    counts = np.bincount(idx * n + ids, minlength=edges.size * n).reshape(edges.size, n)
    return edges, counts / lengths[:, None]


def busiest_neuron_rate(
    times_s: np.ndarray, neuron_ids: np.ndarray, n: int, t0: float, t1: float,
    bin_s: float = RATE_BIN_S, smooth_s: float = MEAN_RATE_SMOOTH_S,
) -> tuple[np.ndarray, np.ndarray]:
    """The largest single-neuron rate over time: ``(times (W,), rate_hz (W,))``.

    Each neuron's rate in ``bin_s`` bins is averaged over ``smooth_s`` (centred), then the
    maximum over neurons is taken: the same smoothing as the population-mean line of
    ``rates_over_time.png``, so the busiest neuron is never below the mean.
    """
    from .plots import moving_average

    edges, rates = window_rates(times_s, neuron_ids, n, t0, t1, bin_s)
    width = max(1, int(round(smooth_s / bin_s)))
    return edges, moving_average(rates, width).max(axis=1)


def measured_rates(data: RunData) -> RunRates:
    """Per population: mean rate, max single-neuron rate, active fraction, over the network time
    recorded inside ``[t0, t1]`` (``data.spans``; the whole window for a log without rate
    batches): :func:`neurocb.analysis.rates.rates_over`, the computation metrics.json's rates
    agree with."""
    spikes = {p: data.spikes[p] for p in data.populations if p in data.spikes}
    return RunRates(rates_over(spikes, data.sizes, data.spans), data.spans, data.spans_what)


def figures_from_data(data: RunData, out_dir: str | Path) -> list[Path]:
    """Draw the figures of ``data`` and write them as PNGs into ``out_dir``; return the paths."""
    import matplotlib

    matplotlib.use("Agg")
    from . import plots

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if data.reaches:
        return _phase_figures(data, out_dir)
    label = f"{data.experiment}/{data.name}" if data.experiment else data.run_dir.name
    written: list[Path] = []

    def save(fig, name: str) -> None:
        path = out_dir / name
        save_figure(fig, path, dpi=DPI)
        written.append(path)

    raster_pops = [p for p in data.populations if p in data.spikes]
    if raster_pops:
        save(plots.raster(data.spikes, data.sizes, data.t0, data.t1, assemblies=data.assemblies,
                          populations=raster_pops,
                          title=f"Spike raster: {label}, {data.t0:g}–{data.t1:g} s"),
             "raster.png")
    rates = _rates_figure(data, f"Firing rates: {label}")
    if rates is not None:
        save(rates, "rates_over_time.png")
    if data.ee is not None and data.ee[0].size:
        target_t = target_xy = None
        if data.target is not None and data.target[0].size:
            target_t, target_xy = data.target[0], data.target[1][:, :2]
        save(plots.trajectory(data.ee[0], data.ee[1][:, :2], target_times_s=target_t,
                              targets_m=target_xy, title=f"End effector: {label}"),
             "trajectory.png")
    return written


def _slug(text: str) -> str:
    return "-".join("".join(c if c.isalnum() else " " for c in text.lower()).split())


def _window(data: RunData, start: float, end: float) -> RunData:
    """``data`` cut to ``[start, end)`` and shifted to start at 0 (one reach, in its own time)."""
    spikes = {}
    for pop, (t, n) in data.spikes.items():
        keep = (t >= start - 1e-9) & (t < end)
        spikes[pop] = (t[keep] - start, n[keep])
    rate_times, rates = {}, {}
    for pop, t in data.rate_times.items():
        keep = (t >= start - 1e-9) & (t < end)
        rate_times[pop], rates[pop] = t[keep] - start, data.rates[pop][keep]
    return RunData(data.run_dir, data.populations, data.sizes, data.assemblies, spikes, rate_times, rates,
                   0.0, end - start, experiment=data.experiment, name=data.name)


def _phase_figures(data: RunData, out_dir: Path) -> list[Path]:
    """Per phase: raster and rates of its first reach the network ran in; every reach's distance
    to target, a panel per phase (the module's docstring)."""
    from . import plots

    label = f"{data.experiment}/{data.name}" if data.experiment else data.run_dir.name
    written: list[Path] = []
    phases = phase_order(data.reaches)
    ee_t, ee_xy = data.ee if data.ee is not None else (np.empty(0), np.empty((0, 3)))
    panels: dict[str, list] = {}
    directions = 1 + max(r.direction for r in data.reaches)
    for phase in phases:
        reaches = [r for r in data.reaches if r.phase == phase]
        panels[phase] = []
        for r in reaches:
            at = (ee_t >= r.start_s - 1e-9) & (ee_t <= r.end_s + 1e-9)
            panels[phase].append((ee_t[at] - r.start_s,
                                  np.linalg.norm(ee_xy[at, :2] - np.asarray(r.target_m), axis=1), r.direction))
        first = next((r for r in reaches if any(np.any((t >= r.start_s) & (t < r.end_s))
                                                for t, _ in data.spikes.values())), None)
        if first is None:
            continue
        one = _window(data, first.start_s, max(first.end_s, first.start_s + 1e-3))
        to = f"target {first.direction}" if first.numbered else f"{360 * first.direction / directions:g}°"
        what = f"{phase}, reach to {to} (repetition {first.repetition + 1}), {one.t1:.2f} s"
        pops = [p for p in data.populations if p in one.spikes]
        for name, fig in (
            (f"raster_{_slug(phase)}.png",
             plots.raster(one.spikes, one.sizes, 0.0, one.t1, assemblies=one.assemblies, populations=pops,
                          title=f"Spike raster: {label}, {what}")),
            (f"rates_over_time_{_slug(phase)}.png", _rates_figure(one, f"Firing rates: {label}, {what}")),
        ):
            if fig is None:
                continue
            path = out_dir / name
            save_figure(fig, path, dpi=DPI)
            written.append(path)
    if any(panels.values()):
        path = out_dir / "distance_to_target.png"
        save_figure(plots.distance_to_target(panels, directions, title=f"Distance to target: {label}",
                                             numbered=any(r.numbered for r in data.reaches)), path, dpi=DPI)
        written.append(path)
    return written


def _rates_figure(data: RunData, title: str):
    """Population rates over ``data``'s window against the paper's (None if nothing to draw)."""
    from . import plots

    pops = [p for p in data.populations if p in data.rates or p in data.spikes]
    if not pops:
        return None
    smooth = smoothing_for(data.t1 - data.t0)
    times, means, max_rates = {}, {}, {}
    for pop in pops:
        if pop in data.rates and data.rates[pop].size:
            times[pop], means[pop] = data.rate_times[pop], data.rates[pop]
        elif pop in data.spikes:
            edges, r = window_rates(*data.spikes[pop], data.sizes[pop], data.t0, data.t1, RATE_BIN_S)
            times[pop], means[pop] = edges, r.mean(axis=1)
        else:
            times[pop], means[pop] = np.empty(0), np.empty(0)
        if pop in data.spikes:
            max_rates[pop] = busiest_neuron_rate(*data.spikes[pop], data.sizes[pop], data.t0, data.t1, smooth_s=smooth)
    return plots.population_rates(times, means, max_rates=max_rates, smooth_s=smooth,
                                  raw=data.t1 - data.t0 <= RAW_RATES_UP_TO_S, populations=pops,
                                  t0=data.t0, t1=data.t1, title=title)


def write_figures(
    run_dir: str | Path,
    populations: Sequence[str] | str | None = None,
    t0: float | None = None,
    t1: float | None = None,
) -> list[Path]:
    """Write a run's figures into ``RUN_DIR/figures/`` and return their paths.

    Parameters
    ----------
    run_dir
        Run directory (``log.mcap`` required, ``config.yaml`` for sizes and assemblies).
    populations
        Populations to show, e.g. ``["MF", "GC"]`` or ``"MF,GC"``; default all logged.
    t0, t1
        Time window in s; default the whole run.

    Raises
    ------
    ValueError
        If the run has no ``log.mcap`` (the message names the file), or for an unknown
        population or an empty window.
    """
    data = load_run_data(run_dir, populations, t0, t1)
    return figures_from_data(data, Path(run_dir) / FIGURES_DIR)
