"""`neurocb render ROBOT.yaml`: what the camera sees, with the detected marker centroid drawn."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..config import RobotConfig
from .common import SetOption, fail, load, out

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


def render(config: Path = typer.Argument(..., help="A robot config (kind: robot)."),
           out_path: Path = typer.Option(Path("snapshot.png"), "--out", "-o", help="PNG to write."),
           overrides: Optional[list[str]] = SetOption) -> None:
    """Write what the camera sees, with the detected centroid drawn."""
    if out_path.is_dir():
        fail(f"--out {out_path}: a folder; give a file name, e.g. {out_path / 'snapshot.png'}")
    if out_path.suffix.lower() not in IMAGE_SUFFIXES:
        fail(f"--out {out_path}: expected a picture's file name ending in {', '.join(IMAGE_SUFFIXES)} "
             "(the format is chosen by it)")
    cfg: RobotConfig = load(config, overrides, expect=RobotConfig)
    from ..robot.snapshot import render_snapshot

    summary = render_snapshot(cfg, out_path)
    out.print(f"wrote {out_path}", markup=False, highlight=False)
    for key, value in summary.items():
        out.print(f"  {key}: {value}", markup=False, highlight=False)


def register(app: typer.Typer) -> None:
    """Add the `render` command to `app`."""
    app.command()(render)
