"""`neurocb plot RUN_DIR`: figures of a run (raster, rates, trajectory) and rates vs the paper.

It imports no other command module, only `common`; matplotlib is imported only when the
command runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from .common import RunsDirLookupOption, find_run_dir

_out = Console()


def plot(
    run_dir: Path = typer.Argument(..., help="A run directory (holding log.mcap)."),
    populations: Optional[str] = typer.Option(
        None, "--populations", "-p", help="Comma-separated populations, e.g. MF,GC (default: all logged)."
    ),
    t0: Optional[float] = typer.Option(None, "--t0", help="Window start in s of simulated time (default 0)."),
    t1: Optional[float] = typer.Option(None, "--t1", help="Window end in s (default: end of the run)."),
    table: bool = typer.Option(True, help="Print measured firing rates next to the paper's."),
    runs_dir: Optional[Path] = RunsDirLookupOption,
) -> None:
    """Write RUN_DIR/figures/*.png (raster, rates, trajectory); print their paths and a rate table."""
    from ..analysis.plots import rate_table_vs_paper
    from ..analysis.report import FIGURES_DIR, figures_from_data, load_run_data, measured_rates

    run_dir = find_run_dir(run_dir, runs_dir)
    try:
        data = load_run_data(run_dir, populations, t0, t1)
    except ValueError as exc:
        typer.echo(str(exc), err=True)
        raise typer.Exit(2)
    paths = figures_from_data(data, Path(run_dir) / FIGURES_DIR)
    if not paths:
        typer.echo(f"{run_dir}: nothing to plot (no spikes, rates or poses logged)", err=True)
        raise typer.Exit(1)
    for path in paths:
        typer.echo(str(path))  # plain, never wrapped: scripts read these
    measured = measured_rates(data)
    if table and measured:
        rich_table = Table(title=f"firing rates {data.t0:g}–{data.t1:g} s vs the paper")
        for col in ("population", "ours", "paper's model", "biology cited"):
            rich_table.add_column(col)
        for row in rate_table_vs_paper(measured):
            rich_table.add_row(*row)
        _out.print(rich_table)


def register(app: typer.Typer) -> None:
    """Add the ``plot`` command to the ``neurocb`` typer app."""
    app.command("plot")(plot)
