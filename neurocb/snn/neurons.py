"""Izhikevich (2003) neurons under the two numerical schemes of docs/model.md §2.

    v' = 0.04 v² + 5 v + 140 − u + I,   u' = a (b v − u),   v ≥ 30 mV ⇒ v ← c, u ← u + d

One call advances every neuron of the network by one 1 ms step with the input current `I` held
constant through the step, and returns which neurons fired. State arrays are updated in place so
that a step allocates nothing.

- ``nemo`` (default): four Euler sub-steps of 0.25 ms, each updating v and then u from the new v;
  a neuron stops integrating in the sub-step where v reaches 30. This is the scheme the paper's
  parameters were tuned under.
- ``izhikevich2003``: Izhikevich's published scheme — v in two 0.5 ms half steps, u in one 1 ms
  step from the new v. PC (a = 1.74) is unstable under it (docs/model.md §2); `Network` detects that.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

V_PEAK = 30.0
NUMERICS = ("nemo", "izhikevich2003")


class IzhikevichState:
    """Membrane state (v, u) and the constant parameters of N neurons, with scratch buffers."""

    def __init__(self, a, b, c, d, v0):
        self.a = np.asarray(a, dtype=float)
        self.b = np.asarray(b, dtype=float)
        self.c = np.asarray(c, dtype=float)
        self.d = np.asarray(d, dtype=float)
        self.v = np.array(v0, dtype=float)
        self.u = self.b * self.v
        n = self.v.size
        self._quarter_a = 0.25 * self.a
        self._dv = np.empty(n)
        self._tmp = np.empty(n)
        self._drive = np.empty(n)
        self._live = np.empty(n, dtype=bool)

    def _reset(self) -> np.ndarray:
        fired = np.flatnonzero(self.v >= V_PEAK)
        self.v[fired] = self.c[fired]
        self.u[fired] += self.d[fired]
        return fired

    def step_nemo(self, I: np.ndarray) -> np.ndarray:
        """One 1 ms step as 4 × 0.25 ms Euler sub-steps (NeMo); returns indices of neurons that fired.

        Per sub-step, for neurons with v < 30: v += ¼(0.04v² + 5v + 140 − u + I), then
        u += ¼·a(bv − u) with the new v. The expression is rearranged as
        v += (0.01v + 1.25)v + (35 + ¼I) − ¼u, which is the same polynomial.
        """
        v, u, dv, tmp, live = self.v, self.u, self._dv, self._tmp, self._live
        drive = np.multiply(I, 0.25, out=self._drive)
        drive += 35.0
        for _ in range(4):
            np.less(v, V_PEAK, out=live)
            np.multiply(v, 0.01, out=dv)
            dv += 1.25
            dv *= v
            dv += drive
            np.multiply(u, 0.25, out=tmp)
            dv -= tmp
            dv += v
            np.copyto(v, dv, where=live)
            np.multiply(self.b, v, out=tmp)
            tmp -= u
            tmp *= self._quarter_a
            tmp += u
            np.copyto(u, tmp, where=live)
        return self._reset()

    def step_izhikevich2003(self, I: np.ndarray) -> np.ndarray:
        """One 1 ms step of Izhikevich (2003): v in two 0.5 ms steps, u in one 1 ms step."""
        v, u, dv = self.v, self.u, self._dv
        for _ in range(2):
            np.multiply(v, 0.04, out=dv)
            dv += 5.0
            dv *= v
            dv += 140.0
            dv -= u
            dv += I
            dv *= 0.5
            v += dv
        np.multiply(self.b, v, out=dv)
        dv -= u
        dv *= self.a
        u += dv
        return self._reset()

    def stepper(self, numerics: str) -> Callable[[np.ndarray], np.ndarray]:
        """The step function of a numerics scheme, by its config name."""
        if numerics == "nemo":
            return self.step_nemo
        if numerics == "izhikevich2003":
            return self.step_izhikevich2003
        raise ValueError(f"unknown numerics {numerics!r}; expected one of {', '.join(NUMERICS)}")
