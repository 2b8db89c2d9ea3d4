"""The adaptation experiment's figures from its reaches (docs/adaptation.md, "What is measured").

Each condition's reaches are a list in the order they ran, each a mapping with its `block`
(baseline, perturbation, washout, reexposure), `direction`, `max_deviation_m` and
`signed_deviation_m` (positive to the left of the straight path). With n the star's directions
(one pass) and deviations in metres:

- baseline: the mean deviation over the baseline block;
- excess of a run of reaches: their mean deviation minus the baseline;
- recovery: 1 − excess(perturbation reaches n+1..2n) / excess(perturbation reaches 1..n), the share
  of the perturbation's first error gone by its second pass (1: all of it, 0: none, < 0: worse);
- end: the mean deviation over the perturbation block's last n reaches;
- aftereffect: over washout's first n reaches, direction by direction, the signed deviation
  opposite to the side the perturbation's first reach in that direction bowed to, averaged (> 0:
  the arm bows the other way once the perturbation is gone, the sign of a learnt correction);
- savings: excess(re-exposure's first n) / excess(perturbation's first n) (< 1: relearnt faster).

Per pass (each block's reaches in runs of n, `by_pass`): the mean deviation and the forward
model's RMS prediction error, one point per pass, the learning curve without the spread of single
reaches; and (`gain_by_pass`) how much straighter one condition is than another reach by reach on
the same plan, averaged per pass: against the same network frozen at onset, what its learning
since then is worth, free of the differences between directions and noise streams that the
blocks' means carry.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np


BLOCKS = ("baseline", "perturbation", "washout", "reexposure")


def _block(reaches: Sequence[Mapping], name: str) -> list[Mapping]:
    return [r for r in reaches if r["block"] == name]


def _passes(reaches: Sequence[Mapping], n: int) -> list[tuple[str, int, list[Mapping]]]:
    """Each block's reaches cut into passes of n, in the blocks' order: (block, pass, reaches)."""
    out = []
    for name in BLOCKS:
        part = _block(reaches, name)
        out += [(name, k, part[i:i + n]) for k, i in enumerate(range(0, len(part), n))]
    return out


def _mean_of(reaches: Sequence[Mapping], field: str) -> float | None:
    values = [r[field] for r in reaches if r.get(field) is not None]
    return float(np.mean(values)) if values else None


def by_pass(reaches: Sequence[Mapping], directions: int) -> list[dict]:
    """One row per pass of every block, in order: `block`, `pass`, the mean `max_deviation_m`
    and the mean `prediction_error_rms` (None where the reaches do not record it)."""
    return [{"block": name, "pass": k, "max_deviation_m": _mean_of(part, "max_deviation_m"),
             "prediction_error_rms": _mean_of(part, "prediction_error_rms")}
            for name, k, part in _passes(reaches, int(directions))]


def gain_by_pass(intact: Sequence[Mapping], other: Sequence[Mapping], directions: int) -> list[dict]:
    """Per pass of every block, the mean over its reaches of other's deviation minus intact's,
    reach by reach (> 0: intact straighter). Both must have run the same plan."""
    if [(r["block"], r["direction"]) for r in intact] != [(r["block"], r["direction"]) for r in other]:
        raise ValueError("gain_by_pass: the two conditions did not run the same reaches")
    paired = [{"block": a["block"], "gain_m": b["max_deviation_m"] - a["max_deviation_m"]} for a, b in zip(intact, other)]
    return [{"block": name, "pass": k, "gain_m": _mean_of(part, "gain_m")} for name, k, part in _passes(paired, int(directions))]


def _mean_deviation(reaches: Sequence[Mapping]) -> float | None:
    return float(np.mean([r["max_deviation_m"] for r in reaches])) if reaches else None


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or b <= 0 else float(a / b)


def summary(reaches: Sequence[Mapping], directions: int) -> dict:
    """The figures above for one condition's reaches (None where a block is too short or the
    perturbation's first error is not above the baseline, so that there is nothing to recover)."""
    n = int(directions)
    baseline = _mean_deviation(_block(reaches, "baseline"))
    perturbed, washout, again = (_block(reaches, b) for b in ("perturbation", "washout", "reexposure"))

    def excess(part: Sequence[Mapping]) -> float | None:
        m = _mean_deviation(part)
        return None if m is None or baseline is None else m - baseline

    first = excess(perturbed[:n]) if len(perturbed) >= n else None
    second = excess(perturbed[n:2 * n]) if len(perturbed) >= 2 * n else None
    recovered = _ratio(second, first)
    bowed = {}
    for r in perturbed:
        bowed.setdefault(r["direction"], np.sign(r["signed_deviation_m"]))
    after = [-bowed[r["direction"]] * r["signed_deviation_m"] for r in washout[:n] if r["direction"] in bowed]
    return {
        "baseline_m": baseline,
        "perturbation_mean_m": _mean_deviation(perturbed),
        "first_excess_m": first,
        "second_excess_m": second,
        "recovery": None if recovered is None else 1.0 - recovered,
        "end_m": _mean_deviation(perturbed[-n:]) if len(perturbed) >= n else None,
        "aftereffect_m": float(np.mean(after)) if after else None,
        "reexposure_excess_m": excess(again[:n]) if len(again) >= n else None,
        "savings_ratio": _ratio(excess(again[:n]) if len(again) >= n else None, first),
    }


def compare(summaries: Mapping[str, dict], intact: str, frozen: str | None, ideal: str | None,
            all_frozen: str | None = None) -> dict:
    """The intact network against its parallel fibres frozen at onset, against every site frozen
    at onset and against the ideal adaptive reference: how much straighter intact ends the
    perturbation block than each frozen network (share of the frozen one's end deviation), its
    mean over the block against theirs, and intact's recovery as a share of the ideal's."""
    out: dict = {}
    a = summaries[intact]
    for key, label in (("pf_frozen", frozen), ("all_frozen", all_frozen)):
        if label is None or label not in summaries:
            continue
        b = summaries[label]
        out[f"end_straighter_than_{key}"] = (None if a["end_m"] is None or not b["end_m"]
                                             else float((b["end_m"] - a["end_m"]) / b["end_m"]))
        out[f"perturbation_mean_vs_{key}"] = (None if a["perturbation_mean_m"] is None or not b["perturbation_mean_m"]
                                              else float(a["perturbation_mean_m"] / b["perturbation_mean_m"] - 1.0))
    if ideal is not None and ideal in summaries:
        r = summaries[ideal]["recovery"]
        out["recovery_share_of_ideal"] = None if a["recovery"] is None or not r or r <= 0 else float(a["recovery"] / r)
    return out
