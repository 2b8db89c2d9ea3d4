"""Figures of a radial run (docs/model.md §10), read back from its run directories.

The star at the start, middle and end of cerebellar training (desired paths blue, DM alone
black, DM + CB red, like the paper's figure), the star of the test (with the lesioned
cerebellum in grey where it was tested), e_pred over training, and the cerebellum's firing
rates during the test beside the paper's.
Everything comes from the stages' artefacts (`radial.npz`, `cb_training.npz`, metrics.json),
so figures can be redrawn from any finished run.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..runs.atomic import save_figure
from . import plots
from .rates import stated_window


def _paths(data, prefix: str, directions: int, repetition: int) -> list[np.ndarray]:
    return [data[f"{prefix}{k}/{repetition}/x_true"] for k in range(directions)]


def upstream_run(run_dir: Path, stage: str, key: str) -> Path:
    """The completed run of `stage` with `key` beside `run_dir` (same runs root and experiment):
    references by key, not by path, hold when a runs folder is moved or copied."""
    from ..runs import find_completed

    found = find_completed(run_dir.parents[1], run_dir.parent.name, stage, key)
    if found is None:
        raise FileNotFoundError(f"{run_dir}: the {stage} run it was made from (key {key}) is not in "
                                f"{run_dir.parent}: copy or move a runs folder whole")
    return found


def write_radial_figures(run_dir: str | Path, out: str | Path | None = None) -> list[Path]:
    """Write `radial_training.png`, `radial_test.png` (a panel per condition), `e_pred.png`,
    `rates_vs_paper.png` and (where a forward model ran) `predictions.png` of a radial run into
    `out` (default: its `figures/`)."""
    import matplotlib

    matplotlib.use("Agg")
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    centre, targets = np.asarray(metrics["centre_m"]), np.asarray(metrics["targets_m"])
    n = len(targets)
    cb_dir = upstream_run(run_dir, "cb", metrics["cb_key"])
    reps = len(metrics["e_pred_by_training_repetition_deg"])
    out = run_dir / "figures" if out is None else Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with np.load(run_dir / "radial.npz") as test, np.load(cb_dir / "cb_training.npz") as training:
        dm_test = _paths(test, "DM/", n, 0)
        stages = {f"{label} of training (reach {r + 1})": {"DM": dm_test, "DM+CB": _paths(training, "", n, r)}
                  for label, r in (("start", 0), ("middle", reps // 2), ("end", reps - 1))}
        written = [out / name for name in ("radial_training.png", "radial_test.png", "e_pred.png", "rates_vs_paper.png")]
        panels = {f"{label}, {360 * k // n}°": {f: test[f"{label}/{k}/0/{f}"] for f in ("v_pred", "v_sensed")}
                  for label in ("DM+CB", "ideal model") for k in (0, n // 2)
                  if f"{label}/{k}/0/v_pred" in test.files}
        if panels:
            written.append(out / "predictions.png")
            cycle_s = float(np.median(np.diff(test["DM/0/0/t_s"]))) if len(test["DM/0/0/t_s"]) > 1 else 0.033
            save_figure(plots.predictions(panels, cycle_s, int(metrics["prediction_delay_cycles"])), written[-1])
        save_figure(plots.radial_stars(centre, targets, stages), written[0])
        tested = {plots.CONDITION_NAMES.get(label, label): {label: _paths(test, f"{label}/", n, 0)}
                  for label in metrics["conditions"]}
        save_figure(plots.radial_stars(centre, targets, tested,
                                       title="Radial test, first repetition of each direction, per condition"),
                    written[1])
    e = np.asarray(metrics["e_pred_by_training_repetition_deg"])
    save_figure(plots.series(np.arange(1, len(e) + 1), {"e_pred": e}, "training repetition (one reach per direction)",
                             "mean prediction error e_pred (deg)", marker="o",
                             title="The cerebellum's prediction error over training"), written[2])
    window = stated_window((metrics.get("rates_over") or {}).get("cerebellum_test"), "the DM + CB test", newline=True)
    save_figure(plots.rates_vs_paper(metrics["rates"]["cerebellum_test"], title=f"Cerebellar firing rates {window}"),
                written[3])
    return written
