"""`neurocb export RUN_DIR --to nwb`: a run in a format other tools read (`neurocb.export`).

Kept apart from ``cli.py`` (which calls :func:`register` at its end) and self-contained, like
``cli_plot.py``; the work is in :mod:`neurocb.export`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer


def export(
    run_dir: Path = typer.Argument(..., help="A run directory (holding run.json and log.mcap)."),
    to: str = typer.Option(..., "--to", help="Format to write: nwb (Neurodata Without Borders; needs the optional extra 'nwb')."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", help="File to write (default: RUN_DIR/<run>.nwb)."),
) -> None:
    """Write a run as one file another tool reads; print its path."""
    from .export import FORMATS, export_nwb
    from .export.nwb import ExportError

    if to not in FORMATS:
        typer.echo(f"error: --to {to!r}: expected one of {', '.join(FORMATS)}", err=True)
        raise typer.Exit(2)
    try:
        path = export_nwb(run_dir, out)
    except (ExportError, ImportError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2)
    typer.echo(str(path))


def register(app: typer.Typer) -> None:
    """Add the ``export`` command to `app`."""
    app.command()(export)
