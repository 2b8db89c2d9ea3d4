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


PER_WINDOW = ("neurons", "groups", None)


class RateMonitor:
    """Spike counts per neuron over the whole run (`total`, the partial last window included),
    and per window of `window_ms` steps.

    `per_window` says what each completed window keeps:

    - ``"neurons"`` (default): every neuron's count (`windows`, `window_rates_hz`): N values
      per window, so memory grows with N × windows (132 MB for the cerebellum × 10 over 10 s);
    - ``"groups"``: the summed count of each population and each assembly (`group_rates_hz`):
      a few dozen values per window whatever N;
    - ``None``: nothing per window; totals only (`mean_rate_hz`, `neuron_rates_hz`, `summary`).

    `group_rates_hz` works under ``"neurons"`` too, computed from the per-neuron windows.
    """

    def __init__(self, net: Network, window_ms: int = 10, per_window: str | None = "neurons"):
        if per_window not in PER_WINDOW:
            raise ValueError(f"unknown per_window {per_window!r}; expected one of {PER_WINDOW}")
        self.net, self.window, self.per_window = net, window_ms, per_window
        self.total = np.zeros(net.N, dtype=np.int64)
        self.steps = 0
        self._in_window = 0
        self.windows: list[np.ndarray] = []
        """Per completed window, every neuron's count (``per_window="neurons"`` only)."""
        self.groups: dict[str, slice] = {}
        """Group name (a population, or ``pop.assembly``) → its index range among `group_windows`."""
        for name, p in net.pops.items():
            self.groups[name] = slice(p.start, p.start + p.N)
            for a, sl in p.assemblies.items():
                self.groups[f"{name}.{a}"] = sl
        bounds = [p.start for p in net.pops.values()]
        self._pop_of = np.repeat(np.arange(len(bounds)), np.diff(bounds + [net.N]))
        self._asm_of = np.full(net.N, -1, dtype=np.int64)
        asm_names = [g for g in self.groups if "." in g]
        for k, g in enumerate(asm_names):
            self._asm_of[self.groups[g]] = k
        self._group_index = {g: k for k, g in enumerate(net.pops)}
        self._group_index.update({g: len(net.pops) + k for k, g in enumerate(asm_names)})
        self._n_groups = len(self._group_index)
        width = net.N if per_window == "neurons" else self._n_groups if per_window == "groups" else 0
        self._current = np.zeros(width, dtype=np.int64)
        self.group_windows: list[np.ndarray] = []
        """Per completed window, each group's summed count (``per_window="groups"`` only)."""

    def _labels(self, neurons: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each spike's population group; which spikes have an assembly, and its group."""
        asm = self._asm_of[neurons]
        has = asm >= 0
        return self._pop_of[neurons], has, asm[has] + len(self.net.pops)

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        self.total += np.bincount(neurons, minlength=self.net.N)
        if self.per_window is not None:
            first = t0 - self._in_window
            n_slots = (self._in_window + n + self.window - 1) // self.window
            complete = (self._in_window + n) // self.window
            slot = (steps - first) // self.window
            if self.per_window == "neurons":
                width = self.net.N
                counts = np.bincount(slot * width + neurons, minlength=n_slots * width)
            else:
                width = self._n_groups
                pop, has, asm = self._labels(neurons)
                counts = np.bincount(slot * width + pop, minlength=n_slots * width)
                counts += np.bincount(slot[has] * width + asm, minlength=n_slots * width)
            counts = counts.reshape(n_slots, width)
            counts[0] += self._current
            if complete:
                (self.windows if self.per_window == "neurons" else self.group_windows).extend(counts[:complete])
            if complete < n_slots:
                self._current = counts[complete].copy()
            else:
                self._current = np.zeros(width, dtype=np.int64)
        self._in_window = (self._in_window + n) % self.window
        self.steps += n

    def mean_rate_hz(self, pop: str) -> float:
        """Mean firing rate of a population over everything recorded (Hz)."""
        if not self.steps:
            return 0.0
        return float(self.total[self.net.pops[pop].slice].mean() * 1000.0 / self.steps)

    def neuron_rates_hz(self, pop: str) -> np.ndarray:
        """Each neuron's mean rate over everything recorded (Hz)."""
        return self.total[self.net.pops[pop].slice] * (1000.0 / max(self.steps, 1))

    def window_rates_hz(self, pop: str) -> np.ndarray:
        """(n_windows, N) rates of a population in each completed window (Hz); needs
        ``per_window="neurons"``."""
        if self.per_window != "neurons":
            raise ValueError(f"per-neuron window rates need per_window='neurons' (this monitor keeps {self.per_window!r})")
        if not self.windows:
            return np.zeros((0, self.net.pops[pop].N))
        return np.stack(self.windows)[:, self.net.pops[pop].slice] * (1000.0 / self.window)

    def group_rates_hz(self, group: str) -> np.ndarray:
        """(n_windows,) mean rate per neuron of a population (``"GC"``) or an assembly
        (``"PC.x+"``) in each completed window (Hz)."""
        if group not in self.groups:
            raise KeyError(f"unknown group {group!r}; expected one of {', '.join(self.groups)}")
        sl = self.groups[group]
        size = sl.stop - sl.start
        if self.per_window == "neurons":
            sums = np.array([w[sl].sum() for w in self.windows], dtype=np.int64)
        elif self.per_window == "groups":
            k = self._group_index[group]
            sums = np.array([w[k] for w in self.group_windows], dtype=np.int64)
        else:
            raise ValueError("window rates need per_window='neurons' or 'groups' (this monitor keeps None)")
        return sums * (1000.0 / (self.window * size))

    def summary(self) -> dict[str, dict[str, float]]:
        """Per population: mean rate, max neuron rate, fraction of neurons that fired (Hz)."""
        out = {}
        for name in self.net.pops:
            out[name] = rate_statistics(self.neuron_rates_hz(name))
        return out


def rate_statistics(neuron_rates_hz: np.ndarray) -> dict[str, float]:
    """A population's rate figures from its neurons' rates over one span (Hz): the mean, the busiest
    neuron's and the share of neurons that fired (docs/model.md §10). Every rate a run reports (its
    metrics.json, `neurocb plot`, `neurocb report`) is this of spike counts over the network time
    the population ran, so they agree wherever they cover the same time."""
    r = np.asarray(neuron_rates_hz, dtype=np.float64)
    return {"mean_hz": float(r.mean()), "max_hz": float(r.max()), "active_frac": float((r > 0).mean())}


class SpikeCounter:
    """Spike counts per neuron since the last `reset`: the cheapest way to read rates over a
    control window (decoding, docs/model.md §5)."""

    def __init__(self, net: Network):
        self.net = net
        self.counts = np.zeros(net.N, dtype=np.int64)
        self.steps = 0

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        if neurons.size:
            np.add.at(self.counts, neurons, 1)
        self.steps += n

    def rates_hz(self, pop: str) -> np.ndarray:
        """Each neuron's rate over the counted steps (Hz)."""
        return self.counts[self.net.pops[pop].slice] * (1000.0 / max(self.steps, 1))

    def reset(self) -> None:
        self.counts[:] = 0
        self.steps = 0
