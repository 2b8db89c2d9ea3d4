"""Where in a reach the climbing-fibre rule potentiates and where it depresses (docs/cerebellum.md,
"The climbing-fibre rule"): trains the cerebellum of an experiment whose GC→PC projection is under
the rule, summing the rule's two terms over every synapse by the cycle of the reach they fall in.

    python scripts/climbing_balance.py experiments/radial_cortex.yaml --runs-dir runs-balance
    python scripts/climbing_balance.py experiments/radial_cortex.yaml --set \\
        cerebellum.plasticity.pf_climbing.ltp_follows_history=true --runs-dir runs-balance

Prints, per window of cycles since the reach began, the summed potentiation ltp·f·Σn, the summed
depression ltd·Σ c·trace and their ratio (1: the rule at its balance). The training is a normal
`neurocb train --stage cb`, into its own runs folder so that no cached stage is reused unmeasured.
"""

from __future__ import annotations

import sys
from collections import defaultdict

import numpy as np

import neurocb.models.climbing as climbing

WINDOWS = ((0, 4), (4, 8), (8, 16), (16, 32), (32, 10**9))


def instrument() -> dict[int, np.ndarray]:
    """Wrap `ClimbingFibre.apply` and `reset` to sum (LTP, LTD) by the cycle since the last reset."""
    sums: dict[int, np.ndarray] = defaultdict(lambda: np.zeros(2))
    cycle = {"k": 0}
    apply, reset = climbing.ClimbingFibre.apply, climbing.ClimbingFibre.reset

    def measured_apply(self, w, cf):
        if self.history:
            ltp = self.rule.ltp * self.coverage() * self.history[0][self.pre].sum()
            ltd = self.rule.ltd * (np.asarray(cf, float)[self.post] * self.trace()[self.pre]).sum()
            sums[cycle["k"]] += (ltp, ltd)
        cycle["k"] += 1
        return apply(self, w, cf)

    def measured_reset(self):
        cycle["k"] = 0
        return reset(self)

    climbing.ClimbingFibre.apply, climbing.ClimbingFibre.reset = measured_apply, measured_reset
    return sums


def main(argv: list[str]) -> None:
    from neurocb.cli import app

    sums = instrument()
    try:
        app(["train", "--stage", "cb", "--force", "cb", *argv], standalone_mode=False)
    except SystemExit as done:
        if done.code:
            raise
    if not sums:
        raise SystemExit("no cycle ran under the climbing-fibre rule: is GC_PC's plasticity `rule: climbing`?")
    print("cycles of the reach   potentiation   depression   depression / potentiation")
    for lo, hi in WINDOWS:
        ltp, ltd = sum((v for k, v in sums.items() if lo <= k < hi), np.zeros(2))
        span = f"{lo}-{hi - 1}" if hi < 10**9 else f"{lo}-"
        print(f"{span:>18}   {ltp:12.1f}   {ltd:10.1f}   {ltd / ltp if ltp else float('nan'):10.2f}")
    ltp, ltd = sum(sums.values(), np.zeros(2))
    print(f"{'all':>18}   {ltp:12.1f}   {ltd:10.1f}   {ltd / ltp if ltp else float('nan'):10.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
