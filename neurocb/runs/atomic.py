"""Outputs written whole or not at all.

Every file a command writes for the user (an export, a figure, a report's index, a script, an
overlay) is written under a temporary name beside it and renamed over it once complete, so that
a command interrupted, killed or failing mid-write leaves the previous file as it was, never a
part of the new one (`os.replace` is atomic within one file system).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path`, with the same suffix (so that writers that choose a
    format by it, `np.savez` and `Figure.savefig`, choose the same); once the block ends the file
    written there is synced and renamed to `path`. If the block raises, or is interrupted, the
    temporary file is removed and `path` is untouched."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write `text` (UTF-8) to `path` through `atomic_path`."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def save_figure(fig, path: str | os.PathLike, **kwargs) -> Path:
    """`fig.savefig(path, **kwargs)` through `atomic_path`; returns `path`."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, **kwargs)
    return Path(path)
