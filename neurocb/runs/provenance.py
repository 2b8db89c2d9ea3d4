"""Where a run came from: package versions, git state of the code (and its diff when the
checkout is dirty), host and CPU.

Recorded in ``run.json`` and the MCAP metadata so a result can be traced to the code and
libraries that produced it; the CPU model and core count because the timing metrics depend on
them. Nothing here may make a run fail: missing packages are skipped and a missing ``git`` (or a
non-checkout install) gives ``None`` fields.
"""

from __future__ import annotations

import os
import platform
import socket
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGES = (
    "numpy",
    "numba",
    "scipy",
    "pydantic",
    "pyyaml",
    "mujoco",
    "opencv-python-headless",
    "hyperopt",
    "lightgbm",
    "scikit-learn",
    "mcap",
    "zstandard",
    "matplotlib",
    "typer",
    "rich",
    "neurocb",
)
"""Distributions whose version ``run.json`` records: every runtime dependency (numba is the
backend that ran the networks, lightgbm the optimiser's ATPE, zstandard the log's compression)."""

_PACKAGE_DIR = Path(__file__).resolve().parents[1]


def package_versions(names: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """Installed version of each distribution in ``names``; uninstalled ones are left out."""
    versions = {}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return versions


def _git(cwd: Path, *args: str) -> str | None:
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0", "LC_ALL": "C"}
    try:
        done = subprocess.run(
            ["git", "-C", str(cwd), *args],
            capture_output=True,
            text=True,
            timeout=10,
            env=env,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout if done.returncode == 0 else None


def git_state(package_dir: Path | None = None) -> dict[str, object]:
    """Commit and dirty flag of the git checkout that holds the neurocb package.

    Parameters
    ----------
    package_dir
        Directory of the package to trace; defaults to the installed ``neurocb`` directory.

    Returns
    -------
    dict
        ``{"commit": str | None, "dirty": bool | None}``. Both are ``None`` when git is missing,
        the directory is not in a checkout, or the checkout does not track the package (e.g. a
        site-packages inside some unrelated repository). ``dirty`` counts modified, staged and
        untracked (not ignored) files of the whole checkout.
    """
    where = Path(package_dir) if package_dir is not None else _PACKAGE_DIR
    unknown = {"commit": None, "dirty": None}
    if not _tracked(where):
        return unknown
    commit = _git(where, "rev-parse", "HEAD")
    status = _git(where, "status", "--porcelain")
    if commit is None:
        return unknown
    return {"commit": commit.strip(), "dirty": None if status is None else bool(status.strip())}


def _tracked(where: Path) -> bool:
    """Whether `where` is a package directory a git checkout tracks (not merely a folder inside
    some unrelated repository)."""
    return _git(where, "ls-files", "--error-unmatch", "--", "__init__.py") is not None


def git_diff(package_dir: Path | None = None) -> dict[str, object] | None:
    """What a dirty checkout changed: ``{"diff": text, "untracked": [paths]}``.

    ``diff`` is ``git diff HEAD`` (staged and unstaged changes of tracked files, binary files
    included as git's binary patches) of the whole checkout that holds the package; ``untracked``
    lists the untracked, not ignored files (their content is not recorded). ``None`` where
    :func:`git_state` knows no checkout.
    """
    where = Path(package_dir) if package_dir is not None else _PACKAGE_DIR
    if not _tracked(where):
        return None
    diff = _git(where, "diff", "HEAD", "--binary")
    untracked = _git(where, "ls-files", "--others", "--exclude-standard", "--full-name", ":/")
    if diff is None or untracked is None:
        return None
    return {"diff": diff, "untracked": untracked.splitlines()}


def cpu_info() -> dict[str, object]:
    """The CPU the run's timings come from: ``model`` (``/proc/cpuinfo``'s model name, else
    ``platform.processor()``; None if neither says), ``logical_cores`` (``os.cpu_count()``) and
    ``usable_cores`` (those this process may run on)."""
    model = None
    try:
        for line in Path("/proc/cpuinfo").read_text(errors="replace").splitlines():
            if line.lower().startswith(("model name", "hardware", "cpu model")) and ":" in line:
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    model = model or platform.processor() or None
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    return {"model": model, "llvm_name": _llvm_cpu_name(), "logical_cores": os.cpu_count(), "usable_cores": usable}


def _llvm_cpu_name() -> str | None:
    """The CPU's micro-architecture as LLVM names it (e.g. ``znver3``): what Numba compiles for,
    finer than the model name, and so part of what makes two runs' floats identical."""
    try:
        from llvmlite import binding

        return str(binding.get_host_cpu_name())
    except Exception:  # noqa: BLE001 (llvmlite absent or unable to say: the run goes on)
        return None


def mesa_version() -> str | None:
    """The Debian package version of the Mesa drivers MuJoCo's headless camera renders with
    (``libgl1-mesa-dri``), where dpkg knows it: the camera's pixels, and so every closed-loop
    number, depend on it."""
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libgl1-mesa-dri"], capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def host_info() -> dict[str, object]:
    """Host name, Python version, platform string, CPU (:func:`cpu_info`) and Mesa (:func:`mesa_version`) of this process."""
    return {
        "host": socket.gethostname(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu": cpu_info(),
        "mesa": mesa_version(),
    }
