"""The `neurocb` command line: parse, load the config, call one protocol, print a summary.

One module per command (or group of commands), each adding itself to `app` with `register`;
what they share (options, consoles, one-line errors, progress bars) is `common`, which imports
none of them. Each command that produces data writes a run directory
(`runs/<experiment>/<timestamp>-<name>/`, see runs/README.md). Heavy packages (MuJoCo) are
imported by the commands that need them, so `neurocb validate` starts fast.
"""

from __future__ import annotations

import os
import signal
import sys

import typer

from . import experiment, export, inspect, optimise, plot, render, simulate, validate
from .common import Interruptible, describe_os_error, terminate

__all__ = ["app", "main"]

HELP = ("A spiking cerebellar controller for a camera-guided robot arm. An experiment runs in stages, "
        "each cached in the runs folder: babble (motor babbling), dm (DM training), cb (cerebellum "
        "training), radial (the test); `neurocb eval radial` runs them all.")

app = Interruptible(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, help=HELP)


@app.callback()
def _main() -> None:
    signal.signal(signal.SIGTERM, terminate)


for _command in (validate, simulate, inspect, render, experiment, optimise, plot, export):
    _command.register(app)


def main() -> None:
    """The `neurocb` console script: the commands of `app`, with a failure of the environment (a
    folder that cannot be written, a full disk, a path under /proc) as one line and exit status
    1 instead of a traceback; NEUROCB_DEBUG=1 shows the traceback."""
    try:
        app()
    except OSError as exc:
        if os.environ.get("NEUROCB_DEBUG"):
            raise
        typer.echo(f"error: {describe_os_error(exc)}", err=True)
        sys.exit(1)
