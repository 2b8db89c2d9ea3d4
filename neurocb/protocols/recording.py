"""Monitors that stream a network's activity into a run's MCAP log.

The network hands monitors chunks of spikes (`record_chunk`); this one gathers them into batches
of `batch_ms` (1 s; a batch also ends where a reach ends, at :meth:`McapRecorder.align`) and
writes, per population and batch, one `/snn/<pop>/spikes` message (every spike, exact) and one
`/snn/<pop>/rate` message (the population's and each assembly's mean rate in `window_ms` windows,
with the windows' start times and lengths, and each neuron's rate over the batch), both logged at
the batch's start. Before a population's first batch its channels are registered with what they
describe (`McapLogger.population`: size, assemblies, step, window, units), so a reader needs
nothing but the log.

Why batches: one message per population per 10 ms window meant ~46 JSON messages per 33 ms
control cycle, each rate message carrying every neuron's rate (1,500 floats for GC): about a
tenth of the pipeline's time, for data the spikes already hold exactly.  In Foxglove, plot a
rate series with the Plot panel's "Message path" x-axis: x ``/snn/DCN/rate.t[:]``, y
``/snn/DCN/rate.mean_hz[:]`` (or ``.assemblies[:]{name=="x+"}.mean_hz[:]``); ``rate_hz`` in the
"Array index" mode shows the latest batch's rate per neuron.
"""

from __future__ import annotations

import numpy as np

from ..snn import Network

STEP_S = 1e-3


class McapRecorder:
    """Spikes and windowed rates of the chosen populations, written to an MCAP logger in batches.

    `logger` needs `population(pop, n, dt_s=..., window_s=..., assemblies=..., first_neuron=...)`,
    `spikes(pop, t0_s, dt_s, neuron, step, step0=...)` and
    `rate_series(pop, t0_s, window_s, t_s, mean_hz, t_end_s=..., assemblies=..., rate_hz=...)`
    (`neurocb.runs.McapLogger`). Log time is network time shifted by a whole number of steps,
    which a protocol moves so that spikes line up with the poses of the reach in progress (`align`).

    Parameters
    ----------
    net
        The network, or anything with its `pops` and its present step `t` (all the recorder reads
        of it: e.g. a stand-in fed a worker's recorded chunks).
    window_ms
        Rate window; `batch_ms` must be a whole number of windows.
    batch_ms
        Longest span of one message.
    """

    def __init__(self, net: Network, logger, populations: list[str] | None = None, window_ms: int = 10,
                 batch_ms: int = 1000):
        if window_ms < 1 or batch_ms < window_ms or batch_ms % window_ms:
            raise ValueError(f"batch_ms ({batch_ms}) must be a whole number of window_ms ({window_ms}) >= 1")
        self.net, self.logger, self.window, self.batch = net, logger, window_ms, batch_ms
        self.populations = list(net.pops) if populations is None else list(populations)
        self._pending_steps: list[np.ndarray] = []
        self._pending_neurons: list[np.ndarray] = []
        self._batch_start: int | None = None
        self._end = 0
        self.offset = 0
        self._described: set[str] = set()

    def align(self, clock_s: float) -> None:
        """From now on, the network's present step is logged at `clock_s` (e.g. a reach's start),
        rounded to the step.  Ends the batch in progress."""
        self.close()
        self._batch_start = None
        self.offset = int(round(clock_s / STEP_S)) - self.net.t

    def record_chunk(self, t0: int, n: int, steps: np.ndarray, neurons: np.ndarray) -> None:
        if self._batch_start is None:
            self._batch_start = t0
        self._pending_steps.append(steps.copy())
        self._pending_neurons.append(neurons.copy())
        self._end = t0 + n
        while self._end - self._batch_start >= self.batch:
            self._write(self._batch_start + self.batch)

    def close(self) -> None:
        """Write the last, possibly partial, batch."""
        if self._batch_start is not None and self._end > self._batch_start:
            self._write(self._end)

    def _write(self, until: int) -> None:
        steps, neurons = np.concatenate(self._pending_steps), np.concatenate(self._pending_neurons)
        cut = np.searchsorted(steps, until)
        done_s, done_n = steps[:cut], neurons[:cut]
        self._pending_steps, self._pending_neurons = [steps[cut:]], [neurons[cut:]]
        b0 = self._batch_start
        starts = np.arange(b0, until, self.window)
        per_s = 1000.0 / np.minimum(self.window, until - starts)
        t0_s = (b0 + self.offset) * STEP_S
        for name in self.populations:
            pop = self.net.pops[name]
            if name not in self._described:
                self.logger.population(name, pop.N, dt_s=STEP_S, window_s=self.window * STEP_S, first_neuron=pop.start,
                                       assemblies={a: (sl.start - pop.start, sl.stop - pop.start)
                                                   for a, sl in pop.assemblies.items()})
                self._described.add(name)
            keep = (done_n >= pop.start) & (done_n < pop.start + pop.N)
            local, at = done_n[keep] - pop.start, done_s[keep] - b0
            self.logger.spikes(name, t0_s, STEP_S, local, at, step0=int(b0 + self.offset))
            window = at // self.window
            counts = np.bincount(window, minlength=starts.size)
            assemblies = {}
            for aname, sl in pop.assemblies.items():
                inside = (local >= sl.start - pop.start) & (local < sl.stop - pop.start)
                size = sl.stop - sl.start
                assemblies[aname] = np.bincount(window[inside], minlength=starts.size) * per_s / size
            self.logger.rate_series(name, t0_s, self.window * STEP_S, (starts + self.offset) * STEP_S,
                                    counts * per_s / pop.N, t_end_s=(until + self.offset) * STEP_S,
                                    assemblies=assemblies,
                                    rate_hz=np.bincount(local, minlength=pop.N) * (1000.0 / (until - b0)))
        self._batch_start = until
