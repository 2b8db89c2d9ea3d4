"""Trace-based STDP with accumulate-then-apply, as NeMo does it (docs/model.md §3–§4).

Pairing is done with spike traces kept *lazily*: each neuron's trace is stored with the step of
its last update and decayed in closed form only when it is read or bumped, so a step costs work
per spike and per synapse of a spiking neuron, never per pair and never per silent neuron.

Timing: Δt = t_post − t_pre with t_pre the step the presynaptic spike *arrives* (fire + delay),
as in NeMo. A spike that arrives in the step its target fires contributed to that firing and
is paired as causal (Δt = 0, the "pre-before-post" side).

Changes accumulate per synapse and are added to the weights only by `apply(reward)`
(w += sign·reward·acc, the sign making potentiation strengthen inhibitory synapses too), then
clipped to [0, w_max] or [w_max, 0] so that no weight changes sign (docs/model.md §3).
"""

from __future__ import annotations

import numpy as np

from ..config.schema import AntisymmetricSTDP, SymmetricSTDP
from .connect import CSR


STDP_RULES = (AntisymmetricSTDP, SymmetricSTDP)
"""The rules this module runs spike by spike; any other (the climbing-fibre rule) is applied by a
model between runs, on the projection's weights."""


EXP, HAT = 0, 1


class Trace:
    """A lazily decayed spike trace per neuron, read as the STDP kernel summed over past spikes.

    Kind `EXP`: K(s) = A·exp(−s/τ). Kind `HAT`: K(s) = S·(1 − (s/τ1)²)·exp(−s/τ2), the symmetric
    kernel, kept exactly with three moments m_j = Σ s_k^j·exp(−s_k/τ2), j = 0, 1, 2, which shift in
    closed form: after Δ steps, m0 ← e·m0, m1 ← e·(m1 + Δ·m0), m2 ← e·(m2 + 2Δ·m1 + Δ²·m0),
    e = exp(−Δ/τ2). `m[0]` alone serves `EXP`. State is plain arrays (`m`, `t`), shared with the
    compiled backend, which implements the same arithmetic in the same order.

    Lags are whole steps, so e = exp(−Δ/τ) is looked up in a table (`decay`) rather than computed
    per synapse; spikes older than 40τ (weight < 5·10⁻¹⁸ of a fresh one) are forgotten.
    """

    def __init__(self, n: int, kind: int, amplitude: float, tau_ms: float, tau1_ms: float, nearest: bool):
        self.kind, self.amplitude, self.tau, self.tau1, self.nearest = kind, amplitude, tau_ms, tau1_ms, nearest
        self.m = np.zeros((3, n))
        self.t = np.zeros(n, dtype=np.int64)
        horizon = int(np.ceil(40.0 * tau_ms))
        self.decay = np.exp(-np.arange(horizon + 1) / tau_ms)
        self.decay[horizon] = 0.0

    def _shifted(self, idx: np.ndarray, t: int) -> np.ndarray:
        lag = t - self.t[idx]
        decay = self.decay[np.minimum(lag, self.decay.size - 1)]
        if self.kind == EXP:
            return (decay * self.m[0, idx])[None]
        m0, m1, m2 = self.m[:, idx]
        return decay * np.stack((m0, m1 + lag * m0, m2 + 2.0 * lag * m1 + lag * lag * m0))

    def read(self, idx: np.ndarray, t: int) -> np.ndarray:
        """Σ_k K(t − t_k) over the past spikes of neurons `idx`."""
        m = self._shifted(idx, t)
        if self.kind == EXP:
            return self.amplitude * m[0]
        return self.amplitude * (m[0] - m[2] / (self.tau1 * self.tau1))

    def spike(self, idx: np.ndarray, t: int) -> None:
        """Neurons `idx` spiked at step t (`nearest`: forget earlier spikes)."""
        if self.nearest:
            self.m[:, idx] = 0.0
        else:
            self.m[: 1 if self.kind == EXP else 3, idx] = self._shifted(idx, t)
        self.m[0, idx] += 1.0
        self.t[idx] = t


class STDP:
    """STDP of one plastic projection whose synapses are (pre[k], post[k]), k = 0..S−1.

    `pre_trace` is read at postsynaptic firing (causal side, Δt ≥ 0), `post_trace` at spike
    arrival (acausal side, Δt < 0); for the antisymmetric rule the latter carries −S_a.
    """

    def __init__(self, rule: AntisymmetricSTDP | SymmetricSTDP, pre: np.ndarray, post: np.ndarray,
                 n_pre: int, n_post: int, sign: float, w_max: float | None):
        nearest = rule.pairing == "nearest"
        if isinstance(rule, AntisymmetricSTDP):
            self.pre_trace = Trace(n_pre, EXP, rule.S_b, rule.tau_b_ms, 1.0, nearest)
            self.post_trace = Trace(n_post, EXP, -rule.S_a, rule.tau_a_ms, 1.0, nearest)
        else:
            self.pre_trace = Trace(n_pre, HAT, rule.S, rule.tau2_ms, rule.tau1_ms, nearest)
            self.post_trace = Trace(n_post, HAT, rule.S, rule.tau2_ms, rule.tau1_ms, nearest)
        self.pre, self.post = pre, post
        self.by_pre, self.by_post = CSR(pre, n_pre), CSR(post, n_post)
        self.sign = sign
        self.bounds = (0.0, np.inf if w_max is None else w_max) if sign > 0 else (-np.inf if w_max is None else w_max, 0.0)
        self.acc = np.zeros(pre.size)

    def on_step(self, t: int, arrived: np.ndarray, fired: np.ndarray) -> None:
        """Pair the presynaptic spikes arriving at step t and the postsynaptic spikes of step t."""
        if arrived.size:
            syn = self.by_pre.gather(arrived)
            self.acc[syn] += self.post_trace.read(self.post[syn], t)
            self.pre_trace.spike(arrived, t)
        if fired.size:
            syn = self.by_post.gather(fired)
            self.acc[syn] += self.pre_trace.read(self.pre[syn], t)
            self.post_trace.spike(fired, t)

    def apply(self, w: np.ndarray, reward: float | np.ndarray = 1.0) -> None:
        """w += sign·reward·acc, clipped to the sign-preserving bounds; the accumulator is cleared.

        `reward` is one number (NeMo's global `apply_stdp(reward)`) or one per postsynaptic neuron:
        a local teaching signal, e.g. each Purkinje cell's climbing fibre gating its own parallel
        fibres (reward 0 discards that neuron's accumulated pairings).
        """
        if np.ndim(reward) == 0:
            w += (self.sign * reward) * self.acc
        else:
            w += self.sign * np.asarray(reward, float)[self.post] * self.acc
        np.clip(w, *self.bounds, out=w)
        self.acc[:] = 0.0
