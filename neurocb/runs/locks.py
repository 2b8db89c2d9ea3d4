"""One process at a time per stage cache key: two `neurocb` invocations on one runs folder that
need the same stage do not both compute it; the second waits for the first and then reuses its
run (`protocols.stages.Pipeline.stage`).

The lock is an advisory `flock` on ``<root>/.locks/<experiment>/<stage>-<key>.lock`` (beside the
experiments' folders, never inside one, which holds only runs), released by
the operating system when its holder exits, however it exits (a crashed run never leaves a stale
lock). Where `fcntl` does not exist (Windows), or the lock file cannot be made (a read-only runs
folder, where finished stages can still be reused), no lock is taken.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

LOCKS_DIR = ".locks"


@contextmanager
def stage_lock(root: Path, experiment: str, stage: str, key: str,
               on_wait: Callable[[], None] = lambda: None) -> Iterator[None]:
    """Hold the lock of (`experiment`, `stage`, `key`) in runs folder `root`; `on_wait()` is
    called once if another process holds it, before blocking until it is released."""
    if fcntl is None:
        yield
        return
    folder = Path(root) / LOCKS_DIR / experiment
    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle = open(folder / f"{stage}-{key}.lock", "a")
    except OSError:  # a read-only runs folder: nothing can be computed there, reuse needs no lock
        yield
        return
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            on_wait()
            fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
