"""Spike and rate monitors: `Network.run` hands them the spikes of each chunk of steps.

`record_chunk(t0, n, steps, neurons)` receives the spikes of steps t0 … t0+n−1 as two equal-length
arrays (step, global neuron index) in time order; the arrays may be reused by the caller, so a
monitor copies what it keeps. Neither monitor copies per-neuron state every step.
"""

from __future__ import annotations

import numpy as np

from .network import Network


class SpikeMonitor:
    """Every spike of the chosen populations, as (step, local neuron) per population."""

    def __init__(self, net: Network, populations: list[str] | None = None):
        self.net = net
        self.populations = list(net.pops) if populations is None else list(populations)
        keep = np.zeros(net.N, dtype=bool)
        for name in self.populations:
            keep[net.pops[name].slice] = True
        self._keep = keep
        self._steps: list[np.ndarray] = []
        self._fired: list[np.ndarray] = []

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        sel = self._keep[neurons]
        if sel.any():
            self._steps.append(steps[sel])
            self._fired.append(neurons[sel])

    def spikes(self, pop: str) -> tuple[np.ndarray, np.ndarray]:
        """(steps, local neuron indices) of population `pop`, in time order."""
        if pop not in self.populations:
            raise KeyError(f"population {pop!r} is not monitored (monitored: {', '.join(self.populations)})")
        if not self._fired:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        p = self.net.pops[pop]
        steps, fired = np.concatenate(self._steps), np.concatenate(self._fired)
        keep = (fired >= p.start) & (fired < p.start + p.N)
        return steps[keep], fired[keep] - p.start

    def clear(self) -> None:
        self._steps.clear()
        self._fired.clear()


class RateMonitor:
    """Spike counts per neuron in consecutive windows of `window_ms` steps, and totals."""

    def __init__(self, net: Network, window_ms: int = 10):
        self.net, self.window = net, window_ms
        self.total = np.zeros(net.N, dtype=np.int64)
        self.steps = 0
        self._current = np.zeros(net.N, dtype=np.int64)
        self._in_window = 0
        self.windows: list[np.ndarray] = []

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        N, first = self.net.N, t0 - self._in_window
        slot = (steps - first) // self.window
        n_slots = (self._in_window + n + self.window - 1) // self.window
        counts = np.bincount(slot * N + neurons, minlength=n_slots * N).reshape(n_slots, N)
        counts[0] += self._current
        complete = (self._in_window + n) // self.window
        if complete:
            self.windows.extend(counts[:complete])
            self.total += counts[:complete].sum(axis=0)
        self._current = counts[complete].copy() if complete < n_slots else np.zeros(N, dtype=np.int64)
        self._in_window = (self._in_window + n) % self.window
        self.steps += n

    def _totals(self) -> np.ndarray:
        return self.total + self._current

    def mean_rate_hz(self, pop: str) -> float:
        """Mean firing rate of a population over everything recorded (Hz)."""
        if not self.steps:
            return 0.0
        return float(self._totals()[self.net.pops[pop].slice].mean() * 1000.0 / self.steps)

    def neuron_rates_hz(self, pop: str) -> np.ndarray:
        """Each neuron's mean rate over everything recorded (Hz)."""
        return self._totals()[self.net.pops[pop].slice] * (1000.0 / max(self.steps, 1))

    def window_rates_hz(self, pop: str) -> np.ndarray:
        """(n_windows, N) rates of a population in each completed window (Hz)."""
        if not self.windows:
            return np.zeros((0, self.net.pops[pop].N))
        return np.stack(self.windows)[:, self.net.pops[pop].slice] * (1000.0 / self.window)

    def summary(self) -> dict[str, dict[str, float]]:
        """Per population: mean rate, max neuron rate, fraction of neurons that fired (Hz)."""
        out = {}
        for name in self.net.pops:
            r = self.neuron_rates_hz(name)
            out[name] = {"mean_hz": float(r.mean()), "max_hz": float(r.max()), "active_frac": float((r > 0).mean())}
        return out


class SpikeCounter:
    """Spike counts per neuron since the last `reset`: the cheapest way to read rates over a
    control window (decoding, SPEC §5)."""

    def __init__(self, net: Network):
        self.net = net
        self.counts = np.zeros(net.N, dtype=np.int64)
        self.steps = 0

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        self.counts += np.bincount(neurons, minlength=self.net.N)
        self.steps += n

    def rates_hz(self, pop: str) -> np.ndarray:
        """Each neuron's rate over the counted steps (Hz)."""
        return self.counts[self.net.pops[pop].slice] * (1000.0 / max(self.steps, 1))

    def reset(self) -> None:
        self.counts[:] = 0
        self.steps = 0
