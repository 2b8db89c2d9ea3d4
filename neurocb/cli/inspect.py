"""`neurocb inspect RUN_DIR`: a run's status, provenance, log topics, and what it measured: a
simulation's firing rates, an experiment stage's results as the command that ran it printed them
(`tables.stage_report`), an optimiser stage's tables."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from . import tables
from .common import RunsDirLookupOption, fail, find_run_dir, out


def inspect(run_dir: Path = typer.Argument(..., help="A run directory."),
            repair: bool = typer.Option(False, "--repair", help="Rewrite a log cut short (its process killed) "
                                        "into a complete one, keeping the cut file as log.mcap.truncated."),
            runs_dir: Optional[Path] = RunsDirLookupOption) -> None:
    """Summarise a run: status, provenance, MCAP topics with message counts, what it measured.

    What it measured: a simulation's firing rates; a babble, dm, cb or radial stage's results, as
    the command that ran it printed them; an optimise stage's tables. A completed run whose files
    have changed since (their SHA-256 against run.json's) is said to be damaged, exit status 1."""
    from ..runs import RunRecordError, load_run, observed_status, summarize, verify_artefacts
    from ..runs.mcapread import repair as repair_log

    run_dir = find_run_dir(run_dir, runs_dir)
    if not (run_dir / "run.json").is_file():
        fail(f"{run_dir}: not a run directory (no run.json)")
    try:
        info = load_run(run_dir)
    except RunRecordError as exc:
        fail(str(exc))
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
    damaged = verify_artefacts(run_dir) if status == "completed" and isinstance(info.get("artefacts"), dict) else []
    if damaged:
        out.print(f"[red]damaged:[/] {'; '.join(damaged)} since the run completed (against the SHA-256s "
                  "run.json recorded); plot, report and export refuse it, and the stage cache redoes it",
                  highlight=False)
    log = run_dir / "log.mcap"
    if repair and status == "running":
        fail(f"{run_dir}: still running (process {info.get('pid')}): its log is being written; "
             "repair a run once it has crashed or ended")
    if repair and log.is_file():
        try:
            fixed = repair_log(log)
        except ValueError as exc:
            fail(str(exc))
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
    for item in tables.stage_report(info.get("stage"), info.get("metrics") or {}):
        out.print(item, **({"markup": False, "highlight": False} if isinstance(item, str) else {}))
    if damaged:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add the `inspect` command to `app`."""
    app.command()(inspect)
