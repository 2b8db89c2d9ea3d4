"""A compiled spiking network: build a `NetworkConfig` into arrays, then step it (docs/model.md §2–§4).

All populations share one state vector (global neuron index = population offset + local index)
and all synapses one weight vector (each projection a contiguous block), so a step is a fixed,
small number of vectorised operations whatever the number of populations:

1. deliver: spikes fired `delay` steps ago add their weights to I (one gather per delay value
   and synaptic channel);
2. decay each synaptic current, add its kicks, add it to I;
3. add external drives and noise σ·N(0, 1);
4. integrate every neuron one 1 ms step (NeMo or Izhikevich-2003 numerics) → fired;
5. pair spikes for STDP (per plastic projection, work per spike) and apply on schedule.

A projection with `tau_syn_ms` = 0 (the default) is instantaneous: a spike adds w to the
target's I on the one step it arrives. Projections with τ > 0 share one decaying current per
distinct τ (a "channel", an N-vector of which only the span of its target populations is
touched): each step it is multiplied by exp(−1/τ), then that step's arriving weights are added,
and the result is added to I — exact exponential decay sampled at whole steps, with the kick at
full weight on its arrival step (w is the peak current, not normalised: NEST's `iaf_psc_exp`).
With τ = 0 everywhere there is no channel and a step is exactly what it was without them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config.schema import NetworkConfig
from . import compiled, connect
from .inputs import Drive, build_drive
from .neurons import IzhikevichState
from .plasticity import STDP, STDP_RULES
from .size import check_size


BACKENDS = ("auto", "numpy", "numba")


class SimulationError(RuntimeError):
    """The simulation cannot go on meaningfully (e.g. a neuron's state became non-finite)."""


@dataclass(frozen=True)
class PopulationView:
    """Where a population lives in the global index space."""

    name: str
    start: int
    N: int
    assemblies: dict[str, slice]

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.N)


@dataclass
class ProjectionView:
    """A projection's synapses: global pre/post indices and its block of the weight vector."""

    name: str
    pre: str
    post: str
    block: slice
    pre_local: np.ndarray
    post_local: np.ndarray
    delay: int
    tau_syn: float = 0.0
    stdp: STDP | None = None
    apply_every: int | None = None


class Network:
    """A network built from its config with a seed tree (`numpy.random.SeedSequence`).

    Connectivity, noise and input schedules each draw from their own child generator, so that
    e.g. changing the noise leaves the connectivity of the same seed unchanged. A config with
    `scale` ≠ 1 is built as `spec.scaled()` (bigger populations, the same fan-in).
    """

    def __init__(self, spec: NetworkConfig, seed: int | None = None, backend: str = "auto"):
        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; expected one of {', '.join(BACKENDS)}")
        if backend == "numba" and not compiled.AVAILABLE:
            raise ValueError("backend 'numba' needs the numba package (pip install numba)")
        self.backend = "numba" if backend == "numba" or (backend == "auto" and compiled.AVAILABLE) else "numpy"
        problems = [f"{'.'.join(map(str, loc))}: {msg}" for loc, msg in spec.reference_issues()]
        if problems:
            raise ValueError("inconsistent network config: " + "; ".join(problems))
        self.scale = spec.scale
        if spec.scale != 1:
            spec = spec.scaled()
            problems = [f"{'.'.join(map(str, loc))}: {msg}" for loc, msg in spec.reference_issues()]
            if problems:
                raise ValueError(f"inconsistent network config at scale {self.scale:g}: " + "; ".join(problems))
        check_size(spec)
        self.spec = spec
        """The config as built: `NetworkConfig.scaled` of the one given (`scale` is kept in `scale`)."""
        self.seed = spec.seed if seed is None else seed
        conn_seq, noise_seq, input_seq = np.random.SeedSequence(self.seed).spawn(3)
        self.numerics = spec.numerics
        self._build_populations()
        self._noise_rng = np.random.default_rng(noise_seq)
        self._build_projections(np.random.default_rng(conn_seq))
        input_rng = np.random.default_rng(input_seq)
        self.drives: dict[str, Drive] = {
            name: build_drive(inp, spec.populations[inp.target], self.pops[inp.target].start, input_rng)
            for name, inp in spec.inputs.items()
        }
        self.t = 0
        self._I = np.zeros(self.N)
        self._syn = np.zeros((len(self.syn_taus), self.N))
        self._kicks = np.zeros((len(self.syn_taus), self.N))
        hist_len = max((p.delay for p in self.projections.values()), default=1) + 1
        self._ring = np.zeros((hist_len, self.N), dtype=np.int64)
        self._ring_n = np.zeros(hist_len, dtype=np.int64)
        self._step_neurons = self.neurons.stepper(self.numerics)
        self._runner = None
        self._bound_external = None
        self._scheduled = [d for d in self.drives.values() if d.schedule is not None]
        self._no_noise = np.zeros((0, 0))
        self._columns: dict[str, slice] = {}
        """Each bound drive's columns in the compiled kernel's external-current vector."""
        self.plastic = True
        """Whether STDP pairs spikes; off, a run changes no trace or accumulator (e.g. a trained
        network used as a controller, whose changes would never be applied)."""

    def _build_populations(self) -> None:
        self.pops: dict[str, PopulationView] = {}
        start = 0
        params = {k: [] for k in ("a", "b", "c", "d", "v", "sigma")}
        for name, pop in self.spec.populations.items():
            asm = {a: slice(start + s.start, start + s.stop) for a, s in pop.assembly_slices().items()}
            self.pops[name] = PopulationView(name, start, pop.N, asm)
            for key in ("a", "b", "c", "d"):
                params[key].append(np.full(pop.N, getattr(pop, key)))
            params["v"].append(np.full(pop.N, pop.v_init))
            params["sigma"].append(np.broadcast_to(np.asarray(pop.noise_sigma, float), (pop.N,)))
            start += pop.N
        self.N = start
        cat = {k: np.concatenate(v) for k, v in params.items()}
        self.neurons = IzhikevichState(cat["a"], cat["b"], cat["c"], cat["d"], cat["v"])
        self._noisy = np.flatnonzero(cat["sigma"] > 0)
        self._noise_sigma = cat["sigma"][self._noisy]
        self._bounds = np.array([p.start for p in self.pops.values()] + [self.N])

    def _build_projections(self, rng: np.random.Generator) -> None:
        self.projections: dict[str, ProjectionView] = {}
        weights, pres, posts, delays, taus = [], [], [], [], []
        offset = 0
        for name, proj in self.spec.projections.items():
            pre, post = self.pops[proj.pre], self.pops[proj.post]
            source = self.spec.populations[proj.pre]
            if proj.pre_assemblies is not None:
                chosen, source = source.local_indices(proj.pre_assemblies), source.restricted_to(proj.pre_assemblies)
            slices = list(source.assembly_slices().values())
            if proj.lateral_sigma_neurons is not None:
                pre_l, post_l, w0 = connect.lateral(slices, proj.w_init, proj.lateral_sigma_neurons)
            else:
                pre_l, post_l = connect.build(proj.kind, proj.value, source.N, post.N, rng,
                                              slices if proj.per_pre_assembly else None)
                w0 = np.full(pre_l.size, proj.w_init)
            if proj.pre_assemblies is not None:
                pre_l = chosen[pre_l]
            n = pre_l.size
            view = ProjectionView(name, proj.pre, proj.post, slice(offset, offset + n), pre_l, post_l, proj.delay_ms,
                                  proj.tau_syn_ms)
            rule = self.spec.plasticity[proj.plasticity] if proj.plasticity is not None else None
            if isinstance(rule, STDP_RULES):
                view.stdp = STDP(rule, pre_l, post_l, pre.N, post.N, proj.sign, proj.w_max)
                view.apply_every = rule.apply_every_ms
            self.projections[name] = view
            weights.append(w0)
            pres.append(pre_l + pre.start)
            posts.append(post_l + post.start)
            delays.append(np.full(n, proj.delay_ms))
            taus.append(np.full(n, proj.tau_syn_ms))
            offset += n
        cat = lambda xs, dt: np.concatenate(xs).astype(dt) if xs else np.zeros(0, dt)  # noqa: E731
        self.w = cat(weights, float)
        self.syn_pre, self.syn_post = cat(pres, np.int64), cat(posts, np.int64)
        syn_delay, syn_tau = cat(delays, np.int64), cat(taus, float)
        self.syn_taus = tuple(float(x) for x in np.unique(syn_tau[syn_tau > 0]))
        """The distinct synaptic time constants τ > 0 (ms), ascending: channel c + 1 is `syn_taus[c]`."""
        syn_chan = np.searchsorted(self.syn_taus, syn_tau) + 1
        syn_chan[syn_tau == 0] = 0
        self._syn_decay = np.exp(-1.0 / np.asarray(self.syn_taus, float))
        spans = [(self.N, 0)] * len(self.syn_taus)
        for proj in self.projections.values():
            if proj.tau_syn > 0:
                c, post = self.syn_taus.index(proj.tau_syn), self.pops[proj.post]
                spans[c] = (min(spans[c][0], post.start), max(spans[c][1], post.start + post.N))
        self._syn_span = [slice(lo, hi) for lo, hi in spans]
        self._delivery = {}
        """(channel, delay) → CSR of the synapses in it by global pre index; channel 0 is
        instantaneous, channel c > 0 the current of τ = `syn_taus[c − 1]`. Sorted by channel, then delay."""
        for c in range(len(self.syn_taus) + 1):
            for d in np.unique(syn_delay[syn_chan == c]):
                sel = (syn_chan == c) & (syn_delay == d)
                self._delivery[(c, int(d))] = connect.CSR(self.syn_pre[sel], self.N, np.flatnonzero(sel))
        self._plastic = [p for p in self.projections.values() if p.stdp is not None]

    # -- running ---------------------------------------------------------------------------

    def step(self, force: np.ndarray | None = None) -> np.ndarray:
        """Advance one 1 ms step; returns the sorted global indices of neurons that fired.

        `force` (global indices) makes those neurons fire this step whatever their input, as
        NeMo's stimulus does (used to test STDP with exact spike timings).
        """
        t, I = self.t, self._I
        I[:] = 0.0
        kicks = self._kicks
        if self.syn_taus:
            kicks[:] = 0.0
        for (chan, delay), csr in self._delivery.items():
            sent = self._sent(t - delay)
            if sent.size:
                syn = csr.gather(sent)
                into = kicks[chan - 1] if chan else I
                into += np.bincount(self.syn_post[syn], weights=self.w[syn], minlength=self.N)
        for c, span in enumerate(self._syn_span):
            current = self._syn[c, span]
            current *= self._syn_decay[c]
            current += kicks[c, span]
            I[span] += current
        for drive in self.drives.values():
            drive.advance(t)
            I[drive.sl] += drive.current
        if self._noisy.size:
            I[self._noisy] += self._noise_sigma * self._noise_rng.standard_normal(self._noisy.size)
        u_before = self.neurons.u[force] if force is not None and len(force) else None
        with np.errstate(over="ignore", invalid="ignore"):
            fired = self._step_neurons(I)
        if force is not None and len(force):
            fired = self._force(np.asarray(force, dtype=np.int64), fired, u_before)
        if not math.isfinite(self.neurons.v.sum() + self.neurons.u.sum()):
            self._raise_non_finite()
        slot = t % len(self._ring_n)
        self._ring[slot, : fired.size] = fired
        self._ring_n[slot] = fired.size
        if self._plastic and self.plastic:
            self._plasticity(t, fired)
        self.t = t + 1
        return fired

    def _sent(self, t: int) -> np.ndarray:
        """Sorted global indices of the neurons that fired at step t (within the longest delay)."""
        slot = t % len(self._ring_n)
        return self._ring[slot, : self._ring_n[slot]]

    def _force(self, force: np.ndarray, fired: np.ndarray, u_before: np.ndarray) -> np.ndarray:
        """Make `force` fire this step: reset from their state before the step, v ← c, u ← u + d."""
        n = self.neurons
        n.v[force] = n.c[force]
        n.u[force] = u_before + n.d[force]
        return np.union1d(fired, force)

    def _plasticity(self, t: int, fired: np.ndarray) -> None:
        cuts = np.searchsorted(fired, self._bounds)
        split = {name: (fired[cuts[i]:cuts[i + 1]], pop.start) for i, (name, pop) in enumerate(self.pops.items())}
        for proj in self._plastic:
            sent = self._sent(t - proj.delay)
            pre = self.pops[proj.pre]
            lo, hi = np.searchsorted(sent, (pre.start, pre.start + pre.N))
            post_fired, post_start = split[proj.post]
            proj.stdp.on_step(t, sent[lo:hi] - pre.start, post_fired - post_start)
            if proj.apply_every is not None and (t + 1) % proj.apply_every == 0:
                proj.stdp.apply(self.w[proj.block])

    def _raise_non_finite(self) -> None:
        bad = np.flatnonzero(~(np.isfinite(self.neurons.v) & np.isfinite(self.neurons.u)))
        which = np.searchsorted(self._bounds, bad, side="right") - 1
        names = list(self.pops)
        counts = {names[i]: int((which == i).sum()) for i in np.unique(which)}
        where = ", ".join(f"{name} ({n} neuron{'s' if n > 1 else ''})" for name, n in counts.items())
        raise SimulationError(
            f"non-finite neuron state at step {self.t} (t = {self.t} ms) in {where} under "
            f"numerics '{self.numerics}'" + (" — PC (a = 1.74) is unstable under izhikevich2003; use nemo"
                                            if self.numerics == "izhikevich2003" else "")
        )

    def run(self, steps: int, monitors: tuple = (), progress=None, inputs: dict | None = None) -> None:
        """Run `steps` steps, handing the spikes to every monitor's `record_chunk(t0, n, steps, neurons)`.

        `progress`, if given, is called with the number of steps done as the run goes.
        The NumPy backend steps one by one; the Numba backend runs compiled chunks that end
        where a scheduled drive changes value, with identical results.

        `inputs` gives drives their values for every step in advance, as Brian2's TimedArray or
        NEST's step_current_generator do: drive name → a (steps, n_values) array (one value per
        row, as `Drive.set` takes it) whose row k is applied at the start of step `t + k` exactly
        as `set(row)` before a one-step run would be. The spikes and state are those of that
        per-step loop, bit for bit, and afterwards each drive's `value` and `current` are those
        of its last row; but the Numba backend runs long chunks with the drives encoding their
        rows a chunk at a time (`Drive.encode`) instead of one kernel call per step. Drives not
        named hold their values (or follow their schedules); a drive with a schedule of its own
        cannot be named.
        """
        blocks = self._check_inputs(inputs, steps) if inputs else {}
        if self.backend == "numba":
            self._run_compiled(steps, monitors, progress, blocks)
            return
        with np.errstate(over="ignore", invalid="ignore"):
            for k in range(steps):
                t = self.t
                for name, block in blocks.items():
                    self.drives[name].set(block[k])
                fired = self.step()
                if monitors:
                    when = np.full(fired.size, t, dtype=np.int64)
                    for m in monitors:
                        m.record_chunk(t, 1, when, fired)
                if progress is not None and (k + 1) % 100 == 0:
                    progress(100)
        if progress is not None and steps % 100:
            progress(steps % 100)

    def _check_inputs(self, inputs: dict, steps: int) -> dict[str, np.ndarray]:
        """`run`'s `inputs` as float (steps, n_values) blocks, or a clear error (unknown drive,
        wrong shape, a drive with its own schedule) before anything has run."""
        unknown = [name for name in inputs if name not in self.drives]
        if unknown:
            raise KeyError(f"inputs for unknown drive{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}; "
                           f"this network's drives: {', '.join(self.drives) or 'none'}")
        return {name: self.drives[name].check_block(name, values, steps) for name, values in inputs.items()}

    def prepare(self) -> None:
        """Compile (or load from Numba's cache) the kernel now rather than on the first `run`."""
        if self.backend == "numba" and self._runner is None:
            self._bind_drives()
            self._runner = compiled.ChunkRunner(self)
            self._runner.run(0, self._no_noise)

    def _bind_drives(self) -> None:
        """Make every drive's `current` a view into one vector, so the compiled kernel reads the
        drives' values where `Drive.set` writes them (in place) without a copy per call."""
        if not self.drives:
            return
        idx, val = self._external()
        offset = 0
        for name, d in self.drives.items():
            n = d.current.size
            d.bind(val[offset:offset + n])
            self._columns[name] = slice(offset, offset + n)
            offset += n
        self._bound_external = (idx, val)

    def _run_compiled(self, steps: int, monitors: tuple, progress, blocks: dict[str, np.ndarray]) -> None:
        if self._runner is None:
            self.prepare()
        runner, scheduled, noisy = self._runner, self._scheduled, self._noisy.size
        start = t0 = self.t
        end = t0 + steps
        applied = -1  # the last row of `blocks` a step has run with
        try:
            while t0 < end:
                n = min(end - t0, runner.max_steps)
                for drive in scheduled:
                    drive.advance(t0)
                    n = min(n, drive.schedule.hold - t0 % drive.schedule.hold)
                noise = self._noise_rng.standard_normal((n, noisy)) if noisy else self._no_noise
                inputs = self._input_block(blocks, t0 - start, n) if blocks else None
                steps_, neurons_, bad = runner.run(n, noise, inputs)
                applied = (int(bad) if bad >= 0 else t0 + n - 1) - start
                if bad >= 0:
                    self.t = int(bad)
                    self._raise_non_finite()
                self.t = t0 + n
                for m in monitors:
                    m.record_chunk(t0, n, steps_, neurons_)
                if progress is not None:
                    progress(n)
                t0 += n
        finally:
            if applied >= 0:  # leave each drive as the per-step loop would: set to its last row run
                for name, block in blocks.items():
                    self.drives[name].set(block[applied])

    def _input_block(self, blocks: dict[str, np.ndarray], k: int, n: int) -> np.ndarray:
        """The kernel's external currents for rows k … k+n−1 of a run's input `blocks`, one row
        per step: the drives given values encode those rows, the others repeat what they hold.
        Encoded a chunk at a time, so memory stays bounded whatever the run's length."""
        out = np.empty((n, self._bound_external[1].size))
        for name, drive in self.drives.items():
            out[:, self._columns[name]] = drive.encode(blocks[name][k:k + n]) if name in blocks else drive.current
        return out

    def _external(self) -> tuple[np.ndarray, np.ndarray]:
        """Every drive's current as (global index, value) pairs, in the order `step` adds them
        (once the drives are bound, the bound vectors themselves)."""
        if self._bound_external is not None:
            return self._bound_external
        if not self.drives:
            return np.zeros(0, np.int64), np.zeros(0)
        idx = np.concatenate([np.arange(d.sl.start, d.sl.stop) for d in self.drives.values()])
        val = np.concatenate([d.current for d in self.drives.values()])
        return idx, val

    def reset_state(self) -> None:
        """Back to rest without forgetting what was learnt: v = v_init, u = b·v, no spikes in
        flight, no synaptic current, empty STDP traces and accumulators; weights, time and random
        streams are kept."""
        v0 = np.concatenate([np.full(p.N, self.spec.populations[name].v_init) for name, p in self.pops.items()])
        self.neurons.v[:] = v0
        self.neurons.u[:] = self.neurons.b * v0
        self._ring_n[:] = 0
        self._syn[:] = 0.0
        for proj in self._plastic:
            for trace in (proj.stdp.pre_trace, proj.stdp.post_trace):
                trace.m[:] = 0.0
            proj.stdp.acc[:] = 0.0

    # -- plasticity and weights ---------------------------------------------------------------

    def apply_plasticity(self, reward: float | np.ndarray = 1.0, projections: list[str] | None = None) -> None:
        """Add accumulated STDP changes (× reward) to the weights, as NeMo's `apply_stdp`.

        `reward` may also be an array with one value per neuron of the projections' common
        postsynaptic population (see `STDP.apply`).
        """
        for proj in self._plastic:
            if projections is None or proj.name in projections:
                proj.stdp.apply(self.w[proj.block], reward)

    def plasticity_accumulator(self, projection: str) -> np.ndarray:
        """The STDP changes a plastic projection has accumulated since they were last applied (a
        writable view): what `apply_plasticity` will add, × reward. A model that credits the
        pairings of an earlier cycle (an eligibility trace) swaps its own copies in and out."""
        for proj in self._plastic:
            if proj.name == projection:
                return proj.stdp.acc
        raise KeyError(f"{projection!r} is not a plastic projection of this network")

    @property
    def input_current(self) -> np.ndarray:
        """Each neuron's total input current I on the last step run (read-only, global index):
        instantaneous kicks, decaying synaptic currents, drives and noise, as the neurons saw it.
        Zero before the first step."""
        view = self._I.view()
        view.flags.writeable = False
        return view

    def synaptic_current(self, tau_syn_ms: float) -> np.ndarray:
        """The decaying synaptic current of time constant `tau_syn_ms` after the last step
        (read-only, global index; zero outside the populations that such projections reach)."""
        if tau_syn_ms not in self.syn_taus:
            raise KeyError(f"no projection has tau_syn_ms = {tau_syn_ms:g}; "
                           f"these do: {', '.join(f'{x:g}' for x in self.syn_taus) or 'none'}")
        view = self._syn[self.syn_taus.index(tau_syn_ms)].view()
        view.flags.writeable = False
        return view

    def weights(self, projection: str) -> np.ndarray:
        """The weights of one projection (a view: writing to it changes the network)."""
        return self.w[self.projections[projection].block]

    def local(self, pop: str, fired: np.ndarray) -> np.ndarray:
        """Local indices, within population `pop`, of the global indices in sorted `fired`."""
        p = self.pops[pop]
        lo, hi = np.searchsorted(fired, (p.start, p.start + p.N))
        return fired[lo:hi] - p.start
