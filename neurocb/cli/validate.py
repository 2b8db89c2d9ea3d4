"""`neurocb validate FILE…`: check config files, one line per problem."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..config import ConfigError, config_hash, load_config
from .common import SetOption


def validate(files: list[Path] = typer.Argument(..., help="Config files to check."),
             overrides: Optional[list[str]] = SetOption) -> None:
    """Check config files; print every problem as file:line: field: message.

    Any kind: network, robot, dm, experiment, optimise-<layer>, and overlay (the best.yaml of
    `neurocb optimise`). Besides the schema, each file gets the checks a run of it makes before
    it starts (`protocols.checks`: a network's memory, an experiment's reach, control-law design
    and search spaces), so that a file that validates is not refused by the run."""
    from ..protocols.checks import prerun_problems

    problems = 0
    for path in files:
        try:
            cfg = load_config(path, overrides or (), checks=prerun_problems)
        except ConfigError as exc:
            typer.echo(str(exc), err=True)
            problems += len(exc.issues)
        else:
            typer.echo(f"{path}: ok ({cfg.kind}, hash {config_hash(cfg)})")
    if problems:
        raise typer.Exit(2)


def register(app: typer.Typer) -> None:
    """Add the `validate` command to `app`."""
    app.command()(validate)
