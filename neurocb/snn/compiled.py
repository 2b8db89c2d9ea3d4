"""The compiled backend: many steps of a `Network` in one Numba-compiled call.

A NumPy step is a few dozen vectorised calls whose fixed cost (≈ 1 µs each) dominates a network
of this size (~1,600 neurons, ~60,000 synapses): about 5× real time with STDP. Running a whole
chunk of steps in compiled code removes that cost. The kernel works on the very arrays the NumPy
engine uses (state, weights, spike ring, traces, accumulators) and performs the same arithmetic
in the same order, so both backends give the same spikes (tests/snn/test_backends.py); the NumPy
engine stays the readable reference and the fallback where Numba is not installed.

Reads of a trace that holds nothing (a neuron that has not spiked) are skipped: they would
add exactly 0 to the accumulator.

Synaptic delivery is grouped by (channel, delay) as in the NumPy engine: channel 0 adds to I
directly, channel c > 0 into that step's kicks of the decaying current c, which then decays,
takes its kicks and is added to I over the span of its target populations only; the kernel
writes each step's input into `Network._I`, so `Network.input_current` reads the same after a
compiled chunk as after a NumPy step.

A chunk reads its external currents from a block, row k at step k: a one-row view of the bound
drives' currents, held for the chunk (drives then change only at chunk boundaries), or, for a run
given its inputs in advance, one row of every drive's currents per step, encoded by the drives
beforehand. It takes its noise pre-drawn from the network's generator, so the random stream is
the one NumPy uses.

A protocol may set the drives before every one-step chunk, so their encoding is compiled too
(`gaussian_exponent`, `error_current`, used by drives bound to a compiled network): the same
operations in the same order as `GaussianDrive` and `ErrorDrive`'s NumPy code, except the
exponential, which stays NumPy's (its SIMD exp and the libm exp Numba calls differ in the last
bit for some arguments).
"""

from __future__ import annotations

import math

import numpy as np

from .numba_cache import ensure_writable_cache

ensure_writable_cache()

try:
    import numba
    from numba.core import types as nb_types
    from numba.experimental import structref
    from numba.typed import List as TypedList
except ImportError:  # pragma: no cover - exercised where numba is absent
    numba = None

AVAILABLE = numba is not None
njit = numba.njit(cache=True, nogil=True) if AVAILABLE else (lambda f: f)
njit_inline = numba.njit(cache=True, nogil=True, inline="always") if AVAILABLE else (lambda f: f)

# Integer parameters of one plastic projection (`ip`), then float parameters (`fp`).
IP_PRE_KIND, IP_POST_KIND, IP_PRE_START, IP_PRE_N, IP_POST_START, IP_POST_N, IP_DELAY, IP_BLOCK, IP_EVERY, IP_NEAREST = range(10)
FP_PRE_AMP, FP_PRE_TAU1, FP_POST_AMP, FP_POST_TAU1, FP_SIGN, FP_LO, FP_HI = range(7)


@njit_inline
def trace_read(m, tl, table, kind, amp, tau1, i, t):
    lag = t - tl[i]
    decay = table[min(lag, table.size - 1)]
    if kind == 0:
        return amp * (decay * m[0, i])
    m0 = decay * m[0, i]
    m2 = decay * (m[2, i] + 2.0 * lag * m[1, i] + lag * lag * m[0, i])
    return amp * (m0 - m2 / (tau1 * tau1))

@njit_inline
def trace_spike(m, tl, table, kind, nearest, i, t):
    if nearest:
        m[0, i] = 0.0
        m[1, i] = 0.0
        m[2, i] = 0.0
    else:
        lag = t - tl[i]
        decay = table[min(lag, table.size - 1)]
        if kind == 0:
            m[0, i] = decay * m[0, i]
        else:
            m0, m1, m2 = m[0, i], m[1, i], m[2, i]
            m[0, i] = decay * m0
            m[1, i] = decay * (m1 + lag * m0)
            m[2, i] = decay * (m2 + 2.0 * lag * m1 + lag * lag * m0)
    m[0, i] += 1.0
    tl[i] = t

@njit
def neurons_nemo(v, u, a4, b, c, d, I, fired):
    """One NeMo step of every neuron, the reset of those that reach 30 mV and the finite check,
    in one pass: returns True if any v or u is not finite after the step.

    Branch-free: each of the 4 sub-steps computes the new (v, u) and keeps it only where v < 30
    (a select, the NumPy engine's `copyto(where=live)`), so the loop vectorises. The arithmetic
    and its order are the NumPy engine's (`IzhikevichState.step_nemo` then `_reset`), so the
    results are bit-identical. `fired[i]` says whether neuron i fired. x − x is 0 for finite x
    and NaN otherwise, so an OR of (x − x ≠ 0) finds non-finite state without a branch; unlike
    the NumPy engine's `isfinite(sum(v) + sum(u))` it cannot be tripped by a finite sum that
    overflows (state beyond 1e305 mV, which the next step would make infinite anyway).
    """
    bad = False
    for i in range(v.size):
        vi, ui = v[i], u[i]
        drive = I[i] * 0.25 + 35.0
        ai, bi = a4[i], b[i]
        for _ in range(4):
            live = vi < 30.0
            vn = (vi * 0.01 + 1.25) * vi + drive - ui * 0.25 + vi
            un = (bi * vn - ui) * ai + ui
            vi = vn if live else vi
            ui = un if live else ui
        f = vi >= 30.0
        vi = c[i] if f else vi
        ui = ui + d[i] if f else ui
        v[i], u[i] = vi, ui
        fired[i] = f
        bad |= ((vi - vi) + (ui - ui)) != 0.0
    return bad

@njit
def neurons_2003(v, u, a, b, c, d, I, fired):
    """One Izhikevich (2003) step with reset and finite check fused, as `neurons_nemo`."""
    bad = False
    for i in range(v.size):
        vi, ui = v[i], u[i]
        for _ in range(2):
            vi += ((((vi * 0.04 + 5.0) * vi + 140.0) - ui) + I[i]) * 0.5
        ui += (b[i] * vi - ui) * a[i]
        f = vi >= 30.0
        vi = c[i] if f else vi
        ui = ui + d[i] if f else ui
        v[i], u[i] = vi, ui
        fired[i] = f
        bad |= ((vi - vi) + (ui - ui)) != 0.0
    return bad

@njit
def run_chunk(bound, n_steps, t0, noise, plastic, inputs):
    """Run `n_steps` steps from step `t0` on the arrays held by `bound` (a `Bound`), with `noise`
    (steps × noisy neurons) pre-drawn, pairing for STDP if `plastic`; returns (spikes written to
    out_step/out_idx, the step whose state was non-finite or −1).

    The external currents of step t0 + k are row k of `inputs` (one value per entry of `ext_idx`),
    row k mod its rows: a one-row `inputs` holds them for the chunk.

    Delivery group g has delay `delays[g]` and `del_meta[g]` = (channel, first group of its
    channel, lo, hi: the neuron range it reaches); `syn` (channels × N) holds the decaying
    currents, `syn_span` their (lo, hi). `I` (the network's input vector), `part` (float, N),
    `kicks` (zero, like `syn`) and `fired` (bool, N) are written as scratch. The fields are
    unpacked once here: each one used is a reference counted on the way in and out.
    """
    numerics, v, u, a, a4, b, c, d = (bound.numerics, bound.v, bound.u, bound.a, bound.a4, bound.b,
                                      bound.c, bound.d)
    ext_idx, noisy, noise_sigma = bound.ext_idx, bound.noisy, bound.noise_sigma
    delays, del_meta, del_ptr, del_syn, del_post = (bound.delays, bound.del_meta, bound.del_ptr, bound.del_syn,
                                                    bound.del_post)
    w, ring, ring_n, syn, syn_decay, syn_span = (bound.w, bound.ring, bound.ring_n, bound.syn, bound.syn_decay,
                                                 bound.syn_span)
    pairing = bound.plastic if plastic else bound.frozen
    out_step, out_idx, I, part, kicks, fired = (bound.out_step, bound.out_idx, bound.I, bound.part, bound.kicks,
                                                bound.fired)
    N = v.size
    H = ring_n.size
    n_out = 0
    for k in range(n_steps):
        t = t0 + k
        I[:] = 0.0
        for g in range(delays.size):
            slot = (t - delays[g]) % H
            cnt = ring_n[slot]
            if cnt:
                chan, first, lo, hi = del_meta[g, 0], del_meta[g, 1], del_meta[g, 2], del_meta[g, 3]
                target = I if chan == 0 else kicks[chan - 1]
                into = target if first else part
                if not first:
                    part[lo:hi] = 0.0
                for s in range(cnt):
                    pre = ring[slot, s]
                    for j in range(del_ptr[g, pre], del_ptr[g, pre + 1]):
                        into[del_post[j]] += w[del_syn[j]]
                if not first:
                    for i in range(lo, hi):
                        target[i] += part[i]
        for ch in range(syn_decay.size):
            decay = syn_decay[ch]
            for i in range(syn_span[ch, 0], syn_span[ch, 1]):
                x = syn[ch, i] * decay + kicks[ch, i]
                syn[ch, i] = x
                kicks[ch, i] = 0.0
                I[i] += x
        row = k % inputs.shape[0]
        for e in range(ext_idx.size):
            I[ext_idx[e]] += inputs[row, e]
        for e in range(noisy.size):
            I[noisy[e]] += noise_sigma[e] * noise[k, e]
        if numerics == 0:
            bad = neurons_nemo(v, u, a4, b, c, d, I, fired)
        else:
            bad = neurons_2003(v, u, a, b, c, d, I, fired)
        slot = t % H
        n_fired = 0
        for i in range(N):
            ring[slot, n_fired] = i
            n_fired += fired[i]
        ring_n[slot] = n_fired
        if bad:
            return n_out, t
        for f in range(n_fired):
            out_step[n_out] = t
            out_idx[n_out] = ring[slot, f]
            n_out += 1
        for p in pairing:
            stdp_step(p, t, ring, ring_n, slot, n_fired, w)
    return n_out, -1

@njit_inline
def pair_side(ring, slot, count, start, n, ptr, items, other_l, other_m, other_t, other_table, other_kind,
              amp, tau1, own_m, own_t, own_table, own_kind, nearest, acc, t):
    """One side of the pairing: for each spike of this side's neurons (global indices in
    ring[slot, :count], population [start, start+n)), add the other side's trace to the
    accumulator of each of its synapses, then bump its own trace (the NumPy engine's order)."""
    for s in range(count):
        g = ring[slot, s]
        if g < start or g >= start + n:
            continue
        i = g - start
        for j in range(ptr[i], ptr[i + 1]):
            syn = items[j]
            if other_m[0, other_l[syn]] == 0.0:
                continue
            acc[syn] += trace_read(other_m, other_t, other_table, other_kind, amp, tau1, other_l[syn], t)
    for s in range(count):
        g = ring[slot, s]
        if g >= start and g < start + n:
            trace_spike(own_m, own_t, own_table, own_kind, nearest, g - start, t)


@njit
def stdp_step(p, t, ring, ring_n, slot, n_fired, w):
    """Pair step t's arrivals (acausal side, read post traces) then its firings (causal side, read
    pre traces) for one plastic projection, and apply on its schedule."""
    (ip, fp, pre_ptr, pre_items, post_ptr, post_items, pre_l, post_l, acc,
     pre_m, pre_t, pre_table, post_m, post_t, post_table) = p
    nearest = ip[IP_NEAREST] != 0
    sent = (t - ip[IP_DELAY]) % ring_n.size
    pair_side(ring, sent, ring_n[sent], ip[IP_PRE_START], ip[IP_PRE_N], pre_ptr, pre_items,
              post_l, post_m, post_t, post_table, ip[IP_POST_KIND], fp[FP_POST_AMP], fp[FP_POST_TAU1],
              pre_m, pre_t, pre_table, ip[IP_PRE_KIND], nearest, acc, t)
    pair_side(ring, slot, n_fired, ip[IP_POST_START], ip[IP_POST_N], post_ptr, post_items,
              pre_l, pre_m, pre_t, pre_table, ip[IP_PRE_KIND], fp[FP_PRE_AMP], fp[FP_PRE_TAU1],
              post_m, post_t, post_table, ip[IP_POST_KIND], nearest, acc, t)
    every = ip[IP_EVERY]
    if every > 0 and (t + 1) % every == 0:
        scale = fp[FP_SIGN] * 1.0
        lo, hi = fp[FP_LO], fp[FP_HI]
        base = ip[IP_BLOCK]
        for s in range(acc.size):
            x = w[base + s] + scale * acc[s]
            if x < lo:
                x = lo
            if x > hi:
                x = hi
            w[base + s] = x
            acc[s] = 0.0


def pack_plastic(projections, pops) -> "TypedList":
    """One tuple of arrays per plastic projection, in the layout `stdp_step` unpacks."""
    i0, f1, f2 = np.zeros(0, np.int64), np.zeros(0), np.zeros((3, 0))
    empty = (i0, f1, i0, i0, i0, i0, i0, i0, f1, f2, i0, f1, f2, i0, f1)
    out = TypedList.empty_list(numba.typeof(empty))
    for proj in projections:
        stdp = proj.stdp
        pre, post = pops[proj.pre], pops[proj.post]
        pt, qt = stdp.pre_trace, stdp.post_trace
        ip = np.array([pt.kind, qt.kind, pre.start, pre.N, post.start, post.N, proj.delay, proj.block.start,
                       proj.apply_every or 0, int(pt.nearest)], dtype=np.int64)
        fp = np.array([pt.amplitude, pt.tau1, qt.amplitude, qt.tau1, stdp.sign, *stdp.bounds])
        out.append((ip, fp, stdp.by_pre.ptr, stdp.by_pre.items.astype(np.int64), stdp.by_post.ptr,
                    stdp.by_post.items.astype(np.int64), stdp.pre.astype(np.int64), stdp.post.astype(np.int64),
                    stdp.acc, pt.m, pt.t, pt.decay, qt.m, qt.t, qt.decay))
    return out


@njit
def gaussian_exponent(value, lo, hi, saturate, owner, centre, den, out):
    """out[i] = −(ψ − ψ_c,i)² / (2σ_i²) for every neuron i of a Gaussian code, ψ = value[owner[i]]
    (clipped to [lo, hi] of its variable if `saturate`): `GaussianDrive.set`'s arithmetic, in its
    order, so the result is bit-identical. The exponential itself stays NumPy's (its SIMD exp
    and the libm exp Numba calls differ in the last bit for some arguments)."""
    for i in range(out.size):
        k = owner[i]
        psi = value[k]
        if saturate:  # np.clip: max with lo, then min with hi; NaN stays NaN
            if psi < lo[k]:
                psi = lo[k]
            if psi > hi[k]:
                psi = hi[k]
        x = psi - centre[i]
        out[i] = -(x * x) / den[i]


@njit
def error_current(value, threshold, i_max, positive, negative, current):
    """`ErrorDrive.set`'s rule: no current, then i_max into the positive (negative) assembly of
    every DOF whose error is above `threshold` (below −`threshold`); `positive` and `negative`
    hold each DOF's (start, stop)."""
    current[:] = 0.0
    for j in range(value.size):
        e = value[j]
        if e > threshold:
            current[positive[j, 0]:positive[j, 1]] = i_max
        elif e < -threshold:
            current[negative[j, 0]:negative[j, 1]] = i_max


# What `run_chunk` reads and writes that stays the same for a network's lifetime: one `Bound`
# record, so that a call passes one object instead of thirty arrays.
BOUND_FIELDS = ("numerics", "v", "u", "a", "a4", "b", "c", "d", "ext_idx", "noisy", "noise_sigma",
                "delays", "del_meta", "del_ptr", "del_syn", "del_post", "w", "ring", "ring_n",
                "syn", "syn_decay", "syn_span", "plastic", "frozen",
                "out_step", "out_idx", "I", "part", "kicks", "fired")

if AVAILABLE:
    @structref.register
    class BoundType(nb_types.StructRef):
        """The Numba type of a `Bound` record (one per combination of its fields' types)."""

        def preprocess_fields(self, fields):
            return tuple((name, nb_types.unliteral(typ)) for name, typ in fields)

    class Bound(structref.StructRefProxy):
        """A kernel's fixed arguments as one record of references to the network's own arrays
        (written in place by the kernel, seen at once from Python).

        Numba's dispatch costs about 75 ns per array argument (its type is looked up, then it is
        unboxed): with thirty of them a one-step call spent more time getting in than stepping.
        A record is one argument whatever it holds.
        """

        def __new__(cls, *fields):
            return _new_bound(*fields)

    structref.define_proxy(Bound, BoundType, list(BOUND_FIELDS))

    @njit
    def _new_bound(*fields):
        return Bound(*fields)


class ChunkRunner:
    """Runs a `Network` in compiled chunks; built once per network, reusing its buffers.

    The kernel's arguments that never change (state, parameters, synapses, buffers: the same
    array objects for the network's lifetime, all written in place) are bound once into a
    `Bound` record, so a call costs Numba's dispatch of five arguments and little else: with one
    call per step (an input that changes every step) the fixed cost is what limits speed.
    """

    def __init__(self, net, max_spikes: int = 2_000_000):
        self.net = net
        groups = list(net._delivery.items())
        self.delays = np.array([d for (_, d), _ in groups], dtype=np.int64)
        chans = [c for (c, _), _ in groups]
        spans = [(0, net.N)] + [(s.start, s.stop) for s in net._syn_span]
        self.del_meta = np.array([[c, g == 0 or chans[g - 1] != c, *spans[c]] for g, c in enumerate(chans)],
                                 dtype=np.int64).reshape(len(groups), 4)
        self.syn_span = np.array(spans[1:], dtype=np.int64).reshape(len(spans) - 1, 2)
        self.del_ptr = np.zeros((len(groups), net.N + 1), dtype=np.int64)
        items, offset = [], 0
        for g, (_, csr) in enumerate(groups):
            self.del_ptr[g] = csr.ptr + offset
            items.append(csr.items)
            offset += csr.items.size
        self.del_items = np.concatenate(items).astype(np.int64) if items else np.zeros(0, np.int64)
        self.del_post = net.syn_post[self.del_items]
        self.max_steps = max(1, min(1000, max_spikes // max(net.N, 1)))
        self.out_step = np.empty(self.max_steps * net.N, dtype=np.int64)
        self.out_idx = np.empty(self.max_steps * net.N, dtype=np.int64)
        self.numerics = 0 if net.numerics == "nemo" else 1
        nrn = net.neurons
        ext_idx, ext_val = net._external()
        self.held = ext_val[None]
        """The drives' currents as a one-row block: a view, so what `Drive.set` writes is read."""
        self.bound = Bound(
            self.numerics, nrn.v, nrn.u, nrn.a, nrn._quarter_a, nrn.b, nrn.c, nrn.d,
            ext_idx, net._noisy, net._noise_sigma,
            self.delays, self.del_meta, self.del_ptr, self.del_items, self.del_post, net.w, net._ring,
            net._ring_n, net._syn, net._syn_decay, self.syn_span,
            pack_plastic(net._plastic, net.pops), pack_plastic([], net.pops),
            self.out_step, self.out_idx, net._I, np.empty(net.N), np.zeros_like(net._syn),
            np.empty(net.N, dtype=np.bool_))

    def run(self, n_steps: int, noise: np.ndarray, inputs: np.ndarray | None = None):
        """Advance `n_steps` (≤ `max_steps`) steps from `net.t` with the drives' current values,
        or with row k of `inputs` (C-ordered float, n_steps × external currents in the order of
        `Network._external`) as the external currents of step k; returns (steps, neurons) of all
        spikes and the step at which the state became non-finite (−1 if none)."""
        net = self.net
        n_out, bad = run_chunk(self.bound, n_steps, net.t, noise, net.plastic,
                               self.held if inputs is None else inputs)
        return self.out_step[:n_out], self.out_idx[:n_out], bad
