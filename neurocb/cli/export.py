"""`neurocb export`: a run, or a network, in a format other tools read (`neurocb.export`).

`--to nwb` writes a run directory as one Neurodata Without Borders file (optional extra `[nwb]`);
`--to pynn` writes a network config, built as `neurocb simulate` builds it, as a runnable PyNN
script for NEST (optional extra `[nest]` to run it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import RunsDirLookupOption, SetOption, err, fail, find_run_dir, load, out, parse_duration_ms, with_seed

FORMATS = {"nwb": "a run directory as one NWB file (Neurodata Without Borders; extra 'nwb')",
           "pynn": "a network config as a PyNN script for NEST (extra 'nest' to run it)"}


def register(app: typer.Typer) -> None:
    """Add `export` to `app`."""

    @app.command("export")
    def export(
        target: Path = typer.Argument(..., help="--to nwb: a run directory (holding run.json and log.mcap); "
                                      "--to pynn: a network config (kind: network)."),
        to: str = typer.Option(..., "--to", help="; ".join(f"{k}: {v}" for k, v in FORMATS.items())),
        out_path: Optional[Path] = typer.Option(None, "--out", "-o", help="File to write (nwb default: "
                                                "RUN_DIR/<run>.nwb; pynn: required)."),
        duration: str = typer.Option("10s", "--duration", "-d", help="pynn: simulated time, e.g. 10s or 500ms."),
        seed: Optional[int] = typer.Option(None, help="pynn: override the network config's seed."),
        allow_incomplete: bool = typer.Option(False, "--allow-incomplete", help="nwb: export a run that did not "
                                              "complete, or whose log was cut short, with what its log holds."),
        overrides: Optional[list[str]] = SetOption,
        runs_dir: Optional[Path] = RunsDirLookupOption,
    ) -> None:
        """Write a run (nwb) or a network (pynn) as one file another tool reads; print its path."""
        if to not in FORMATS:
            fail(f"--to {to!r}: expected one of {', '.join(FORMATS)}")
        if to == "nwb":
            _nwb(find_run_dir(target, runs_dir), out_path, overrides, allow_incomplete)
        else:
            _pynn(target, out_path, duration, seed, overrides)


def _nwb(run_dir: Path, out_path: Path | None, overrides, allow_incomplete: bool) -> None:
    from ..export import export_nwb
    from ..export.nwb import ExportError

    if overrides:
        fail("--set: a run is exported as it ran; --set applies to --to pynn only")
    try:
        path = export_nwb(run_dir, out_path, allow_incomplete=allow_incomplete,
                          warn=lambda why: err.print(f"exported what the log holds: {why}", markup=False,
                                                     highlight=False))
    except (ExportError, ImportError) as exc:
        fail(str(exc))
    out.print(str(path), markup=False, highlight=False)


def _pynn(config: Path, out_path: Path | None, duration: str, seed: int | None, overrides) -> None:
    from ..config import NetworkConfig
    from ..export.pynn import write_pynn_script

    if out_path is None:
        fail("--out: --to pynn needs the script's path, e.g. --out net_pynn.py")
    cfg = load(config, with_seed(overrides, seed), expect=NetworkConfig)
    done = write_pynn_script(cfg, out_path, duration_ms=parse_duration_ms(duration), source=str(config))
    out.print(f"wrote {out_path}: {len(done.synapses)} projections, {sum(done.synapses.values())} synapses; "
              f"run it with: python {out_path}", markup=False, highlight=False)
    for note in done.notes[1:]:
        out.print(f"  note: {note}", markup=False, highlight=False)
