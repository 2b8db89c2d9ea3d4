"""One computation of a run's firing rates, over stated windows (docs/model.md §10).

A population's rates over a run are :func:`neurocb.snn.rate_statistics` of its neurons' spike
counts over the *network time* it ran: the spans its recorder wrote (each ``/snn/<pop>/rate``
batch covers ``[t0, t_end)`` of log time, and a batch ends where a reach ends), not the run's
wall of log time, which also holds the gaps between reaches and the conditions run without a
network. The protocols tally the same counts over the same steps for metrics.json
(``models.cerebellum.Activity``), so `neurocb plot`, `neurocb report` and metrics.json agree on
every rate (tests/analysis/test_rates.py checks it on a real run).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..runs import merged_spans, read_rates
from ..snn import rate_statistics

_EDGE_S = 1e-9
"""Spike times are whole steps computed in floating point: a spike at a span's edge belongs to the
span it starts."""


def recorded_spans(log: str | Path, pop: str) -> np.ndarray:
    """The ``(K, 2)`` spans ``[start, end)`` of log time (s) in which ``pop`` ran and was recorded:
    its rate batches, joined where one ends as the next begins (one span per reach)."""
    return merged_spans(read_rates(log, pop)["batches"])


def clip_spans(spans: np.ndarray, t0: float | None, t1: float | None) -> np.ndarray:
    """``spans`` cut to ``[t0, t1)`` (None: unbounded), empty ones dropped."""
    spans = np.asarray(spans, dtype=np.float64).reshape(-1, 2).copy()
    if t0 is not None:
        spans[:, 0] = np.maximum(spans[:, 0], t0)
    if t1 is not None:
        spans[:, 1] = np.minimum(spans[:, 1], t1)
    return spans[spans[:, 1] > spans[:, 0]]


def inside(times_s: np.ndarray, spans: np.ndarray) -> np.ndarray:
    """Which of the sorted-or-not ``times_s`` lie in one of ``spans``."""
    t = np.asarray(times_s, dtype=np.float64)
    keep = np.zeros(t.shape, dtype=bool)
    for start, end in np.asarray(spans).reshape(-1, 2):
        keep |= (t >= start - _EDGE_S) & (t < end - _EDGE_S)
    return keep


def rates_over(spikes: Mapping[str, tuple[np.ndarray, np.ndarray]], sizes: Mapping[str, int],
               spans: np.ndarray) -> dict[str, dict[str, float]]:
    """Per population: :func:`~neurocb.snn.rate_statistics` of each neuron's spikes in ``spans``
    divided by their total length."""
    seconds = float(np.sum(np.diff(np.asarray(spans).reshape(-1, 2), axis=1)))
    out = {}
    for pop, (t, ids) in spikes.items():
        n = int(sizes.get(pop, int(np.max(ids)) + 1 if len(ids) else 1))
        counts = np.bincount(np.asarray(ids, dtype=np.int64)[inside(t, spans)], minlength=n)[:n]
        out[pop] = rate_statistics(counts / seconds if seconds > 0 else np.zeros(n))
    return out



def stated_window(over: Mapping[str, Any] | None, during: str, *, newline: bool = False) -> str:
    """How a rate table or figure says what its rates are over: metrics.json's ``rates_over``
    entry (what, and how many seconds of network time), or `during` for a run from before it
    stated one; `newline` breaks the words for a figure's title."""
    if not over:
        return f"during {during}"
    seconds = f"{over['network_time_s']:.1f} s of network time"
    return f"over {over['what']},\n{seconds}" if newline else f"over {over['what']} ({seconds})"

@dataclass(frozen=True)
class RunRates:
    """A run's rates and the windows they are over.

    Attributes
    ----------
    rates
        ``{pop: {"mean_hz", "max_hz", "active_frac"}}``.
    spans
        ``(K, 2)`` log-time spans (s) they are over.
    what
        What the spans are, e.g. "every DM+CB test reach".
    """

    rates: dict[str, dict[str, float]]
    spans: np.ndarray
    what: str

    @property
    def seconds(self) -> float:
        return float(np.sum(np.diff(self.spans, axis=1))) if self.spans.size else 0.0

    def stated(self) -> str:
        """The windows in words, for a figure's title or a table's caption."""
        return f"{self.what}: {self.seconds:.1f} s of network time in {len(self.spans)} span{'s' * (len(self.spans) != 1)}"


def what_was_recorded(metrics: Mapping) -> str:
    """What a run's recorded network time is, from its metrics.json: the radial test's or the
    training's ``rates_over`` statement, else "all recorded network time"."""
    over = metrics.get("rates_over") or {}
    over = over.get("cerebellum_test", over) if isinstance(over, Mapping) else {}
    return str(over.get("what", "all recorded network time")) if isinstance(over, Mapping) else "all recorded network time"
