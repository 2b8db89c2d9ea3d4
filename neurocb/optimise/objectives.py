"""The objective terms O_i of the layer-by-layer optimisation (docs/model.md §8), from recorded spikes.

Every function here is pure: it takes spike counts (or rates, errors, times) already recorded
per test input and returns an :class:`Objective`, whose `terms` are reported one by one beside
the weighted sum f_i = O_i · w_i. Names follow the paper: ``O1_2`` is O1².

Counts are arrays of shape (N_test, N_pop): the spikes each neuron fired in the scoring window
of each test input; rates are those counts over the window, in Hz.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

__all__ = [
    "Objective",
    "gaussian_mle",
    "f1_mf",
    "f2_gc",
    "f3_pc",
    "f4_dcn",
    "xnor",
    "e_pred",
    "improvement_score",
    "label",
]

SUPERSCRIPT = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")


def label(term: str) -> str:
    """Display name of a term key: ``O2_3`` → ``O2³``."""
    head, _, sup = term.partition("_")
    return head + sup.translate(SUPERSCRIPT)


@dataclass(frozen=True)
class Objective:
    """The terms O_i of one evaluation, their weights w_i, and measured statistics.

    Attributes
    ----------
    terms : dict
        Term key (``O1_1`` …) → value.
    weights : dict
        Term key → weight; the loss is Σ w·O over `terms`.
    stats : dict
        Measured firing statistics (Hz, counts) to compare with the paper (docs/model.md §10).
    """

    terms: dict[str, float]
    weights: dict[str, float]
    stats: dict[str, float] = field(default_factory=dict)

    @property
    def loss(self) -> float:
        """f_i = O_i · w_i (docs/model.md §8)."""
        return float(sum(self.weights[k] * v for k, v in self.terms.items()))


def _weighted(prefix: str, values: Sequence[float], weights: Sequence[float], stats) -> Objective:
    if len(values) != len(weights):
        raise ValueError(f"{len(weights)} weights for {len(values)} terms of {prefix}")
    keys = [f"{prefix}_{k + 1}" for k in range(len(values))]
    return Objective(dict(zip(keys, map(float, values))), dict(zip(keys, map(float, weights))),
                     {k: float(v) for k, v in stats.items()})


def _rates(counts: np.ndarray, window_ms: float) -> np.ndarray:
    return np.asarray(counts, dtype=float) * (1000.0 / window_ms)


def gaussian_mle(counts: np.ndarray) -> tuple[float, float]:
    """Maximum-likelihood Gaussian fitted to spike counts over neuron index (docs/model.md §8, O1²).

    Each spike of neuron i is one observation of the value i, so the MLE is the count-weighted
    mean and (biased, 1/N) standard deviation of the index.

    Returns
    -------
    (mean, sd) : float
        NaN for both when no neuron fired.
    """
    c = np.asarray(counts, dtype=float)
    total = c.sum()
    if total <= 0:
        return float("nan"), float("nan")
    idx = np.arange(c.size)
    mean = float((c * idx).sum() / total)
    return mean, float(np.sqrt((c * (idx - mean) ** 2).sum() / total))


def f1_mf(counts: np.ndarray, assemblies: Mapping[str, slice], nearest: np.ndarray, window_ms: float,
          desired_max_hz: float, weights: Sequence[float] = (0.5, 0.5)) -> Objective:
    """f1, uniform firing in MF (docs/model.md §8).

    O1¹ = mean |fr_max − fr_desired| and O1² = mean |G_mean − MF_nearest|, the means taken over
    test inputs and assemblies (each assembly codes one variable of the input). G_mean is the
    mean of the Gaussian fitted by maximum likelihood to the assembly's spike counts over its
    neuron index; MF_nearest the index of the neuron whose centre is closest to the input. A
    silent assembly has no G_mean and scores its size (worse than any real distance).

    Parameters
    ----------
    counts : (N_test, N_MF) array
        Spike counts per test input and MF neuron.
    assemblies : mapping name → slice
        Local index range of each assembly scored, in the column order of `nearest`.
    nearest : (N_test, n_assemblies) int array
        MF_nearest per test input and assembly, as an index within the assembly.
    window_ms : float
        Length of the counting window.
    desired_max_hz : float
        fr^MF_desired.
    """
    counts = np.asarray(counts)
    rates = _rates(counts, window_ms)
    peak, dist, active = [], [], []
    for a, sl in enumerate(assemblies.values()):
        size = sl.stop - sl.start
        for n in range(counts.shape[0]):
            peak.append(rates[n, sl].max())
            mean, _ = gaussian_mle(counts[n, sl])
            dist.append(size if np.isnan(mean) else abs(mean - nearest[n, a]))
        r = rates[:, sl]
        active.extend(r[r > 0])
    peak, dist = np.asarray(peak), np.asarray(dist)
    stats = {"MF_max_hz": peak.max(), "MF_peak_mean_hz": peak.mean(),
             "MF_active_mean_hz": np.mean(active) if active else 0.0, "MF_Gmean_error": dist.mean()}
    return _weighted("O1", [np.abs(peak - desired_max_hz).mean(), dist.mean()], weights, stats)


def f2_gc(gc_counts: np.ndarray, ggc_counts: np.ndarray, window_ms: float, gc_desired_hz: float,
          ggc_desired_hz: float, phi: float, active_fraction: float = 0.33,
          weights: Sequence[float] = (0.1, 0.1, 0.2, 0.6)) -> Objective:
    """f2, sparsity and uniqueness in GC (docs/model.md §8).

    - O2¹, O2²: mean over test inputs n of |max rate − desired| for GC and GgC.
    - λ_n: GC with rate > `active_fraction` · fr^GC_desired; Λ_n = φ if λ_n = 0 else |λ_n − 1|;
      O2³ = mean |Λ_n − 1| (the paper's formula, as written: its minimum is λ_n = 2).
    - O2⁴ = 0.3·μ_max + 0.7·μ_mean: from each input with any GC spike the most active GC (lowest
      index on ties) is taken; a neuron taken k times has k − 1 repetitions; μ_max and μ_mean
      are the maximum and mean repetitions over the distinct neurons taken (0 when unique).
    """
    gc = _rates(gc_counts, window_ms)
    ggc = _rates(ggc_counts, window_ms)
    active = (gc > active_fraction * gc_desired_hz).sum(axis=1)
    lam = np.where(active == 0, phi, np.abs(active - 1))
    fired = gc.max(axis=1) > 0
    winners = Counter(np.argmax(gc[fired], axis=1).tolist())
    reps = np.array([k - 1 for k in winners.values()], dtype=float)
    mu_max, mu_mean = (reps.max(), reps.mean()) if reps.size else (0.0, 0.0)
    stats = {"GC_max_hz": gc.max(), "GC_active_mean": active.mean(), "GC_active_sd": active.std(),
             "GgC_max_hz": ggc.max(), "GC_winner_repetitions_max": mu_max}
    return _weighted("O2", [np.abs(gc.max(axis=1) - gc_desired_hz).mean(),
                            np.abs(ggc.max(axis=1) - ggc_desired_hz).mean(),
                            np.abs(lam - 1).mean(),
                            0.3 * mu_max + 0.7 * mu_mean], weights, stats)


def xnor(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """1 where `a` and `b` (booleans) agree, 0 where they differ."""
    return (np.asarray(a, bool) == np.asarray(b, bool)).astype(float)


def _group_rates(rates: np.ndarray, groups: Sequence[tuple[slice, slice]]) -> tuple[np.ndarray, np.ndarray]:
    """Mean rate of each (+, −) assembly per test input: two (N_test, n_dof) arrays."""
    plus = np.stack([rates[:, p].mean(axis=1) for p, _ in groups], axis=1)
    minus = np.stack([rates[:, m].mean(axis=1) for _, m in groups], axis=1)
    return plus, minus


def f3_pc(ss_counts: np.ndarray, cs_counts: np.ndarray, io_driven: np.ndarray,
          groups: Sequence[tuple[slice, slice]], window_ms: float, ss_desired_hz: float,
          cs_desired_hz: float, threshold_hz: float, weights: Sequence[float] = (0.2, 0.2, 0.6),
          io_counts: np.ndarray | None = None) -> Objective:
    """f3, PC simple/complex spike rates and alternating groups (docs/model.md §8).

    - O3¹ = mean_n |fr_SS(n) − fr^SS|, fr_SS(n) the mean PC rate with the IO silent.
    - O3² = mean_n |fr_CS(n) − fr^CS|, fr_CS(n) the mean rate of the PCs whose IO is driven.
    - O3³ = mean over n and DOF j of XNOR(A(PC+j), A(PC−j)) with the IO driven, where
      A(PC±j) = mean rate of the assembly > `threshold_hz`: 0 when exactly one group is active.

    Parameters
    ----------
    ss_counts, cs_counts : (N_test, N_PC) arrays
        PC spike counts in the IO-silent and the IO-driven window of each test input.
    io_driven : (N_test, N_PC) bool array
        PCs whose climbing fibre (IO neuron) received the error current in the driven window.
    groups : sequence of (slice, slice)
        (PC+j, PC−j) local index ranges per DOF j.
    io_counts : (N_test, N_IO) array, optional
        IO spikes in the driven window, for the reported IO rate only.
    """
    ss = _rates(ss_counts, window_ms)
    cs = _rates(cs_counts, window_ms)
    driven = np.asarray(io_driven, bool)
    ss_n = ss.mean(axis=1)
    cs_n = np.array([cs[n, driven[n]].mean() if driven[n].any() else 0.0 for n in range(cs.shape[0])])
    plus, minus = _group_rates(cs, groups)
    alternation = xnor(plus > threshold_hz, minus > threshold_hz)
    stats = {"PC_SS_hz": ss_n.mean(), "PC_CS_hz": cs_n.mean(), "PC_max_hz": max(ss.max(), cs.max())}
    if io_counts is not None:
        stats["IO_mean_hz"] = _rates(io_counts, window_ms).mean()
    return _weighted("O3", [np.abs(ss_n - ss_desired_hz).mean(), np.abs(cs_n - cs_desired_hz).mean(),
                            alternation.mean()], weights, stats)


def e_pred(v_tilde: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Prediction error e_pred = |arccos(ṽ·v / (‖ṽ‖‖v‖))| in radians (docs/model.md §8), per row.

    Rows where either vector is zero have no angle: NaN.
    """
    vt, vv = np.atleast_2d(v_tilde).astype(float), np.atleast_2d(v).astype(float)
    norm = np.linalg.norm(vt, axis=1) * np.linalg.norm(vv, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.clip((vt * vv).sum(axis=1) / norm, -1.0, 1.0)
    return np.where(norm > 0, np.abs(np.arccos(cos)), np.nan)


def improvement_score(per_repeat: Sequence[float], decrement: float = 0.33) -> float:
    """O4² / O4³ (docs/model.md §8): 1, less `decrement` for every repeat whose value fell from the one before.

    With 4 repeats that all improve: 1 − 3·0.33 = 0.01. Never below 0.
    """
    x = np.asarray(per_repeat, dtype=float)
    falls = int(np.sum(x[1:] < x[:-1]))
    return max(0.0, 1.0 - decrement * falls)


def f4_dcn(e_pred_per_repeat: Sequence[np.ndarray], execution_time_s: Sequence[float],
           dcn_counts: np.ndarray, pc_counts: np.ndarray, dcn_groups: Sequence[tuple[slice, slice]],
           pc_groups: Sequence[tuple[slice, slice]], window_ms: float, desired_max_hz: float,
           pc_threshold_hz: float, decrement: float = 0.33,
           weights: Sequence[float] = (0.3, 0.1, 0.1, 0.1, 0.2, 0.2), rate_unit_hz: float = 1.0) -> Objective:
    """f4, the DCN output during repeated simulated reaches (docs/model.md §8).

    - O4¹: mean e_pred over all samples of all repeats (radians). The paper folds "an inverted
      firing pattern" into O4¹ as well; that requirement is scored by O4⁵ and O4⁶ only.
    - O4², O4³: :func:`improvement_score` of the per-repeat mean e_pred and execution time Δ.
    - O4⁴ = mean over windows n of |max DCN rate − fr^DCN_desired|, in units of `rate_unit_hz`
      (1 Hz as the paper writes it, docs/model.md §8; fr^DCN_desired makes it dimensionless like the other terms).
    - O4⁵ = mean over n and DOF j of XNOR(A(DCN+j), A(DCN−j)), A = assembly mean rate above the
      mean DCN rate of that window.
    - O4⁶ = mean over n, j and sign of XNOR(A(DCN±j), A(PC∓j)), A(PC) = rate > `pc_threshold_hz`
      (as in f3): each nucleus should be inverted with respect to the Purkinje cells that inhibit
      it. PC→DCN is crossed (PC+j inhibits DCN−j, the sign chain of docs/model.md §4), so a DCN
      group is compared with the PC group of the other sign; the paper's "DCN±j against PC±j"
      presumes uncrossed wiring.

    Parameters
    ----------
    e_pred_per_repeat : sequence of arrays
        e_pred samples (radians) of each repeat of the reach; NaN samples are ignored.
    execution_time_s : sequence of float
        Execution time Δ of each repeat.
    dcn_counts, pc_counts : (N_windows, N) arrays
        DCN and PC spike counts in the same windows.
    dcn_groups, pc_groups : sequence of (slice, slice)
        (+j, −j) assemblies per DOF j, in the same DOF order.
    """
    if len(e_pred_per_repeat) != len(execution_time_s):
        raise ValueError("one execution time per repeat is needed")
    means = [float(np.nanmean(e)) for e in e_pred_per_repeat]
    all_e = np.concatenate([np.asarray(e, float).ravel() for e in e_pred_per_repeat])
    dcn = _rates(dcn_counts, window_ms)
    pc = _rates(pc_counts, window_ms)
    d_plus, d_minus = _group_rates(dcn, dcn_groups)
    p_plus, p_minus = _group_rates(pc, pc_groups)
    mean_dcn = dcn.mean(axis=1, keepdims=True)
    a_dp, a_dm = d_plus > mean_dcn, d_minus > mean_dcn
    o5 = xnor(a_dp, a_dm).mean()
    o6 = np.concatenate([xnor(a_dp, p_minus > pc_threshold_hz), xnor(a_dm, p_plus > pc_threshold_hz)], axis=1).mean()
    stats = {"DCN_max_hz": dcn.max(), "e_pred_mean_rad": float(np.nanmean(all_e)),
             "execution_time_mean_s": float(np.mean(execution_time_s))}
    return _weighted("O4", [np.nanmean(all_e), improvement_score(means, decrement),
                            improvement_score(execution_time_s, decrement),
                            np.abs(dcn.max(axis=1) - desired_max_hz).mean() / rate_unit_hz, o5, o6], weights, stats)
