"""Where Numba keeps the compiled kernels (`compiled.py` compiles with ``cache=True``).

Numba writes its cache beside the source files or, failing that, in the user's cache folder; a
read-only install run by a user whose home cannot be written has neither, and the first kernel
then fails with "cannot cache function". `ensure_writable_cache` points Numba at a temporary
folder in that case (compiling once per machine boot instead of failing), before Numba reads
its configuration. A ``NUMBA_CACHE_DIR`` the user set is left alone.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable

ENV = "NUMBA_CACHE_DIR"


def writable(folder: Path) -> bool:
    """Whether files can be created in `folder` (or in the nearest existing folder above it)."""
    for candidate in (folder, *folder.parents):
        if candidate.exists():
            return os.access(candidate, os.W_OK | os.X_OK)
    return False


def fallback_cache_dir(package: Path, home: Path, can_write: Callable[[Path], bool] = writable) -> Path | None:
    """The folder to use when neither `package` (in-tree cache) nor the user cache under `home`
    can be written, else None (Numba's own choice works)."""
    if can_write(package) or can_write(home / ".cache"):
        return None
    return Path(tempfile.gettempdir()) / f"neurocb-numba-{os.getuid() if hasattr(os, 'getuid') else 'user'}"


def ensure_writable_cache() -> None:
    """Set ``NUMBA_CACHE_DIR`` to a temporary folder if Numba's own places cannot be written."""
    if os.environ.get(ENV):
        return
    folder = fallback_cache_dir(Path(__file__).resolve().parent, Path.home())
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        os.environ[ENV] = str(folder)
