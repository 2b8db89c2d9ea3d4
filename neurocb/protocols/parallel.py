"""Work spread over worker processes, and the call buffer that carries their side effects home.

`run_pool` runs independent tasks in a `ProcessPoolExecutor` whose workers start clean
(`START_METHOD`: MuJoCo's EGL renderer and numba's compiled code are not safe to fork once
initialised), relays the progress they report, and on Ctrl-C or any failure terminates its
workers before re-raising, so no process outlives the stage.

`CallBuffer` records method calls (a logger's, a monitor's) in a worker so that the parent can
replay them, in order, into the real objects: the workers never share a file.
"""

from __future__ import annotations

import multiprocessing
import os
import queue as queues
import signal
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Callable, Mapping, Sequence

import numpy as np

START_METHOD = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
"""How workers start: a fresh interpreter (forked from a clean server where available), never a
fork of the parent, whose renderer and compiled code may already be initialised."""


def default_jobs() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def usable_jobs(requested: int | None) -> tuple[int, str | None]:
    """`--jobs` as run: the cores this process may run on when not given, and never more than
    them (more workers than cores only add memory and start-up); with a line saying so when the
    request is capped."""
    cores = default_jobs()
    if requested is None or requested <= cores:
        return (requested or cores), None
    return cores, f"--jobs {requested}: capped at the {cores} cores this process may run on"


class CallBuffer:
    """Method calls on named targets, recorded to be replayed elsewhere.

    `proxy(name)` is an object on which any method call is recorded as `(name, method, args,
    kwargs)`; arrays among the arguments are copied, since callers may reuse theirs. The buffer
    pickles, so a worker can return it; `replay(targets)` makes the same calls, in the same order,
    on `targets[name]` (looked up at each call, so a target may change between calls).
    """

    def __init__(self) -> None:
        self.calls: list[tuple[str, str, tuple, dict]] = []

    def proxy(self, name: str) -> "_Proxy":
        return _Proxy(self, name)

    def record(self, name: str, method: str, args: tuple, kwargs: dict) -> None:
        self.calls.append((name, method, tuple(_copy(a) for a in args), {k: _copy(v) for k, v in kwargs.items()}))

    def replay(self, targets: Mapping[str, Any]) -> None:
        for name, method, args, kwargs in self.calls:
            getattr(targets[name], method)(*args, **kwargs)

    def __len__(self) -> int:
        return len(self.calls)


class _Proxy:
    def __init__(self, buffer: CallBuffer, name: str) -> None:
        self._buffer, self._name = buffer, name

    def __getattr__(self, method: str) -> Callable[..., None]:
        if method.startswith("__"):
            raise AttributeError(method)
        return lambda *args, **kwargs: self._buffer.record(self._name, method, args, kwargs)


def _copy(x):
    return x.copy() if isinstance(x, np.ndarray) else x


_reports = None


def _start_worker(reports, parent: int) -> None:
    """In each worker: the progress queue; Ctrl-C and SIGTERM left to the parent (which ends the
    workers): a SIGTERM to the whole process group (a batch system's cancel) then reaches the
    parent as an interrupt, not as a pool whose workers died under it; and a watch on the parent,
    so that a worker whose parent was killed outright (SIGKILL, out of memory) exits instead of
    waiting for work for ever."""
    global _reports
    _reports = reports
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    threading.Thread(target=_watch, args=(parent,), daemon=True).start()


def _watch(parent: int, every_s: float = 1.0) -> None:
    while True:
        time.sleep(every_s)
        try:
            os.kill(parent, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:
            pass


def _report(index: int, message) -> None:
    _reports.put((index, message))


def _call(work: Callable, index: int, task):
    import functools

    return work(task, functools.partial(_report, index))


def run_pool(work: Callable[[Any, Callable[[Any], None]], Any], tasks: Sequence, jobs: int, *,
             on_report: Callable[[int, Any], None] | None = None,
             on_result: Callable[[int, Any], None] | None = None) -> list:
    """`work(task, report)` for every task, in `jobs` worker processes; the results, in task order.

    Tasks are handed out in the order given (put the longest first). `work` must be a module-level
    function (it is pickled by name; with a fork server, its module is imported there once, so
    workers start with it loaded); `report(message)`, called in a worker, reaches
    `on_report(index, message)` in the parent, and each result `on_result(index, result)` as it
    arrives (messages of a task may still arrive after its result).
    """
    with WorkerPool(min(jobs, len(tasks)), [work.__module__]) as pool:
        return pool.run(work, tasks, on_report=on_report, on_result=on_result)


class WorkerPool:
    """Worker processes kept for many batches of tasks (e.g. an optimiser's batches of
    suggestions): started once, and on leaving the block, however it is left (Ctrl-C, an
    error), ended, so that no process outlives its stage. `run` is `run_pool` on these workers.

    `preload` names the modules the fork server imports once, before any worker starts.
    """

    def __init__(self, jobs: int, preload: Sequence[str] = ()) -> None:
        self.jobs = max(1, jobs)
        self._ctx = multiprocessing.get_context(START_METHOD)
        if START_METHOD == "forkserver" and preload:
            self._ctx.set_forkserver_preload(list(preload))
        self._before = set(multiprocessing.active_children())
        self._reports = self._ctx.Queue()
        self._pool = ProcessPoolExecutor(max_workers=self.jobs, mp_context=self._ctx,
                                         initializer=_start_worker, initargs=(self._reports, os.getpid()))

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, kind, value, tb) -> None:
        if kind is not None:
            _end(self._pool, set(multiprocessing.active_children()) - self._before)
            return
        self._pool.shutdown()
        self._reports.close()
        self._reports.join_thread()

    def run(self, work: Callable[[Any, Callable[[Any], None]], Any], tasks: Sequence, *,
            on_report: Callable[[int, Any], None] | None = None,
            on_result: Callable[[int, Any], None] | None = None) -> list:
        """`work(task, report)` for every task on the pool's workers; see `run_pool`."""
        results: list = [None] * len(tasks)

        def drain() -> None:
            while True:
                try:
                    index, message = self._reports.get_nowait()
                except queues.Empty:
                    return
                if on_report is not None:
                    on_report(index, message)

        futures = {self._pool.submit(_call, work, i, task): i for i, task in enumerate(tasks)}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            drain()
            for future in sorted(done, key=futures.get):
                results[futures[future]] = future.result()
                if on_result is not None:
                    on_result(futures[future], results[futures[future]])
        drain()
        return results


def _end(pool: ProcessPoolExecutor, workers: set) -> None:
    """Terminate the pool's workers and wait for them: nothing left running after a failure."""
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in workers:
        proc.kill()
    for proc in workers:
        proc.join()
    pool.shutdown(wait=True)
