"""The `neurocb` command line: parse, load the config, call one protocol, print a summary.

User errors (a bad config, a missing file) print `file:line: field: what was expected` and exit
with status 2, never a traceback. Each command that produces data writes a run directory
(`runs/<experiment>/<timestamp>-<name>/`, see runs/README.md). Heavy packages (MuJoCo) are
imported by the commands that need them, so `neurocb validate` starts fast.
"""

from __future__ import annotations

import errno
import os
import re
import signal
import sys
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from .config import ConfigError, NetworkConfig, RobotConfig, config_hash, dump_yaml, load_config

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="A spiking cerebellar controller for a camera-guided robot arm.")
out = Console()
err = Console(stderr=True)

SetOption = typer.Option(None, "--set", help="Override a config value: path.to.field=value (repeatable).")
RunsDirOption = typer.Option(None, "--runs-dir", envvar="NEUROCB_RUNS_DIR",
                             help="Where run directories go (default ./runs).")


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: the running stage is marked interrupted, its log finished,
    worker processes ended; the exit status is 143 (128 + 15) instead of 130."""


def _terminate(signum, frame) -> None:
    raise Terminated()


@app.callback()
def _main() -> None:
    """A spiking cerebellar controller for a camera-guided robot arm."""
    signal.signal(signal.SIGTERM, _terminate)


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


def _fail(message: str, code: int = 2) -> None:
    typer.echo(message, err=True)
    raise typer.Exit(code)


def _load(path: Path, overrides: list[str] | None, expect=None):
    try:
        return load_config(path, overrides or (), expect=expect)
    except ConfigError as exc:
        _fail(str(exc))


def parse_duration_ms(text: str) -> int:
    """'10s', '250ms', '1.5s' or a bare number of seconds → whole milliseconds (> 0)."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*(ms|s)?\s*", text)
    if not m:
        raise typer.BadParameter(f"expected a duration like 10s or 500ms, got {text!r}")
    value = float(m.group(1)) * (1.0 if m.group(2) == "ms" else 1000.0)
    if value < 1 or value != int(value):
        raise typer.BadParameter(f"duration must be a whole number of milliseconds ≥ 1, got {text!r}")
    return int(value)


def _progress() -> Progress:
    return Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), TimeRemainingColumn(), console=err, transient=False)


@app.command()
def validate(files: list[Path] = typer.Argument(..., help="Config files to check."),
             overrides: Optional[list[str]] = SetOption) -> None:
    """Check config files; print every problem as file:line: field: message."""
    problems = 0
    for path in files:
        try:
            cfg = load_config(path, overrides or ())
        except ConfigError as exc:
            typer.echo(str(exc), err=True)
            problems += len(exc.issues)
        else:
            typer.echo(f"{path}: ok ({cfg.kind}, hash {config_hash(cfg)})")
    if problems:
        raise typer.Exit(2)


@app.command()
def simulate(config: Path = typer.Argument(..., help="A network config (kind: network)."),
             duration: str = typer.Option("10s", "--duration", "-d", help="Simulated time, e.g. 10s or 500ms."),
             overrides: Optional[list[str]] = SetOption,
             seed: Optional[int] = typer.Option(None, help="Override the config's seed."),
             backend: str = typer.Option("auto", help="auto | numpy | numba"),
             name: str = typer.Option("simulate", help="Run name (the folder's suffix)."),
             runs_dir: Optional[Path] = RunsDirOption,
             mcap: bool = typer.Option(True, help="Write spikes and rates to log.mcap.")) -> None:
    """Run a network on its own inputs; print per-population firing rates; write a run directory."""
    from .protocols.simulate import simulate as run_simulation
    from .runs import RUN_NAME, start_run
    from .snn import NetworkTooLarge, SimulationError
    from .snn.size import check_size

    duration_ms = parse_duration_ms(duration)
    if not RUN_NAME.fullmatch(name):
        _fail(f"--name {name!r}: expected one path component of letters, digits, '.', '_' or '-' "
              "(not starting with '.', '_' or '-')")
    cfg: NetworkConfig = _load(config, (overrides or []) + ([f"seed={seed}"] if seed is not None else []),
                               expect=NetworkConfig)
    if backend not in ("auto", "numpy", "numba"):
        _fail(f"--backend: expected auto, numpy or numba, got {backend!r}")
    try:
        check_size(cfg)
    except NetworkTooLarge as exc:
        _fail(f"{config}: {exc}")
    try:
        with start_run(cfg.name, name, config_yaml=dump_yaml(cfg), config_hash=config_hash(cfg),
                       seeds={"network": cfg.seed}, root=runs_dir, mcap=mcap, stage="simulate",
                       metadata={"command": "simulate", "duration_ms": duration_ms}) as run:
            out.print(f"run directory: {run.path}", markup=False, highlight=False)
            with _progress() as bar:
                task = bar.add_task(f"simulating {cfg.name}", total=duration_ms)
                metrics = run_simulation(cfg, duration_ms, logger=run.log, backend=backend,
                                         progress=lambda n: bar.advance(task, n))
            run.write_metrics(metrics)
    except SimulationError as exc:
        _fail(f"simulation failed: {exc}", 1)
    except KeyboardInterrupt as exc:
        _fail("interrupted: the run directory is marked interrupted and its log is readable", interrupted_status(exc))
    out.print(_rates_table(metrics["populations"], f"{cfg.name}: {metrics['duration_s']:g} s simulated"))
    out.print(f"{metrics['neurons']} neurons, {metrics['synapses']} synapses, backend {metrics['backend']}: "
              f"{metrics['run_wall_s']:.2f} s wall, {metrics['realtime_factor']:.1f}× real time",
              markup=False, highlight=False)


def _rates_table(populations: dict, title: str) -> Table:
    table = Table(title=title)
    for col in ("population", "mean (Hz)", "max (Hz)", "active"):
        table.add_column(col, justify="left" if col == "population" else "right")
    for pop, r in populations.items():
        table.add_row(pop, f"{r['mean_hz']:.1f}", f"{r['max_hz']:.1f}", f"{100 * r['active_frac']:.0f} %")
    return table


@app.command("export")
def export(config: Path = typer.Argument(..., help="A network config (kind: network)."),
           to: str = typer.Option(..., "--to", help="pynn: a PyNN script for NEST."),
           out_path: Path = typer.Option(..., "--out", "-o", help="The script to write."),
           duration: str = typer.Option("10s", "--duration", "-d", help="Simulated time, e.g. 10s or 500ms."),
           overrides: Optional[list[str]] = SetOption,
           seed: Optional[int] = typer.Option(None, help="Override the config's seed.")) -> None:
    """Write a network, built as `simulate` builds it, as a runnable script for another simulator."""
    if to != "pynn":
        _fail(f"--to: expected pynn, got {to!r}")
    cfg: NetworkConfig = _load(config, (overrides or []) + ([f"seed={seed}"] if seed is not None else []),
                               expect=NetworkConfig)
    from .export.pynn import write_pynn_script

    done = write_pynn_script(cfg, out_path, duration_ms=parse_duration_ms(duration), source=str(config))
    out.print(f"wrote {out_path}: {len(done.synapses)} projections, {sum(done.synapses.values())} synapses; "
              f"run it with: python {out_path}", markup=False, highlight=False)
    for note in done.notes[1:]:
        out.print(f"  note: {note}", markup=False, highlight=False)


@app.command()
def inspect(run_dir: Path = typer.Argument(..., help="A run directory."),
            repair: bool = typer.Option(False, "--repair", help="Rewrite a log cut short (its process killed) "
                                        "into a complete one, keeping the cut file as log.mcap.truncated.")) -> None:
    """Summarise a run: status, provenance, MCAP topics with message counts, firing rates."""
    from .runs import load_run, observed_status, summarize
    from .runs.mcapread import repair as repair_log

    if not (run_dir / "run.json").is_file():
        _fail(f"{run_dir}: not a run directory (no run.json)")
    info = load_run(run_dir)
    git = info.get("git") or {}
    status = observed_status(info)
    note = (f" (recorded as running, but its process {info.get('pid')} on {info.get('host')} is gone)"
            if status != info.get("status") else "")
    out.print(f"[bold]{info.get('experiment')}/{info.get('name')}[/]  status: [bold]{status}[/]{note}",
              highlight=False)
    out.print(f"started {info.get('start_time')}  ended {info.get('end_time')}  "
              f"({info.get('duration_s', float('nan')):.1f} s)", highlight=False)
    out.print(f"config hash {info.get('config_hash')}  seeds {info.get('seeds')}  "
              f"git {git.get('commit') or '-'}{' (dirty)' if git.get('dirty') else ''}", highlight=False)
    if info.get("error"):
        out.print(f"[red]error:[/] {info['error'].get('type')}: {info['error'].get('message')}")
    log = run_dir / "log.mcap"
    if repair and status == "running":
        _fail(f"{run_dir}: still running (process {info.get('pid')}): its log is being written; "
              "repair a run once it has crashed or ended")
    if repair and log.is_file():
        fixed = repair_log(log)
        out.print(f"log.mcap: {'repaired, ' if fixed['repaired'] else 'complete, nothing to repair; '}"
                  f"{fixed['messages']} messages" + (f" (the cut file kept as {fixed['kept_as']})" if fixed["kept_as"] else ""),
                  markup=False, highlight=False)
    if log.is_file():
        summary = summarize(log)
        table = Table(title=f"log.mcap{' (truncated)' if summary.get('truncated') else ''}")
        for col in ("topic", "schema", "messages", "from (s)", "to (s)"):
            table.add_column(col, justify="left" if col in ("topic", "schema") else "right")
        for topic, t in sorted(summary["topics"].items()):
            fmt = lambda x: "-" if x is None else f"{x:.3f}"  # noqa: E731
            table.add_row(topic, str(t["schema"]), str(t["count"]), fmt(t["first_s"]), fmt(t["last_s"]))
        out.print(table)
        if summary.get("attachments"):
            out.print("attachments: " + ", ".join(a if isinstance(a, str) else a.get("name", "?")
                                                  for a in summary["attachments"]), highlight=False)
    metrics = info.get("metrics") or {}
    if "populations" in metrics:
        out.print(_rates_table(metrics["populations"], "firing rates"))


@app.command()
def render(config: Path = typer.Argument(..., help="A robot config (kind: robot)."),
           out_path: Path = typer.Option(Path("snapshot.png"), "--out", "-o", help="PNG to write."),
           overrides: Optional[list[str]] = SetOption) -> None:
    """Write what the camera sees, with the detected centroid drawn."""
    cfg: RobotConfig = _load(config, overrides, expect=RobotConfig)
    from .robot.snapshot import render_snapshot

    summary = render_snapshot(cfg, out_path)
    out.print(f"wrote {out_path}", markup=False, highlight=False)
    for key, value in summary.items():
        out.print(f"  {key}: {value}", markup=False, highlight=False)


from .cli_experiment import register as _register_experiment  # noqa: E402
from .cli_optimise import register as _register_optimise  # noqa: E402
from .cli_plot import register as _register_plot  # noqa: E402

_register_experiment(app)
_register_optimise(app)
_register_plot(app)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
