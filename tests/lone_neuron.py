"""One Izhikevich neuron integrated as a plain loop, the reference the engine's vectorised steps and
the scripts built on them are held to (docs/model.md §2)."""

from __future__ import annotations

import numpy as np


def euler_spikes(p: dict, current, v0: float = -65.0) -> np.ndarray:
    """Spike steps of one Izhikevich neuron from v = v0, u = b·v, with input current[t] (mV/ms)
    at step t: per 1 ms step four 0.25 ms Euler sub-steps of v then u (u from the new v), a
    sub-step skipped once v ≥ 30, then the reset v ← c, u ← u + d if v ≥ 30."""
    a, b, c, d = p["a"], p["b"], p["c"], p["d"]
    v = float(v0)
    u = b * v
    out = []
    for t, i in enumerate(current):
        for _ in range(4):
            if v < 30.0:
                v = v + 0.25 * (0.04 * v * v + 5.0 * v + 140.0 - u + i)
                u = u + 0.25 * a * (b * v - u)
        if v >= 30.0:
            v, u = c, u + d
            out.append(t)
    return np.asarray(out, dtype=int)
