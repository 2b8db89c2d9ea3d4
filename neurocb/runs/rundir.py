"""Run directories: layout, ``run.json`` metadata and the stage cache (docs/architecture.md, "Run directories and the stage cache").

A run lives in ``<root>/<experiment>/<YYYYmmdd-HHMMSS>-<name>/`` (UTC time stamp) and holds::

    config.yaml    the resolved config, as given
    run.json       run id, status, provenance, times, stage, caller fields (rewritten atomically)
    git.diff       what a dirty checkout changed (``git diff HEAD``), only if it is dirty
    log.mcap       time series (see mcaplog), always finished even on error or Ctrl-C
    metrics.json   written by Run.write_metrics
    ...            artefacts (Run.artefact)

Stage cache. A run that produces a reusable stage output (babbling data, trained weights) is
started with ``stage="<stage name>"`` and ``config_hash=`` the hash of everything that output
depends on (its resolved config section and the hashes of its input artefacts); the caller
computes that hash. :func:`find_completed` then returns the newest *completed* run of the
experiment with the same ``stage`` and ``config_hash``, whose artefacts can be reused.
``stage`` is a top-level ``run.json`` field; it can also be set later with
``run.update(stage=...)``. Free-form ``metadata`` is kept apart, under ``run.json["metadata"]``,
so it can never collide with the fields above.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import socket
import sys
import time
import traceback
import uuid
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..names import RUN_NAME, name_rule
from .atomic import atomic_write_text
from .jsonio import atomic_write_json, to_jsonable
from .mcaplog import McapLogger
from .provenance import git_diff, git_state, host_info, package_versions

ENV_RUNS_DIR = "NEUROCB_RUNS_DIR"
RUN_JSON = "run.json"
METRICS_JSON = "metrics.json"
CONFIG_YAML = "config.yaml"
LOG_MCAP = "log.mcap"
GIT_DIFF = "git.diff"

RESERVED_FIELDS = frozenset(
    {
        "status", "experiment", "name", "config_hash", "seeds", "argv", "start_time",
        "end_time", "duration_s", "host", "python", "platform", "versions", "git", "error",
        "metadata", "path", "log_error", "pid", "artefacts", "run_id", "artefact_format", "cpu",
    }
)


def default_runs_root() -> Path:
    """``$NEUROCB_RUNS_DIR`` if set and non-empty, else ``./runs`` of the working directory."""
    env = os.environ.get(ENV_RUNS_DIR)
    return Path(env) if env else Path.cwd() / "runs"


def _utc_now() -> _dt.datetime:
    return _dt.datetime.now(_dt.timezone.utc)


def _iso(moment: _dt.datetime) -> str:
    return moment.isoformat(timespec="microseconds")


def _check_component(value: str, what: str) -> str:
    if not RUN_NAME.fullmatch(value):
        raise ValueError(f"{what} {value!r}: expected {name_rule(RUN_NAME.pattern)}")
    return value


def _make_unique_dir(parent: Path, base: str) -> Path:
    parent.mkdir(parents=True, exist_ok=True)
    for i in range(10_000):
        candidate = parent / (base if i == 0 else f"{base}-{i}")
        try:
            candidate.mkdir()
        except FileExistsError:
            continue
        return candidate
    raise FileExistsError(f"no free run directory name for {parent / base}")


def _describe(exc: BaseException) -> dict[str, str]:
    return {
        "type": type(exc).__name__,
        "message": str(exc),
        "traceback": "".join(traceback.format_exception(exc)),
    }


class Run:
    """Handle on a run directory while the run is going (see :func:`start_run`).

    Attributes
    ----------
    path : pathlib.Path
        The run directory.
    log : McapLogger or None
        Logger writing ``log.mcap``; ``None`` if the run was started with ``mcap=False``.
    """

    def __init__(self, path: Path, info: dict[str, Any], log: McapLogger | None) -> None:
        self.path = path
        self.log = log
        self._info = info
        self._t0 = time.monotonic()

    @property
    def experiment(self) -> str:
        """Experiment name, the first directory level under the runs root."""
        return self._info["experiment"]

    @property
    def name(self) -> str:
        """Run name, the suffix of the run directory."""
        return self._info["name"]

    @property
    def info(self) -> dict[str, Any]:
        """A copy of the current ``run.json`` content."""
        return json.loads(json.dumps(self._info))

    def artefact(self, name: str | os.PathLike) -> Path:
        """Path of artefact ``name`` inside the run directory, its parent directories created.

        Raises
        ------
        ValueError
            If ``name`` is absolute or climbs out of the run directory.
        """
        relative = Path(name)
        if relative.is_absolute() or ".." in relative.parts or not relative.parts:
            raise ValueError(f"artefact name must be a relative path inside the run: {name!r}")
        target = self.path / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        return target

    def write_metrics(self, metrics: Mapping[str, Any]) -> Path:
        """Atomically (re)write ``metrics.json``; numpy values are converted, NaN becomes null."""
        target = self.path / METRICS_JSON
        atomic_write_json(target, dict(metrics))
        return target

    def update(self, **fields: Any) -> None:
        """Add or replace top-level ``run.json`` fields, e.g. ``stage`` or a result summary.

        Raises
        ------
        ValueError
            For fields the run itself manages (:data:`RESERVED_FIELDS`).
        """
        clash = RESERVED_FIELDS.intersection(fields)
        if clash:
            raise ValueError(f"run.json fields {sorted(clash)} are managed by the run")
        self._info.update(to_jsonable(fields))
        self._save()

    def _save(self) -> None:
        atomic_write_json(self.path / RUN_JSON, self._info)

    def _finish(self, status: str, error: dict[str, str] | None) -> None:
        """Close the log, then record the final status and times in ``run.json``.

        A log that fails to close fails an otherwise completed run (and the error is raised);
        if the run is already failing, the close error is recorded next to the first one. A
        second Ctrl-C while the log is being finished still records the run as interrupted.
        """
        close_error: Exception | None = None
        try:
            if self.log is not None:
                self.log.close()
        except Exception as exc:
            close_error = exc
        except BaseException:
            self._record("interrupted", error)
            raise
        if close_error is not None and status == "completed":
            status, error = "failed", _describe(close_error)
        elif close_error is not None:
            self._info["log_error"] = _describe(close_error)
            close_error = None
        self._record(status, error)
        if close_error is not None:
            raise close_error

    def _record(self, status: str, error: dict[str, str] | None) -> None:
        if status == "completed":
            self._info["artefacts"] = _file_hashes(self.path)
        self._info["status"] = status
        self._info["end_time"] = _iso(_utc_now())
        self._info["duration_s"] = time.monotonic() - self._t0
        if error is not None:
            self._info["error"] = error
        self._save()


def _open(
    experiment: str,
    name: str,
    config_yaml: str,
    config_hash: str,
    seeds: Mapping[str, Any],
    root: Path | None,
    mcap: bool,
    metadata: Mapping[str, Any] | None,
    stage: str | None,
    artefact_format: int | None,
) -> Run:
    """Create the directory, config, ``run.json`` and log of a new run (see :func:`start_run`)."""
    started = _utc_now()
    parent = Path(root) if root is not None else default_runs_root()
    path = _make_unique_dir(
        parent / _check_component(experiment, "experiment"),
        f"{started:%Y%m%d-%H%M%S}-{_check_component(name, 'name')}",
    )
    atomic_write_text(path / CONFIG_YAML, config_yaml)
    git = git_state()
    changes = git_diff() if git["dirty"] else None
    if changes is not None:
        atomic_write_text(path / GIT_DIFF, changes["diff"])
        git = {**git, "diff": GIT_DIFF, "diff_sha256": _sha256(path / GIT_DIFF), "untracked": changes["untracked"]}
    versions = package_versions()
    host = host_info()
    info: dict[str, Any] = {
        "run_id": uuid.uuid4().hex,
        "status": "running",
        "experiment": experiment,
        "name": name,
        "stage": stage,
        "config_hash": config_hash,
        "artefact_format": artefact_format,
        "seeds": to_jsonable(dict(seeds)),
        "argv": list(sys.argv),
        "pid": os.getpid(),
        "start_time": _iso(started),
        **host,
        "versions": versions,
        "git": git,
        "metadata": to_jsonable(dict(metadata or {})),
    }
    run = Run(path, info, None)
    run._save()
    if mcap:
        try:
            run.log = McapLogger(path / LOG_MCAP)
            run.log.attach_text(CONFIG_YAML, config_yaml, "application/yaml")
            run.log.metadata(
                "run",
                {"run_id": info["run_id"], "experiment": experiment, "name": name, "stage": stage or "",
                 "config_hash": config_hash, "artefact_format": artefact_format, "start_time": info["start_time"]},
            )
            run.log.metadata("seeds", dict(seeds))
            run.log.metadata("versions", versions)
            run.log.metadata("git", git)
            run.log.metadata("host", host)
            if changes is not None:
                run.log.attach_text(GIT_DIFF, changes["diff"], "text/x-diff")
            if metadata:
                run.log.metadata("metadata", dict(metadata))
        except BaseException as exc:
            run._finish("failed", _describe(exc))
            raise
    return run


@contextmanager
def start_run(
    experiment: str,
    name: str,
    *,
    config_yaml: str,
    config_hash: str,
    seeds: Mapping[str, Any],
    root: Path | None = None,
    mcap: bool = True,
    metadata: Mapping[str, Any] | None = None,
    stage: str | None = None,
    artefact_format: int | None = None,
) -> Iterator[Run]:
    """Create a run directory, record its provenance, and yield a :class:`Run`.

    Parameters
    ----------
    experiment, name
        Directory components (letters, digits, ``._-``): the run goes to
        ``<root>/<experiment>/<UTC YYYYmmdd-HHMMSS>-<name>[-<n>]/``.
    config_yaml
        The resolved config, written verbatim to ``config.yaml`` and attached to the log.
    config_hash
        Content hash of the resolved config (for a stage: of all its inputs, see module doc).
    seeds
        Seeds used by the run (e.g. ``{"root": 1234}``).
    root
        Runs root; default :func:`default_runs_root`.
    mcap
        Open ``log.mcap`` as ``run.log``; ``False`` leaves ``run.log`` as ``None``.
    metadata
        Free-form JSON-able fields, stored under ``run.json["metadata"]`` and in the log.
    stage
        Name of the stage this run computes, for :func:`find_completed`.
    artefact_format
        Version of the layout of the artefacts the run writes (the stage cache's ``FORMAT``),
        recorded as ``artefact_format``.

    Notes
    -----
    On leaving the block ``run.json`` gets ``status`` ``"completed"``; ``"interrupted"`` on
    ``KeyboardInterrupt``; ``"failed"`` with ``error`` (type, message, traceback) on any other
    exception, which is re-raised. End time and ``duration_s`` (wall clock) are recorded and the
    log is finished in every case, so ``log.mcap`` stays readable.
    """
    run = _open(experiment, name, config_yaml, config_hash, seeds, root, mcap, metadata, stage, artefact_format)
    try:
        yield run
    except KeyboardInterrupt:
        run._finish("interrupted", None)
        raise
    except BaseException as exc:
        run._finish("failed", _describe(exc))
        raise
    run._finish("completed", None)


def _file_hashes(path: Path) -> dict[str, str]:
    """SHA-256 of every file of a run directory but ``run.json``, by relative path (POSIX)."""
    return {f.relative_to(path).as_posix(): _sha256(f)
            for f in sorted(path.rglob("*")) if f.is_file() and f.name != RUN_JSON}


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def verify_artefacts(path: str | Path) -> list[str]:
    """What no longer matches in a completed run: each file it recorded at completion (config,
    metrics, artefacts, log) that is missing or whose content hash changed; empty if all match.

    A run that recorded no hashes (an older version's) cannot be vouched for and says so.
    """
    path = Path(path)
    info = peek_run(path)
    if not info:
        return [f"{RUN_JSON} is unreadable or not a run's record"]
    recorded = info.get("artefacts")
    if not isinstance(recorded, dict):
        return ["it recorded no content hashes"]
    return _changed_files(path, recorded)


def _changed_files(path: Path, recorded: Mapping[str, str]) -> list[str]:
    """Each of the `recorded` files (name → SHA-256) of the run at `path` that is missing or changed."""
    problems = []
    for name, digest in recorded.items():
        target = path / name
        if not target.is_file():
            problems.append(f"{name} is missing")
        elif _sha256(target) != digest:
            problems.append(f"{name} has changed")
    return problems


def artefact_digest(path: str | Path) -> str:
    """One hash of what a completed run produced (its recorded artefacts and metrics; not its
    config, which the stage key covers, nor its log, which holds wall-clock times, nor the diff
    of the checkout that ran it): what a
    downstream stage's key includes, so that it is redone when its input changes."""
    recorded = peek_run(path).get("artefacts") or {}
    produced = {k: v for k, v in recorded.items() if k not in (CONFIG_YAML, LOG_MCAP, GIT_DIFF)}
    return hashlib.sha256(json.dumps(produced, sort_keys=True).encode()).hexdigest()[:16]


class RunRecordError(ValueError):
    """A run's ``run.json`` or ``metrics.json`` that is not a run's record; the message names the
    file and what is wrong."""


def peek_run(path: str | Path) -> dict[str, Any]:
    """``run.json`` of the directory at `path` as it stands, for scans over a runs folder: ``{}``
    where there is none, or it is unreadable or not an object (a scan skips such a folder; a
    command reading one run checks it with `readable_run`)."""
    try:
        info = json.loads((Path(path) / RUN_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return info if isinstance(info, dict) else {}


def _read_record(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RunRecordError(f"{path}: not valid JSON ({exc}); the run's record is damaged") from None


def load_run(path: str | Path) -> dict[str, Any]:
    """``run.json`` of the run at ``path``, with ``metrics`` (if written) and ``path`` added.

    Raises
    ------
    RunRecordError
        If run.json is not JSON, not an object or has no ISO ``start_time``, or metrics.json is
        not a JSON object.
    """
    path = Path(path)
    info = _read_record(path / RUN_JSON)
    if not isinstance(info, dict) or not isinstance(info.get("start_time"), str):
        raise RunRecordError(f"{path / RUN_JSON}: not a run's record (expected an object with a start_time)")
    try:
        _dt.datetime.fromisoformat(info["start_time"])
    except ValueError:
        raise RunRecordError(f"{path / RUN_JSON}: start_time {info['start_time']!r} is not an ISO time") from None
    metrics = path / METRICS_JSON
    if metrics.exists():
        info["metrics"] = _read_record(metrics)
        if not isinstance(info["metrics"], dict):
            raise RunRecordError(f"{metrics}: expected an object of metrics")
    info["path"] = str(path)
    return info


def readable_run(path: str | Path, *, completed: bool = False, unchecked: tuple[str, ...] = ()) -> dict[str, Any]:
    """`load_run`'s record of a run that a command is about to read, refused where it is damaged,
    before anything reads it: run.json and metrics.json as `load_run` checks them; in a run that
    completed, every file it recorded (config, metrics, artefacts, log) unchanged since
    (`verify_artefacts`); in one that did not, a config.yaml that is a YAML mapping and a log that
    is MCAP. With `completed`, a run that did not complete is refused too. Files named in
    `unchecked` are left to the caller (export reads what a cut log still holds).

    Raises
    ------
    RunRecordError
        One line naming the run, the file and what is wrong with it.
    """
    import yaml

    from .mcapread import is_mcap

    path = Path(path)
    info = load_run(path)
    status = observed_status(info)
    if completed and status != "completed":
        raise RunRecordError(f"{path}: the run is {status}, not completed (run its stage again)")
    if isinstance(info.get("artefacts"), dict):
        problems = _changed_files(path, {k: v for k, v in info["artefacts"].items() if k not in unchecked})
        if problems:
            raise RunRecordError(f"{path}: {'; '.join(problems)} since the run completed (against the SHA-256s "
                                 f"{RUN_JSON} recorded): run its stage again, or restore the file")
        return info
    config = path / CONFIG_YAML
    if config.is_file():
        try:
            parsed = yaml.safe_load(config.read_text(encoding="utf-8"))
        except (yaml.YAMLError, UnicodeDecodeError) as exc:
            raise RunRecordError(f"{config}: not YAML ({type(exc).__name__}); the run's config is damaged") from None
        if not isinstance(parsed, dict):
            raise RunRecordError(f"{config}: expected a config (a mapping); the run's config is damaged")
    log = path / LOG_MCAP
    if LOG_MCAP not in unchecked and log.is_file() and not is_mcap(log):
        raise RunRecordError(f"{log}: not an MCAP file (its first bytes are not MCAP's); the run's log is damaged")
    return info


def observed_status(info: Mapping[str, Any]) -> str | None:
    """A run's status as it stands now: the recorded one, except that a run recorded as
    ``running`` whose process on this host is gone (killed with SIGKILL, out of memory, the
    machine restarted) is ``crashed``: nothing will ever finish it.

    A run started on another host, or by a version that did not record its process, is taken
    at its word. A process id reused by a later process does not keep a dead run alive: the
    process must have started no later than the run (Linux's ``/proc``; elsewhere the id alone).
    """
    status = info.get("status")
    pid = info.get("pid")
    if status != "running" or not isinstance(pid, int) or info.get("host") != socket.gethostname():
        return status
    return status if _alive_since(pid, info.get("start_time")) else "crashed"


def _alive_since(pid: int, start_time: Any) -> bool:
    """Whether process `pid` exists and started no later than `start_time` (an ISO time)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    started = _process_start(pid)
    try:
        run_started = _dt.datetime.fromisoformat(start_time)
    except (TypeError, ValueError):
        return True
    return started is None or started <= run_started + _dt.timedelta(seconds=2)


def _process_start(pid: int) -> _dt.datetime | None:
    """When process `pid` started, from ``/proc`` (None where that cannot be read)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        ticks = int(fields[19])
        boot = next(int(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                    if line.startswith("btime "))
        return _dt.datetime.fromtimestamp(boot + ticks / os.sysconf("SC_CLK_TCK"), _dt.timezone.utc)
    except (OSError, ValueError, IndexError, StopIteration):
        return None


def _start_key(info: Mapping[str, Any], path: Path) -> tuple[_dt.datetime, str]:
    try:
        started = _dt.datetime.fromisoformat(info["start_time"])
    except (KeyError, TypeError, ValueError):
        started = _dt.datetime.min.replace(tzinfo=_dt.timezone.utc)
    return started, path.name


def find_completed(
    root: str | Path | None, experiment: str, stage: str, config_hash: str
) -> Path | None:
    """Directory of the newest completed run of ``experiment`` for ``stage`` and ``config_hash``.

    Runs that failed, were interrupted, are still running, or have an unreadable ``run.json``
    are ignored. "Newest" is by recorded start time.

    Parameters
    ----------
    root
        Runs root; ``None`` for :func:`default_runs_root`.
    experiment, stage, config_hash
        Must all equal the run's recorded values.
    """
    base = (Path(root) if root is not None else default_runs_root()) / experiment
    if not base.is_dir():
        return None
    best: tuple[tuple[_dt.datetime, str], Path] | None = None
    for candidate in base.iterdir():
        info = peek_run(candidate)
        if (
            info.get("status") != "completed"
            or info.get("stage") != stage
            or info.get("config_hash") != config_hash
        ):
            continue
        key = _start_key(info, candidate)
        if best is None or key > best[0]:
            best = (key, candidate)
    return None if best is None else best[1]
