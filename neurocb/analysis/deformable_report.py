"""Figures of a deformable run (docs/model.md §10), read back from its run directory: the
paper's figure of the centroid's distance to each of the targets over time, per condition, and
the centroid's paths over the camera image; the cerebellum's rates beside the paper's.
Everything comes from the stage's artefacts (`deformable.npz`, metrics.json).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..runs.atomic import save_figure
from . import plots
from .rates import stated_window


def write_deformable_figures(run_dir: str | Path, out: str | Path | None = None) -> list[Path]:
    """Write `deformable_distance.png`, `deformable_paths.png` and `rates_vs_paper.png` of a
    deformable run into `out` (default: its `figures/`)."""
    import matplotlib

    matplotlib.use("Agg")
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    n = len(metrics["targets_m"])
    labels = list(metrics["conditions"])
    out = Path(out) if out is not None else run_dir / "figures"
    out.mkdir(parents=True, exist_ok=True)
    written = [out / name for name in ("deformable_distance.png", "deformable_paths.png", "rates_vs_paper.png")]
    with np.load(run_dir / "deformable.npz") as data:
        targets = np.asarray(metrics["targets_m"])
        panels = {label: [(data[f"{label}/{k}/t_s"], np.linalg.norm(data[f"{label}/{k}/x_seen"] - targets[k], axis=1))
                          for k in range(n)] for label in labels}
        save_figure(plots.centroid_distances(panels, metrics["success_tolerance_m"]), written[0])
        shown = [label for label in labels if label in ("DM", "DM+CB")] or labels[:1]
        paths = {label: [data[f"picture/{label}/{k}/px"] for k in range(n)] for label in shown}
        reachable = data["picture/reachable_px"] if "picture/reachable_px" in data.files else None
        save_figure(plots.centroid_paths(data["picture/rgb"], data["picture/targets_px"], paths, reachable), written[1])
    window = stated_window((metrics.get("rates_over") or {}).get("cerebellum_test"), "the DM + CB test", newline=True)
    save_figure(plots.rates_vs_paper(metrics["rates"]["cerebellum_test"], title=f"Cerebellar firing rates {window}"), written[2])
    return written
