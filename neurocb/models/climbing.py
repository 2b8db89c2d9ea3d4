"""The climbing-fibre rule on the parallel fibres, applied once per control cycle
(`config.schema.ClimbingFibreRule`; docs/cerebellum.md, "The climbing-fibre rule").

The sign chain: an error e_x > 0 (the sensed velocity above the prediction ṽ_x) drives olive
assembly x+; it depresses the parallel fibres of Purkinje assembly x−, the one that inhibits
nucleus x+ (PC→DCN crosses: PC x− → DCN x+); PC x− slows, DCN x+ speeds up and ṽ_x = DCN x+ −
DCN x− rises. So the olive assembly that teaches PC assembly a is the one named like the nucleus
a inhibits: the opponent (same DOF, other sign) of the PC's olivary partner, which
`Cerebellum._partners` already lays out for the gated rules.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ..config.schema import ClimbingFibreRule

def kernel(rule: ClimbingFibreRule, cycle_ms: float) -> np.ndarray:
    """κ(k·T) for k = 0..K: how strongly a PF spike k cycles before a CF spike is depressed."""
    s = np.arange(rule.kernel_cycles + 1) * float(cycle_ms) / rule.kernel_peak_ms
    return s * np.exp(1.0 - s)


class ClimbingFibre:
    """One GC→PC projection under the climbing-fibre rule.

    Parameters
    ----------
    rule : ClimbingFibreRule
    pre, post : ndarray
        Each synapse's parallel fibre (local GC index) and Purkinje cell (local PC index).
    n_pre : int
        Number of granule cells.
    cycle_ms : float
        The control cycle T.
    w_max : float or None
        Upper bound of the weights (lower bound 0: PF synapses are excitatory).
    """

    def __init__(self, rule: ClimbingFibreRule, pre: np.ndarray, post: np.ndarray,
                 n_pre: int, cycle_ms: float, w_max: float | None):
        self.rule, self.pre, self.post = rule, pre, post
        self.kernel = kernel(rule, cycle_ms)
        self.history: deque[np.ndarray] = deque(maxlen=len(self.kernel))
        self.n_pre = int(n_pre)
        self.bounds = (0.0, np.inf if w_max is None else float(w_max))

    def observe(self, pf_spikes: np.ndarray) -> None:
        """The parallel fibres' spike counts of the cycle just run (newest first in `history`)."""
        self.history.appendleft(np.asarray(pf_spikes, float).copy())

    def trace(self) -> np.ndarray:
        """Σ_k κ(k·T)·n_i(t − k) per parallel fibre: what a CF spike now depresses."""
        out = np.zeros(self.n_pre)
        for k, n in enumerate(self.history):
            out += self.kernel[k] * n
        return out

    def coverage(self) -> float:
        """f(t): the share of Σκ that the recorded history covers, or 1 where the rule's
        potentiation does not follow the history (`ClimbingFibreRule.ltp_follows_history`)."""
        if not self.rule.ltp_follows_history:
            return 1.0
        return float(self.kernel[:len(self.history)].sum() / self.kernel.sum())

    def apply(self, w: np.ndarray, cf: np.ndarray) -> None:
        """Change the projection's weights `w` (in place) by the cycle's rule, `cf` the
        climbing-fibre signal per Purkinje cell."""
        if not self.history:
            return
        now, trace = self.history[0], self.trace()
        w += (self.rule.ltp * self.coverage()) * now[self.pre] \
            - self.rule.ltd * np.asarray(cf, float)[self.post] * trace[self.pre]
        np.clip(w, *self.bounds, out=w)

    def reset(self) -> None:
        """Forget the parallel fibres' past (between reaches, as the network's state is)."""
        self.history.clear()
