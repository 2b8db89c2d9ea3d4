"""Monitors that stream a network's activity into a run's MCAP log.

The network hands monitors chunks of spikes (`record_chunk`); this one cuts them into windows
of `window_ms` and writes, per population and window, one `/snn/<pop>/spikes` message
(DESIGN.md: one message per population per 10 ms) and one `/snn/<pop>/rate` message.
"""

from __future__ import annotations

import numpy as np

from ..snn import Network

STEP_S = 1e-3


class McapRecorder:
    """Spikes and windowed rates of the chosen populations, written to an MCAP logger.

    `logger` needs `spikes(pop, t0_s, dt_s, neuron, step, step0=...)` and `rates(pop, t_s, rates_hz)`
    (`neurocb.runs.McapLogger`). Log time is network time shifted by a whole number of steps,
    which a protocol moves so that spikes line up with the poses of the reach in progress (`align`).
    """

    def __init__(self, net: Network, logger, populations: list[str] | None = None, window_ms: int = 10):
        self.net, self.logger, self.window = net, logger, window_ms
        self.populations = list(net.pops) if populations is None else list(populations)
        self._pending_steps: list[np.ndarray] = []
        self._pending_neurons: list[np.ndarray] = []
        self._window_start: int | None = None
        self._end = 0
        self.offset = 0

    def align(self, clock_s: float) -> None:
        """From now on, the network's present step is logged at `clock_s` (e.g. a reach's start),
        rounded to the step."""
        self.close()
        self._window_start = None
        self.offset = int(round(clock_s / STEP_S)) - self.net.t

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        if self._window_start is None:
            self._window_start = t0
        self._pending_steps.append(steps.copy())
        self._pending_neurons.append(neurons.copy())
        end = self._end = t0 + n
        whole = (end - self._window_start) // self.window
        if whole:
            self._write(self._window_start + whole * self.window)

    def close(self) -> None:
        """Write the last, possibly partial, window."""
        if self._window_start is not None and self._end > self._window_start:
            self._write(self._end)

    def _write(self, until: int) -> None:
        steps, neurons = np.concatenate(self._pending_steps), np.concatenate(self._pending_neurons)
        cut = np.searchsorted(steps, until)
        done_s, done_n = steps[:cut], neurons[:cut]
        self._pending_steps, self._pending_neurons = [steps[cut:]], [neurons[cut:]]
        starts = np.arange(self._window_start, until, self.window)
        bounds = np.searchsorted(done_s, np.append(starts, until))
        for name in self.populations:
            pop = self.net.pops[name]
            for k, w0 in enumerate(starts):
                s, e = bounds[k], bounds[k + 1]
                ws, wn = done_s[s:e], done_n[s:e]
                keep = (wn >= pop.start) & (wn < pop.start + pop.N)
                local = wn[keep] - pop.start
                self.logger.spikes(name, (w0 + self.offset) * STEP_S, STEP_S, local, ws[keep] - w0,
                                   step0=int(w0 + self.offset))
                length = min(self.window, until - w0)
                rates = np.bincount(local, minlength=pop.N) * (1000.0 / length)
                self.logger.rates(name, (w0 + self.offset) * STEP_S, rates)
        self._window_start = until
