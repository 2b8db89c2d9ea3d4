"""Population coding of docs/model.md §5: Gaussian encoding, centre-of-mass decoding, and the SOA.

A variable ψ is carried by an assembly whose neuron i prefers ψ_c,i with tuning width σ_i.
"""

from __future__ import annotations

import numpy as np


def encode(psi: float | np.ndarray, centres: np.ndarray, sigma: float | np.ndarray, i_max: float) -> np.ndarray:
    """Input currents I_i = i_max·exp(−(ψ − ψ_c,i)² / (2σ_i²)) (docs/model.md §5).

    `psi` may be an array of T values, giving a (T, n) array of currents.
    """
    psi = np.asarray(psi, dtype=float)[..., None]
    return i_max * np.exp(-((psi - centres) ** 2) / (2.0 * np.asarray(sigma) ** 2))


def decode(rates: np.ndarray, centres: np.ndarray, default: float = np.nan) -> np.ndarray | float:
    """Centre of mass ψ_est = Σ ψ_i·Θ_i / Σ Θ_i over the last axis (docs/model.md §5).

    Returns `default` where the assembly is silent (Σ Θ = 0) rather than dividing by zero.
    """
    rates = np.asarray(rates, dtype=float)
    total = rates.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        est = (rates * centres).sum(axis=-1) / total
    out = np.where(total > 0, est, default)
    return float(out) if out.ndim == 0 else out


def rates_hz(spike_counts: np.ndarray, window_ms: float) -> np.ndarray:
    """Firing rates (Hz) from spike counts over a window of `window_ms` milliseconds."""
    return np.asarray(spike_counts, dtype=float) * (1000.0 / window_ms)


def even_centres(lo: float, hi: float, n: int) -> np.ndarray:
    """n centres equally spaced over [lo, hi], the SOA's starting point."""
    return np.linspace(lo, hi, n)


def spacing_sigma(centres: np.ndarray) -> np.ndarray:
    """Per-neuron width σ_i = θ_{i+1} − θ_i, the last copying the one before (docs/model.md §5).

    Centres closer than 1e-9 of the range get that floor, so no width is zero.
    """
    centres = np.asarray(centres, dtype=float)
    if centres.size < 2:
        raise ValueError("an assembly needs at least two neurons to define tuning widths")
    gaps = np.diff(centres)
    sigma = np.append(gaps, gaps[-1])
    floor = 1e-9 * max(abs(centres[-1] - centres[0]), 1.0)
    return np.maximum(sigma, floor)


def soa(samples: np.ndarray, n: int, rng: np.random.Generator, *, iterations: int = 2000,
        rho0: float = 0.5, theta0: float | None = None, lo: float | None = None,
        hi: float | None = None) -> np.ndarray:
    """Self-organising 1-D map of centres on babbling data (docs/model.md §5).

    Centres start equally spaced over [lo, hi] (default: the data's range); at iteration k a random
    sample ξ picks the best unit β = argmin (θ_κ − ξ)², and every unit moves by
    ρ(k)·ν_iβ(k)·(ξ − θ_i) with ν_iβ = exp(−(i − β)²/(2ϑ(k)²)), ρ(k) = ρ0·e^(−k/K),
    ϑ(k) = ϑ0·e^(−k/K), K = `iterations`. ϑ0 defaults to n/2. The map's order is preserved, so
    the result is returned sorted (ties from numerical noise only).
    """
    samples = np.asarray(samples, dtype=float).ravel()
    if samples.size == 0:
        raise ValueError("SOA needs at least one sample")
    lo = samples.min() if lo is None else lo
    hi = samples.max() if hi is None else hi
    theta = even_centres(lo, hi, n)
    theta0 = n / 2.0 if theta0 is None else theta0
    units = np.arange(n)
    picks = rng.integers(0, samples.size, size=iterations)
    for k in range(iterations):
        xi = samples[picks[k]]
        decay = np.exp(-k / iterations)
        best = np.argmin((theta - xi) ** 2)
        width = theta0 * decay
        theta += rho0 * decay * np.exp(-((units - best) ** 2) / (2.0 * width**2)) * (xi - theta)
    return np.sort(theta)
