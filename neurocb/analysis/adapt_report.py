"""Figures of an adaptation run (docs/adaptation.md), read back from its run directory: the
learning curves, deviation reach by reach across the blocks per condition, and the same as the
signed deviation (which side of the path each reach bowed to: the aftereffect's sign)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..runs.atomic import save_figure
from . import plots


def write_adapt_figures(run_dir: str | Path, out: str | Path | None = None) -> list[Path]:
    """Write `adapt_curves.png` and `adapt_signed.png` of an adapt run into `out` (default: its
    `figures/`)."""
    import matplotlib

    matplotlib.use("Agg")
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    out = Path(out) if out is not None else run_dir / "figures"
    out.mkdir(parents=True, exist_ok=True)
    spec = metrics["perturbation"]
    what = "no perturbation" if spec["kind"] == "none" else f"{spec['kind']} {spec['degrees']:g}°"
    written = []
    for key, name, ylabel in (("max_deviation_m", "adapt_curves.png", "max deviation (mm)"),
                              ("signed_deviation_m", "adapt_signed.png", "signed deviation, + left of the path (mm)")):
        curves = {label: 1000 * np.array([r[key] for r in c["reaches"]]) for label, c in metrics["conditions"].items()}
        fig = plots.learning_curves(curves, metrics["blocks"], title=f"adaptation to {what}", ylabel=ylabel)
        save_figure(fig, out / name)
        written.append(out / name)
    return written
