"""What every `neurocb` command shares: the consoles (`console`: unwrapped off a terminal), the
`--set` and `--runs-dir` options (and `find_run_dir` for the commands that read a run), one-line
errors and exit statuses, config loading, progress bars and the messages printed beside them
(`narrate`).

It imports none of the command modules (they import it), so the commands form a tree rather than
a circle. User errors (a bad config, a missing file) print `file:line: field: what was expected`
and exit with status 2, never a traceback; an interrupted command exits 130 (Ctrl-C) or 143
(SIGTERM); a failure of the machine (a folder that cannot be written, a full disk) is one line
`error: PATH: what (what to do)` and status 1 (`describe_os_error`).
"""

from __future__ import annotations

import errno
import functools
import re
from contextlib import contextmanager
from pathlib import Path

import typer
from rich.console import Console, ConsoleDimensions
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from ..config import ConfigError, load_config

UNWRAPPED_WIDTH = 100_000
"""The width of a console that is not a terminal: wide enough that nothing is wrapped."""


class _Console(Console):
    """A rich console that wraps at the terminal's width, and not at all when it writes to a file
    or a pipe (a log, `| grep`, a test's capture): there rich would wrap at 80 columns (or the
    width of whatever other stream is a terminal), breaking table cells, paths and the sweep's
    Markdown rows across lines. Decided at each write, as rich decides `is_terminal`."""

    @property
    def size(self) -> ConsoleDimensions:
        size = Console.size.fget(self)
        if self._width is None and not self.is_terminal:
            return ConsoleDimensions(UNWRAPPED_WIDTH, size.height)
        return size

    @size.setter
    def size(self, new_size: tuple[int, int]) -> None:
        Console.size.fset(self, new_size)


def console(stderr: bool = False) -> Console:
    """A console of the commands (`out`, `err`): unwrapped where it is not a terminal."""
    return _Console(stderr=stderr)


out = console()
err = console(stderr=True)

SetOption = typer.Option(None, "--set", help="Override a config value: path.to.field=value (repeatable).")
RunsDirOption = typer.Option(None, "--runs-dir", envvar="NEUROCB_RUNS_DIR",
                             help="Where run directories go (default ./runs).")
RunsDirLookupOption = typer.Option(None, "--runs-dir", envvar="NEUROCB_RUNS_DIR",
                                   help="The runs folder RUN_DIR may also be given relative to, e.g. "
                                   "radial/20261215-103754-radial (default ./runs).")


BACKENDS = ("auto", "numpy", "numba")


def _checked_backend(ctx: typer.Context, value: str) -> str:
    if not ctx.resilient_parsing and value not in BACKENDS:
        fail(f"--backend: expected {', '.join(BACKENDS[:-1])} or {BACKENDS[-1]}, got {value!r}")
    return value


BackendOption = typer.Option("auto", callback=_checked_backend, help="The simulator's kernel: auto | numpy | numba.")


def with_seed(overrides: list[str] | None, seed: int | None) -> list[str]:
    """The `--set` overrides, with `--seed` (if given) last, so that it wins."""
    return [*(overrides or ()), *([f"seed={seed}"] if seed is not None else [])]


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: the running stage is marked interrupted, its log finished,
    worker processes ended; the exit status is 143 (128 + 15) instead of 130."""


def terminate(signum, frame) -> None:
    """SIGTERM handler: raise `Terminated` where the command is."""
    raise Terminated()


def interrupted_status(exc: KeyboardInterrupt) -> int:
    """Exit status of an interrupted command: 143 after SIGTERM, 130 after Ctrl-C."""
    return 143 if isinstance(exc, Terminated) else 130


class Interruptible(typer.Typer):
    """A Typer app whose every command ends on Ctrl-C or SIGTERM as the README says: one line
    and exit status 130 or 143, where a command has no handling of its own (an export, a plot, a
    report). What such a command was writing is left as it was (`runs.atomic`)."""

    def command(self, *args, **kwargs):
        register = super().command(*args, **kwargs)

        def wrap(callback):
            @functools.wraps(callback)
            def run(*a, **k):
                try:
                    return callback(*a, **k)
                except KeyboardInterrupt as exc:
                    signal_name = "SIGTERM" if isinstance(exc, Terminated) else "Ctrl-C"
                    fail(f"interrupted ({signal_name}): a file it had not finished writing was left as it was",
                         interrupted_status(exc))
            return register(run)

        return wrap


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


@contextmanager
def config_errors():
    """A config error inside ends the command as one line per issue, status 2."""
    try:
        yield
    except ConfigError as exc:
        fail(str(exc))


def load(path: Path, overrides: list[str] | None, expect=None):
    """`config.load_config`, under `config_errors`."""
    with config_errors():
        return load_config(path, overrides or (), expect=expect)


MAX_DURATION_MS = 86_400_000
"""Longest `--duration`: a day of model time, about a day of wall time for the cerebellum on one
core and a log of tens of GB; a longer run is a typo (99999999999999999999s was accepted and ran
until killed)."""


def parse_duration_ms(text: str) -> int:
    """'10s', '250ms', '1.5s' or a bare number of seconds → whole milliseconds (> 0)."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*(ms|s)?\s*", text)
    if not m:
        raise typer.BadParameter(f"expected a duration like 10s or 500ms, got {text!r}")
    value = float(m.group(1)) * (1.0 if m.group(2) == "ms" else 1000.0)
    if value < 1 or value != int(value):
        raise typer.BadParameter(f"duration must be a whole number of milliseconds ≥ 1, got {text!r}")
    if value > MAX_DURATION_MS:
        raise typer.BadParameter(f"at most {MAX_DURATION_MS // 1000}s (24 h of model time) per run, got {text!r}")
    return int(value)


def progress(*columns) -> Progress:
    """Progress bars on stderr, one per task, kept when finished; `columns` go after the count."""
    return Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), *columns,
                    TimeElapsedColumn(), TimeRemainingColumn(), console=err, transient=False)


def narrate(bar: Progress):
    """A function printing a message while `bar` may be live: on stdout, as results are, except
    where stdout is the terminal the bars are drawn on; there it goes through the bars' console,
    which prints it above them. Written past the live display instead, the message was glued to
    the last bar and the display then drawn again below it (finished bars shown two or three
    times)."""
    if out.is_terminal and bar.console.is_terminal:
        return lambda message: bar.console.print(message, markup=False, highlight=False)
    return lambda message: out.print(message, markup=False, highlight=False)


def find_run_dir(run_dir: Path, runs_dir: Path | None) -> Path:
    """RUN_DIR as given when it is a run directory from here, else the one of that name under the
    runs folder (`--runs-dir`, ``$NEUROCB_RUNS_DIR``, ``./runs``); as given when neither exists,
    for the command to say so."""
    from ..runs import default_runs_root

    if (run_dir / "run.json").is_file() or run_dir.is_absolute():
        return run_dir
    under = (Path(runs_dir) if runs_dir is not None else default_runs_root()) / run_dir
    return under if (under / "run.json").is_file() else run_dir
