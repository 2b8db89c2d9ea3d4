"""The operating point of each layer of a cerebellum network, measured by running it (docs/model.md §2, §7).

Five numbers, each a plain function returning a float (`layer_checks` returns them all):

- `gc_active_fraction`: the share of granule cells that fire in a control cycle;
- `pc_gain_hz_per_mv_ms`, `pc_gain_residual_hz`: how the Purkinje cells' simple-spike rate follows
  a current injected into all of them (slope of the fitted line and how far the rates stray from it);
- `io_rate_hz`: the olive's mean rate under an error sequence;
- `dcn_modulation_by_pc`: how much of the deep nuclei's PC-controllable rate range the Purkinje
  cells' own range moves.

What is run
-----------
Every measurement runs a private copy of the cerebellum (the source is never changed): the same
config, seed (so the same connectivity), weights and mossy coding, plus one tonic input
``layer_checks_PC`` into every Purkinje cell. A tonic input is the simulator's own way of adding a
constant current to a population (`snn.inputs.TonicDrive`); it draws no random numbers, so the copy
is the source network bit for bit while it holds 0 (tests/analysis/test_layer_checks.py checks it).
Its current enters the Izhikevich equation as the `I` of v' = 0.04v² + 5v + 140 − u + I
(v in mV, t in ms), so it is in mV/ms, the unit of every weight and drive of the simulator.

A run is a sequence of control cycles (`Cerebellum.window` steps each, 33 ms in the shipped
experiments) fed as `Cerebellum.step` feeds them: per cycle the mossy fibres get
``mossy.set(encode(signals))`` through the cerebellum's own mossy coding and the olive
``olive.set(error)``; then the network runs the window. Learning is off (no STDP pairing, no
weight change). Every run starts from rest (`Cerebellum.reset_state`: v = v_init, u = b·v, no
spike in flight, no synaptic current; weights kept) and its first `warmup_cycles` cycles are
run but not counted, so that every rate is a steady-state one and runs that differ only in the
injected current see the very same input.

The input sequence is either supplied (`signals`: one mapping signal name → vector per cycle, as
`analysis.replay.reach_signals` reads a training reach; `run_inputs` reads a run's) or drawn
(`random_signals`): each mossy variable uniform over the span of its code's centres, redrawn every
`hold_cycles` cycles (6 cycles ≈ the 200 ms hold of the config's standalone schedule).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.schema import NetworkConfig, TonicInput

INJECTION = "layer_checks_PC"
"""The name of the tonic input the measuring copy adds into every Purkinje cell."""
DEFAULT_LEVELS = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0)
"""Injected currents of the Purkinje sweep (mV/ms)."""
SATURATE_MV_MS = 250.0
"""The first injection tried for the saturated Purkinje cells (mV/ms); doubled until every PC
fires on every step (`pc_sweep`)."""
SATURATE_LIMIT_MV_MS = 256_000.0
"""Beyond this the search gives up (the saturated rates are then NaN)."""
CYCLES = 60
WARMUP_CYCLES = 2
HOLD_CYCLES = 6


# -- the measuring copy ----------------------------------------------------------------------

def with_injection(cfg: NetworkConfig, pop: str = "PC", name: str = INJECTION) -> NetworkConfig:
    """A copy of `cfg` with a tonic input `name` of 0 mV/ms into every neuron of `pop` (the hook
    the measurements set; nothing else of the config changes)."""
    if pop not in cfg.populations:
        raise ValueError(f"no population {pop!r} to inject into; this config has {', '.join(cfg.populations)}")
    if name in cfg.inputs:
        raise ValueError(f"the config already has an input named {name!r}")
    out = cfg.model_copy(deep=True)
    out.inputs[name] = TonicInput(kind="tonic", target=pop, current=0.0)
    return out


def cerebellum(source, *, weights: str | Path | None = None, mossy_coding: str | Path | None = None,
               seed: int | None = None, window_ms: int = 33, dcn_max_hz: float = 100.0, v_max: float = 1.2):
    """A `Cerebellum` from `source`: a `NetworkConfig`, the path of a network config YAML, or a
    `Cerebellum` (returned as it is, with `weights` and `mossy_coding` loaded into it if given).

    `weights`: a run's ``cerebellum.npz`` (`Cerebellum.save`): its weights and mossy coding are
    loaded. Its weight vector only means something on the connectivity it was trained on, i.e. the
    seed the pipeline built it with (`protocols.pipeline.build_cerebellum`), not the config's own:
    use `run_cerebellum` for a run's. `mossy_coding`: only the mossy centres and widths of such a
    file (e.g. the run's SOA coding on untrained weights). `seed`, `window_ms`, `dcn_max_hz`,
    `v_max`: as `Cerebellum`'s (the last two only change its decoding, which `io_rate_hz` uses
    for the network's own prediction).
    """
    from ..models.cerebellum import Cerebellum

    if isinstance(source, Cerebellum):
        cb = source
    else:
        if isinstance(source, (str, Path)):
            from ..config import load_config

            source = load_config(source, expect=NetworkConfig)
        cb = Cerebellum(source, window_ms, dcn_max_hz=dcn_max_hz, v_max=v_max, gated=(), seed=seed)
    if weights is not None:
        cb.load(weights)
    if mossy_coding is not None:
        cb.load_coding(mossy_coding)
    return cb


def run_cerebellum(cb_dir: str | Path, *, trained: bool = True):
    """The cerebellum of a run's cb stage (a ``*-cb`` run directory), built as the pipeline built
    it (its experiment config, its seed), with ``cerebellum.npz``'s weights and mossy coding, or
    with `trained` False only its mossy coding (the SOA centres; weights as initialised)."""
    from ..config import ExperimentConfig, load_config
    from ..protocols.pipeline import CB_FILE, build_cerebellum

    cb_dir = Path(cb_dir)
    cb = build_cerebellum(load_config(cb_dir / "config.yaml", expect=ExperimentConfig))
    if trained:
        cb.load(cb_dir / CB_FILE)
    else:
        cb.load_coding(cb_dir / CB_FILE)
    return cb


def run_inputs(cb_dir: str | Path, reaches: int | None = None) -> tuple[list[dict[str, np.ndarray]], np.ndarray, int]:
    """What a run's cerebellum was fed in training (``cb_training.npz``), its first `reaches`
    reaches (all if None) one after the other: per cycle the signals, the sensed velocity (units of
    s_ref, one row per cycle) and the prediction delay τ (cycles) of the run's control law, for
    `io_rate_hz`'s network's-own error."""
    from ..config import ExperimentConfig, load_config
    from ..protocols.pipeline import CB_TRAINING_FILE, prediction_delay, training_reaches
    from .replay import per_cycle

    cb_dir = Path(cb_dir)
    exp = load_config(cb_dir / "config.yaml", expect=ExperimentConfig)
    signals, sensed = [], []
    for r in training_reaches(cb_dir / CB_TRAINING_FILE)[:reaches]:
        reach = per_cycle(r["signals"])
        signals += reach
        sensed.append(np.asarray(r["sensed"], float)[:len(reach)])
    return signals, np.concatenate(sensed).reshape(-1, 2), int(prediction_delay(exp))


class _Probe:
    """The measuring copy of a cerebellum: same config, seed, weights and mossy coding, with the
    Purkinje injection hook, learning off."""

    def __init__(self, source):
        from ..models.cerebellum import Cerebellum

        cb = cerebellum(source)
        self.source = cb
        net = cb.net
        self.cb = Cerebellum(with_injection(cb.cfg), cb.window, dcn_max_hz=cb.dcn_max_hz, v_max=cb.v_max,
                             smoothing_cycles=cb.smoothing_cycles, gated=(),
                             seed=net.seed, backend=net.backend)
        copy = self.cb.net
        if copy.w.shape != net.w.shape or not (np.array_equal(copy.syn_pre, net.syn_pre)
                                               and np.array_equal(copy.syn_post, net.syn_post)):
            raise RuntimeError("the measuring copy's connectivity differs from the cerebellum's")  # pragma: no cover
        copy.w[:] = net.w
        for k, name in enumerate(cb.mossy.names):
            self.cb.mossy.set_coding(name, cb.mossy.centres[k], cb.mossy.sigmas[k])
        copy.plastic = False
        self.inject = copy.drives[INJECTION]

    def run(self, signals, *, inject: float = 0.0, errors=None, sensed=None, delay_cycles: int | None = None,
            warmup_cycles: int = WARMUP_CYCLES, cut: str | None = None) -> np.ndarray:
        """Spike counts (counted cycles × N) of one run from rest with `inject` mV/ms into every PC
        (and, with `cut`, that projection's weights 0 for the run, restored after).

        The olive's error per cycle: `errors` (cycles × DOFs) if given; else, with `sensed`, the
        network's own, e_k = sensed_k − ṽ_(k−τ) (τ = `delay_cycles`; ṽ = 0 before the first τ
        predictions), as `models.smith.SmithPredictor` forms it; else none (silent olive)."""
        cb, net = self.cb, self.cb.net
        signals = list(signals)
        if len(signals) <= warmup_cycles:
            raise ValueError(f"{len(signals)} cycles of input leave none to count after {warmup_cycles} warm-up cycles")
        if errors is not None:
            errors = np.asarray(errors, float).reshape(len(signals), -1)
        if sensed is not None:
            sensed = np.asarray(sensed, float).reshape(-1, 2)
            if len(sensed) < len(signals):
                raise ValueError(f"{len(sensed)} sensed velocities for {len(signals)} cycles of input")
            if delay_cycles is None or delay_cycles < 1:
                raise ValueError("the network's own error needs the prediction delay (delay_cycles ≥ 1)")
        if cut is not None:
            kept = net.weights(cut).copy()
            net.weights(cut)[:] = 0.0
            try:
                return self.run(signals, inject=inject, errors=errors, sensed=sensed, delay_cycles=delay_cycles,
                                warmup_cycles=warmup_cycles)
            finally:
                net.weights(cut)[:] = kept
        cb.reset_state()
        cb.clear_rates()
        self.inject.set(inject)
        counts = np.zeros((len(signals) - warmup_cycles, net.N), dtype=np.int64)
        predictions: list[np.ndarray] = []
        for k, cycle in enumerate(signals):
            if errors is not None:
                error = errors[k]
            elif sensed is not None:
                error = sensed[k] - (predictions[k - delay_cycles] if k >= delay_cycles else 0.0)
            else:
                error = np.zeros(len(cb.olive.positive))
            predicted = cb.step(cycle, error, learn=False)
            if sensed is not None:
                predictions.append(predicted)
            if k >= warmup_cycles:
                counts[k - warmup_cycles] = cb.counter.counts
        return counts

    def rate_hz(self, counts: np.ndarray, pop: str) -> float:
        """A population's mean rate (Hz) over the counted cycles: spikes ÷ (neurons × time)."""
        sl = self.cb.net.pops[pop].slice
        return float(counts[:, sl].sum() * 1000.0 / (counts.shape[0] * self.cb.window * (sl.stop - sl.start)))


def random_signals(source, cycles: int = CYCLES, *, hold_cycles: int = HOLD_CYCLES,
                   seed: int = 0) -> list[dict[str, np.ndarray]]:
    """`cycles` cycles of signals for the mossy fibres of `source` (anything `cerebellum` takes):
    each mossy variable uniform over [lowest, highest] centre of its code (so in the code's own
    units, whatever they are), redrawn every `hold_cycles` cycles, from ``default_rng(seed)``.
    Signal components no mossy variable reads are 0."""
    cb = cerebellum(source)
    rng = np.random.default_rng(seed)
    lo = np.array([c.min() for c in cb.mossy.centres])
    hi = np.array([c.max() for c in cb.mossy.centres])
    width = 1 + max(j for _, j in cb.encode.reads)
    out, value = [], None
    for k in range(cycles):
        if k % hold_cycles == 0:
            value = rng.uniform(lo, hi)
        signals = {sig: np.zeros(width) for sig in cb.encode.signals}
        for (sig, j), x in zip(cb.encode.reads, value):
            signals[sig][j] = x
        out.append(signals)
    return out


def _inputs(probe: _Probe, signals, cycles: int, seed: int):
    return random_signals(probe.cb, cycles, seed=seed) if signals is None else list(signals)


# -- granule cells ---------------------------------------------------------------------------

def gc_active_fraction(source, signals: Sequence[Mapping] | None = None, *, cycles: int = CYCLES,
                       warmup_cycles: int = WARMUP_CYCLES, seed: int = 0, errors=None) -> float:
    """The share of granule cells active in a control cycle, averaged over cycles.

    For each counted cycle (a `Cerebellum.window`-step window, 33 ms in the shipped experiments),
    the number of GC that fired at least one spike in it divided by the number of GC; the mean of
    that over the counted cycles. Mossy input: `signals`, or `random_signals(cycles, seed)`; olive:
    `errors` per cycle, or silent; no injection. A fraction (0.0048 is 0.48 % of the cells).
    """
    probe = _Probe(source)
    counts = probe.run(_inputs(probe, signals, cycles, seed), errors=errors, warmup_cycles=warmup_cycles)
    return _gc_fraction(probe, counts)


def _gc_fraction(probe: _Probe, counts: np.ndarray) -> float:
    return float((counts[:, probe.cb.net.pops["GC"].slice] > 0).mean(axis=1).mean())


# -- Purkinje cells and deep nuclei ----------------------------------------------------------

@dataclass(frozen=True)
class PCSweep:
    """The Purkinje cells' mean simple-spike rate, and the deep nuclei's, at each injected current.

    `levels` (mV/ms), `pc_hz` and `dcn_hz` (population means over the counted cycles of a run
    at that level); `slope_hz_per_mv_ms` and `intercept_hz` of the least-squares line through
    (levels, pc_hz), `residual_hz` the root mean square of the rates' deviations from it;
    `monotonic`: pc_hz never decreases from one level to the next (levels ascending).
    With extremes, for `dcn_modulation`: the DCN rate with the PC silenced as the nuclei see them
    (`silent_dcn_hz`: the PC→DCN weights 0 for that run, so that no PC spike reaches them: a
    negative injection cannot do it cleanly, as an Izhikevich PC driven far below rest fires on
    its way there or runs away to −∞), and the PC and DCN rates with the PC saturated (every PC
    firing on every 1 ms step: 1000 Hz, the most a neuron can fire since it resets at most once a
    step) with the current that did it (`saturate_mv_ms`; NaN where none up to
    `SATURATE_LIMIT_MV_MS` did).
    """

    levels: np.ndarray
    pc_hz: np.ndarray
    dcn_hz: np.ndarray
    slope_hz_per_mv_ms: float
    intercept_hz: float
    residual_hz: float
    monotonic: bool
    silent_dcn_hz: float = math.nan
    saturated_pc_hz: float = math.nan
    saturated_dcn_hz: float = math.nan
    saturate_mv_ms: float = math.nan

    @property
    def dcn_modulation(self) -> float:
        """(DCN at the level where PC fire least − DCN at the level where they fire most) ÷
        (DCN with PC silenced − DCN with PC saturated); NaN without the extremes or where the
        PC cannot move the DCN at all (a zero denominator). See `dcn_modulation_by_pc`."""
        low, high = int(np.argmin(self.pc_hz)), int(np.argmax(self.pc_hz))
        span = self.silent_dcn_hz - self.saturated_dcn_hz
        if not math.isfinite(span) or span == 0:
            return math.nan
        return float((self.dcn_hz[low] - self.dcn_hz[high]) / span)


def pc_sweep(source, levels: Sequence[float] = DEFAULT_LEVELS, signals: Sequence[Mapping] | None = None, *,
             cycles: int = CYCLES, warmup_cycles: int = WARMUP_CYCLES, seed: int = 0, errors=None,
             extremes: bool = False, _probe: _Probe | None = None) -> PCSweep:
    """One run per injected current in `levels` (mV/ms, into every PC; the same mossy input and
    olive error in each, from rest); with `extremes`, the runs of the silenced PC (PC→DCN cut)
    and the saturated PC (`SATURATE_MV_MS`, doubled until every PC fires every step)."""
    probe = _probe or _Probe(source)
    signals = _inputs(probe, signals, cycles, seed)
    levels = np.sort(np.asarray(levels, float))
    if levels.size < 2 or np.unique(levels).size != levels.size:
        raise ValueError(f"a sweep needs at least two distinct levels, got {levels.tolist()}")

    def rates(level, cut=None):
        counts = probe.run(signals, inject=level, errors=errors, warmup_cycles=warmup_cycles, cut=cut)
        return probe.rate_hz(counts, "PC"), probe.rate_hz(counts, "DCN")

    def saturated():
        current = SATURATE_MV_MS
        while current <= SATURATE_LIMIT_MV_MS:
            pc_hz, dcn_hz = rates(current)
            if pc_hz == 1000.0:
                return pc_hz, dcn_hz, current
            current *= 2.0
        return math.nan, math.nan, math.nan

    pc, dcn = np.array([rates(x) for x in levels]).T
    slope, intercept = np.polyfit(levels, pc, 1)
    residual = float(np.sqrt(np.mean((pc - (slope * levels + intercept)) ** 2)))
    extra = {}
    if extremes:
        (tp, td, ti) = saturated()
        extra = dict(silent_dcn_hz=rates(0.0, "PC_DCN")[1], saturated_pc_hz=tp, saturated_dcn_hz=td, saturate_mv_ms=ti)
    return PCSweep(levels, pc, dcn, float(slope), float(intercept), residual, bool(np.all(np.diff(pc) >= 0)), **extra)


def pc_gain_hz_per_mv_ms(source, levels: Sequence[float] = DEFAULT_LEVELS, signals: Sequence[Mapping] | None = None,
                         **run) -> float:
    """The Purkinje cells' gain: the slope (Hz per mV/ms) of the least-squares line through their
    mean simple-spike rate against a constant current injected into every PC.

    At each level of `levels` (mV/ms, default −3 … +3 in steps of 1: the `I` of the Izhikevich
    equation, added to the PC's synaptic input) the network runs its usual input (`signals`, or
    `random_signals`; olive `errors` per cycle, or silent) from rest; the PC population's mean
    rate over the counted cycles is spikes ÷ (N_PC × time). Complex spikes are not told apart:
    with a silent olive there are none. `run`: `cycles`, `warmup_cycles`, `seed`, `errors`.
    """
    return pc_sweep(source, levels, signals, **run).slope_hz_per_mv_ms


def pc_gain_residual_hz(source, levels: Sequence[float] = DEFAULT_LEVELS, signals: Sequence[Mapping] | None = None,
                        **run) -> float:
    """How far the Purkinje cells' rates stray from `pc_gain_hz_per_mv_ms`'s line: the root mean
    square (Hz) of (rate − fitted rate) over the levels, the same sweep. Near 0: the PC layer is
    a linear gain over that range; comparable to slope × range: it is not (e.g. non-monotonic)."""
    return pc_sweep(source, levels, signals, **run).residual_hz


def dcn_modulation_by_pc(source, levels: Sequence[float] = DEFAULT_LEVELS, signals: Sequence[Mapping] | None = None,
                         **run) -> float:
    """The fraction of the deep nuclei's PC-controllable rate range that the Purkinje cells' own
    range moves.

    Run the PC sweep of `pc_gain_hz_per_mv_ms` (same input, levels, rates) and the two extremes
    of `pc_sweep`: the PC silenced as the nuclei see them (the PC→DCN weights set to 0 for that
    run: no PC spike reaches the DCN, the nuclei fully disinhibited) and every PC saturated (a
    positive injection large enough that each PC fires on every 1 ms step, 1000 Hz, the
    simulator's ceiling: the most inhibition the PC→DCN synapses can deliver). With L and H the levels at which the PC
    population fires least and most (not necessarily the ends of the sweep: the rate need not be
    monotonic), the result is

        (DCN(L) − DCN(H)) / (DCN(PC silenced) − DCN(PC saturated)),

    DCN(·) the DCN population's mean rate in that run.

    Why this: the denominator is everything the Purkinje layer can do to the nuclei, from none
    of its inhibition to the most it can give, whatever the nuclei's other inputs (mossy and
    olivary) make of their baseline; the numerator is what the PC's range in operation, as a
    current of this size moves it, actually does. So 1 means the PC's operating range spans the
    whole lever, ~0 that the nuclei ignore it, < 0 that more PC firing raised the DCN. With
    mossy and olivary input held the same in all runs, every difference is the PC's doing.
    """
    return pc_sweep(source, levels, signals, extremes=True, **run).dcn_modulation


# -- inferior olive --------------------------------------------------------------------------

def random_errors(source, cycles: int = CYCLES, *, hold_cycles: int = 15, seed: int = 0) -> np.ndarray:
    """(cycles × DOFs) errors uniform over the olive config's `range`, redrawn every
    `hold_cycles` cycles (15 ≈ the 500 ms hold of the config's standalone schedule), from
    ``default_rng(seed)``."""
    cb = cerebellum(source)
    lo, hi = cb.cfg.inputs["olive"].range
    rng = np.random.default_rng(seed)
    draws = rng.uniform(lo, hi, size=(-(-cycles // hold_cycles), len(cb.olive.positive)))
    return np.repeat(draws, hold_cycles, axis=0)[:cycles]


def io_rate_hz(source, errors=None, signals: Sequence[Mapping] | None = None, *, sensed=None,
               delay_cycles: int | None = None, cycles: int = CYCLES, warmup_cycles: int = WARMUP_CYCLES,
               seed: int = 0) -> float:
    """The inferior olive's mean rate (Hz, spikes ÷ (N_IO × time) over the counted cycles) under an
    error sequence, with the mossy fibres on `signals` (or `random_signals`) and no injection.

    The error of each cycle (per DOF, units of s_ref, into the olive as `ErrorDrive` encodes it):
    `errors` (cycles × DOFs) if given; else, with `sensed` (cycles × 2, the velocity the arm made,
    units of s_ref, e.g. `run_inputs`'), the network's own: e_k = sensed_k − ṽ_(k−τ), ṽ this
    network's decoded prediction τ = `delay_cycles` cycles earlier (0 before the first), as the
    Smith predictor feeds it, but open loop (the sensed velocity is the recorded one) and without
    learning; else `random_errors(cycles, seed)`.
    """
    probe = _Probe(source)
    signals = _inputs(probe, signals, cycles, seed)
    if errors is None and sensed is None:
        errors = random_errors(probe.cb, len(signals), seed=seed)
    counts = probe.run(signals, errors=errors, sensed=sensed, delay_cycles=delay_cycles, warmup_cycles=warmup_cycles)
    return probe.rate_hz(counts, "IO")


# -- all of them -----------------------------------------------------------------------------

def layer_checks(cfg_or_cerebellum, signals: Sequence[Mapping] | None = None, *, weights: str | Path | None = None,
                 levels: Sequence[float] = DEFAULT_LEVELS, errors=None, sensed=None, delay_cycles: int | None = None,
                 cycles: int = CYCLES, warmup_cycles: int = WARMUP_CYCLES, seed: int = 0) -> dict:
    """All five measurements on one network and one input sequence (`cerebellum` builds it from
    `cfg_or_cerebellum` and `weights`), with the PC sweep run once for the gain, its residual and
    the DCN modulation:

    ``gc_active_fraction``, ``pc_gain_hz_per_mv_ms``, ``pc_gain_residual_hz``, ``io_rate_hz``,
    ``dcn_modulation_by_pc`` (floats, as the functions of those names), and
    ``pc_rate_monotonic`` (bool: the sweep's PC rate never falls as the current rises).

    The GC fraction and the PC sweep run with the olive silent (no teaching signal); the olive's
    rate under `errors`, or the network's own error from `sensed` and `delay_cycles`, or
    `random_errors`, as `io_rate_hz`. `signals` None: `random_signals(cycles, seed)`.
    """
    probe = _Probe(cerebellum(cfg_or_cerebellum, weights=weights))
    signals = _inputs(probe, signals, cycles, seed)
    gc = _gc_fraction(probe, probe.run(signals, warmup_cycles=warmup_cycles))
    sweep = pc_sweep(None, levels, signals, warmup_cycles=warmup_cycles, extremes=True, _probe=probe)
    if errors is None and sensed is None:
        errors = random_errors(probe.cb, len(signals), seed=seed)
    io = probe.rate_hz(probe.run(signals, errors=errors, sensed=sensed, delay_cycles=delay_cycles,
                                 warmup_cycles=warmup_cycles), "IO")
    return {"gc_active_fraction": gc, "pc_gain_hz_per_mv_ms": sweep.slope_hz_per_mv_ms,
            "pc_gain_residual_hz": sweep.residual_hz, "io_rate_hz": io,
            "dcn_modulation_by_pc": sweep.dcn_modulation, "pc_rate_monotonic": sweep.monotonic}
