"""`neurocb plot RUN_DIR`: figures of a run (raster, rates, trajectory) and rates vs the paper;
`neurocb report RUN_DIR|EXPERIMENT`: the figures to compare with the paper's, with an index.

It imports no other command module, only `common`; matplotlib is imported only when the
command runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from . import tables
from .common import RunsDirLookupOption, fail, find_run_dir, out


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
    """Write RUN_DIR/figures/*.png and print their paths and a rate table.

    A run of reaches (a radial test, a cerebellar training) is drawn per phase:
    raster and rates of one reach per test condition or part of training, and
    every reach's distance to target; other runs as a raster, rates over time
    and the trajectory. The rates are over the network time recorded, the same
    windows as metrics.json's (stated above the table)."""
    from ..analysis.report import FIGURES_DIR, figures_from_data, load_run_data, measured_rates

    from ..runs import RunRecordError, observed_status, readable_run

    run_dir = find_run_dir(run_dir, runs_dir)
    try:
        status = observed_status(readable_run(run_dir)) if (run_dir / "run.json").is_file() else "completed"
    except RunRecordError as exc:
        fail(f"error: {exc}")
    if status != "completed":
        typer.echo(f"plotting what the log holds: the run is {status}, not completed", err=True)
    try:
        data = load_run_data(run_dir, populations, t0, t1)
    except ValueError as exc:
        fail(str(exc))
    paths = figures_from_data(data, Path(run_dir) / FIGURES_DIR)
    if not paths:
        fail(f"{run_dir}: nothing to plot (no spikes, rates or poses logged)", 1)
    for path in paths:
        typer.echo(str(path))  # plain, never wrapped: scripts read these
    measured = measured_rates(data)
    if table and measured.rates:
        out.print(tables.rates_vs_paper(measured.rates, "", window=f"over {measured.stated()}"))


def report(
    target: Path = typer.Argument(..., help="A radial run directory (as a path, or relative to the runs folder "
                                  "as `neurocb plot` takes it: radial/20261215-103754-radial), an experiment's "
                                  "runs folder (runs/<experiment>/: its newest radial run) or an experiment YAML."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="Folder to write (default: RUN_DIR/report/)."),
    runs_dir: Optional[Path] = typer.Option(None, "--runs-dir", envvar="NEUROCB_RUNS_DIR",
                                            help="The runs folder a run directory may be named relative to, and "
                                            "an experiment YAML's runs are under (default ./runs)."),
) -> None:
    """Write every figure worth comparing with the paper's, and index.md.

    From the radial run and the training run it was made from: MF and GC
    rasters with and without Golgi inhibition, the PC phase portrait and rates,
    e_pred and IO and DCN rates over training, the radial star over training
    and in the test (every condition), rates beside the paper's and biology's,
    and the optimiser's progress where a study exists. The README's images:
    neurocb report runs/radial --out docs/img"""
    from ..analysis.paper_report import ReportError, find_radial_run, write_report
    from ..config import ConfigError
    from ..runs import RunRecordError

    try:
        radial = find_radial_run(find_run_dir(target, runs_dir), runs_dir)
        index = write_report(radial, out if out is not None else radial / "report")
    except ConfigError as exc:
        fail(str(exc))
    except (ReportError, RunRecordError, FileNotFoundError) as exc:
        fail(f"error: {exc}")
    typer.echo(str(index))


def register(app: typer.Typer) -> None:
    """Add the ``plot`` and ``report`` commands to the ``neurocb`` typer app."""
    app.command("plot")(plot)
    app.command("report")(report)
