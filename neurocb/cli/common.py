"""What every `neurocb` command shares: the consoles, the `--set` and `--runs-dir` options, one-line
errors and exit statuses, config loading, progress bars and the rate table.

It imports none of the command modules (they import it), so the commands form a tree rather than
a circle. User errors (a bad config, a missing file) print `file:line: field: what was expected`
and exit with status 2, never a traceback; an interrupted command exits 130 (Ctrl-C) or 143
(SIGTERM); a failure of the machine (a folder that cannot be written, a full disk) is one line
`error: PATH: what (what to do)` and status 1 (`describe_os_error`).
"""

from __future__ import annotations

import errno
import re
from pathlib import Path

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from ..config import ConfigError, load_config

out = Console()
err = Console(stderr=True)

SetOption = typer.Option(None, "--set", help="Override a config value: path.to.field=value (repeatable).")
RunsDirOption = typer.Option(None, "--runs-dir", envvar="NEUROCB_RUNS_DIR",
                             help="Where run directories go (default ./runs).")


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: the running stage is marked interrupted, its log finished,
    worker processes ended; the exit status is 143 (128 + 15) instead of 130."""


def terminate(signum, frame) -> None:
    """SIGTERM handler: raise `Terminated` where the command is."""
    raise Terminated()


def interrupted_status(exc: KeyboardInterrupt) -> int:
    """Exit status of an interrupted command: 143 after SIGTERM, 130 after Ctrl-C."""
    return 143 if isinstance(exc, Terminated) else 130


_OS_HINTS = {
    errno.ENOSPC: "the disk is full: finished stages are kept; free some space and run again",
    errno.EDQUOT: "the disk quota is used up: finished stages are kept; free some space and run again",
    errno.EACCES: "permission denied: if it is the runs folder or a picture, choose another --runs-dir "
                  "($NEUROCB_RUNS_DIR) or --out",
    errno.EPERM: "not permitted: if it is the runs folder or a picture, choose another --runs-dir "
                 "($NEUROCB_RUNS_DIR) or --out",
    errno.EROFS: "a read-only file system: if it is the runs folder or a picture, choose another --runs-dir "
                 "($NEUROCB_RUNS_DIR) or --out",
    errno.ENOTDIR: "a part of that path is a file, not a folder",
    errno.EEXIST: "a file is in the way of a folder",
}


def describe_os_error(exc: OSError) -> str:
    """One line for a failure of the machine rather than of the input: what, where, and what to do."""
    where = f"{exc.filename}: " if exc.filename else ""
    what = exc.strerror or str(exc)
    hint = _OS_HINTS.get(exc.errno)
    return f"{where}{what}" + (f" ({hint})" if hint else "")


def fail(message: str, code: int = 2) -> None:
    """End the command: `message` on stderr, exit status `code` (2: the user's input)."""
    typer.echo(message, err=True)
    raise typer.Exit(code)


def load(path: Path, overrides: list[str] | None, expect=None):
    """`config.load_config`, a config error ending the command as one line per issue, status 2."""
    try:
        return load_config(path, overrides or (), expect=expect)
    except ConfigError as exc:
        fail(str(exc))


def parse_duration_ms(text: str) -> int:
    """'10s', '250ms', '1.5s' or a bare number of seconds → whole milliseconds (> 0)."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*(ms|s)?\s*", text)
    if not m:
        raise typer.BadParameter(f"expected a duration like 10s or 500ms, got {text!r}")
    value = float(m.group(1)) * (1.0 if m.group(2) == "ms" else 1000.0)
    if value < 1 or value != int(value):
        raise typer.BadParameter(f"duration must be a whole number of milliseconds ≥ 1, got {text!r}")
    return int(value)


def progress() -> Progress:
    """Progress bars on stderr, one per task, kept when finished."""
    return Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), TimeRemainingColumn(), console=err, transient=False)


def rates_table(populations: dict, title: str) -> Table:
    """Per-population mean and max rate and the active fraction, as `metrics.json` holds them."""
    table = Table(title=title)
    for col in ("population", "mean (Hz)", "max (Hz)", "active"):
        table.add_column(col, justify="left" if col == "population" else "right")
    for pop, r in populations.items():
        table.add_row(pop, f"{r['mean_hz']:.1f}", f"{r['max_hz']:.1f}", f"{100 * r['active_frac']:.0f} %")
    return table
