"""Independent reference code for the neurocb.snn tests.

Nothing here imports neurocb.snn: each function re-implements, from docs/model.md §2–§5 directly and as
plainly as possible (scalar Python loops, explicit pair sums), what the simulator should do.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from neurocb.config.schema import NetworkConfig

V_PEAK = 30.0

# Izhikevich (2003) Fig. 2 parameter sets (a, b, c, d) and the cerebellar table of docs/model.md §2.
PATTERNS = {
    "RS": (0.02, 0.2, -65.0, 8.0),
    "IB": (0.02, 0.2, -55.0, 4.0),
    "CH": (0.02, 0.2, -50.0, 2.0),
    "FS": (0.1, 0.2, -65.0, 2.0),
    "LTS": (0.02, 0.25, -65.0, 2.0),
}
CEREBELLUM = {
    "MF": (0.2, 0.17, -59.0, 14.0),
    "GC": (0.22, 0.25, -55.0, 7.0),
    "GgC": (0.16, 1.15, -66.0, 16.0),
    "PC": (1.74, 1.24, -59.0, 6.0),
    "BC": (0.95, 0.4, -68.0, 16.0),
    "IO": (0.02, 0.25, -65.0, 6.0),
    "DCN": (0.45, 0.08, -56.0, 17.0),
}
RS = PATTERNS["RS"]


def nemo_scalar(a, b, c, d, currents, v0=-65.0, du0=0.0, margins=None):
    """docs/model.md §2 NeMo scheme, one neuron: per 1 ms step, 4 Euler sub-steps of 0.25 ms with I held;
    each sub-step updates v, then u from the new v, and integration stops once v ≥ 30; a spike
    (v ≥ 30 after the step) resets v ← c, u ← u + d. Returns the spike steps."""
    v, u = float(v0), b * float(v0) + du0
    spikes = []
    for t, I in enumerate(currents):
        I = float(I)
        m = math.inf
        for _ in range(4):
            m = min(m, abs(v - V_PEAK))
            if v < V_PEAK:
                v = v + 0.25 * (0.04 * v * v + 5.0 * v + 140.0 - u + I)
                u = u + 0.25 * (a * (b * v - u))
        if margins is not None:
            margins.append(min(m, abs(v - V_PEAK)))
        if v >= V_PEAK:
            spikes.append(t)
            v, u = c, u + d
    return np.array(spikes, dtype=np.int64)


def iz2003_scalar(a, b, c, d, currents, v0=-65.0, du0=0.0, margins=None):
    """docs/model.md §2 Izhikevich (2003) scheme, one neuron: v in two 0.5 ms half steps, then u in one
    1 ms step from the new v; spike detected after the update (v ≥ 30 ⇒ v ← c, u ← u + d)."""
    v, u = float(v0), b * float(v0) + du0
    spikes = []
    for t, I in enumerate(currents):
        I = float(I)
        v = v + 0.5 * (0.04 * v * v + 5.0 * v + 140.0 - u + I)
        v = v + 0.5 * (0.04 * v * v + 5.0 * v + 140.0 - u + I)
        u = u + a * (b * v - u)
        if not (math.isfinite(v) and math.isfinite(u)):
            raise FloatingPointError(f"non-finite at step {t}")
        if margins is not None:
            margins.append(abs(v - V_PEAK))
        if v >= V_PEAK:
            spikes.append(t)
            v, u = c, u + d
    return np.array(spikes, dtype=np.int64)


SCALAR = {"nemo": nemo_scalar, "izhikevich2003": iz2003_scalar}


def shadow_horizon(scheme, params, currents, eps=1e-13, margin=1e-9):
    """Reference spike steps and the step up to which any algebraically equivalent
    implementation must reproduce them exactly: the first step at which (i) a threshold
    decision is within `margin` of v = 30, or (ii) the spike train changes when the current is
    perturbed by ±eps every step (≈ rounding noise; the regime is chaotic at floating-point level,
    e.g. GgC). len(currents) if neither happens."""
    margins: list[float] = []
    ref = scheme(*params, currents, margins=margins)
    T = len(currents)
    close = np.flatnonzero(np.asarray(margins) < margin)
    horizon = int(close[0]) if close.size else T
    currents = np.asarray(currents, dtype=float)
    wiggle = np.where(np.arange(T) % 2, eps, -eps)
    for alt_I in (currents + eps, currents - eps, currents + wiggle, currents - wiggle):
        alt = scheme(*params, alt_I)
        n = min(ref.size, alt.size)
        k = np.flatnonzero(ref[:n] != alt[:n])
        if k.size:
            horizon = min(horizon, int(min(ref[k[0]], alt[k[0]])))
        elif ref.size != alt.size:
            horizon = min(horizon, int(np.concatenate((ref[n:], alt[n:])).min()))
    return ref, horizon


def ode_spike_times(a, b, c, d, I, T_ms, v0=-65.0):
    """Spike times (ms) of the Izhikevich ODEs under constant I, by LSODA (rtol = atol = 1e-10)
    with a terminal event at v = 30 and a manual reset v ← c, u ← u + d."""

    def f(_t, y):
        return [0.04 * y[0] ** 2 + 5.0 * y[0] + 140.0 - y[1] + I, a * (b * y[0] - y[1])]

    def peak(_t, y):
        return y[0] - V_PEAK

    peak.terminal, peak.direction = True, 1
    t, y, out = 0.0, [float(v0), b * float(v0)], []
    while t < T_ms:
        sol = solve_ivp(f, (t, T_ms), y, method="LSODA", rtol=1e-10, atol=1e-10, events=peak)
        if not sol.t_events[0].size:
            break
        t = float(sol.t_events[0][0])
        out.append(t)
        y = [c, float(sol.y_events[0][0][1]) + d]
    return np.array(out)


# -- STDP rules (docs/model.md §4 corrected; Δt = t_post − t_arrival, t_arrival = t_fire + delay) --------

def antisym(dt, S_a, S_b, tau_a, tau_b):
    return S_b * math.exp(-dt / tau_b) if dt >= 0 else -S_a * math.exp(-abs(dt) / tau_a)


def mexican_hat(dt, S, tau1, tau2):
    return S * (1.0 - (dt / tau1) ** 2) * math.exp(-abs(dt) / tau2)


def pair_sum(kernel, pre_fire, post_fire, delay, nearest=False, until=None):
    """Σ kernel(Δt) over spike pairs of one synapse (all pairs, or nearest neighbours: each
    post spike with the last arrival at or before it, each arrival with the last post spike
    strictly before it). `until`: only pairs whose later event is at step ≤ until."""
    arrivals = sorted(t + delay for t in pre_fire)
    posts = sorted(post_fire)
    total = 0.0
    if not nearest:
        for ta in arrivals:
            for tp in posts:
                if until is None or max(ta, tp) <= until:
                    total += kernel(tp - ta)
        return total
    for tp in posts:
        before = [ta for ta in arrivals if ta <= tp]
        if before and (until is None or tp <= until):
            total += kernel(tp - before[-1])
    for ta in arrivals:
        before = [tp for tp in posts if tp < ta]
        if before and (until is None or ta <= until):
            total += kernel(before[-1] - ta)
    return total


# -- population coding (docs/model.md §5) ------------------------------------------------------------

def gaussian_currents(psi, centres, sigmas, i_max):
    return np.array([i_max * math.exp(-((psi - c) ** 2) / (2.0 * s * s)) for c, s in zip(centres, sigmas)])


def spacing(centres):
    gaps = [centres[i + 1] - centres[i] for i in range(len(centres) - 1)]
    return np.array(gaps + [gaps[-1]])


def soa_constant_sample(xi, n, lo, hi, iterations, rho0, theta0):
    """docs/model.md §5 SOA when every sample equals ξ (so the random sample order cannot matter)."""
    theta = [lo + (hi - lo) * i / (n - 1) for i in range(n)]
    for k in range(iterations):
        rho = rho0 * math.exp(-k / iterations)
        width = theta0 * math.exp(-k / iterations)
        beta = min(range(n), key=lambda i: (theta[i] - xi) ** 2)
        theta = [th + rho * math.exp(-((i - beta) ** 2) / (2 * width**2)) * (xi - th) for i, th in enumerate(theta)]
    return np.array(sorted(theta))


# -- spec builders ----------------------------------------------------------------------------

def pop(params, N=1, **extra):
    a, b, c, d = params
    return {"a": a, "b": b, "c": c, "d": d, "N": N, **extra}


def spec(populations, projections=None, plasticity=None, inputs=None, numerics="nemo", seed=0):
    return NetworkConfig.model_validate({
        "seed": seed, "numerics": numerics, "populations": populations,
        "projections": projections or {}, "plasticity": plasticity or {}, "inputs": inputs or {},
    })


def isis(spikes):
    return np.diff(np.asarray(spikes))
