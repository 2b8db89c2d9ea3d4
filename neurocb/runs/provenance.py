"""Where a run came from: package versions, git state of the code, host.

Recorded in ``run.json`` and the MCAP metadata so a result can be traced to the code and
libraries that produced it. Nothing here may make a run fail: missing packages are skipped and
a missing ``git`` (or a non-checkout install) gives ``None`` fields.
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
    "scipy",
    "pydantic",
    "mujoco",
    "opencv-python-headless",
    "hyperopt",
    "mcap",
    "neurocb",
)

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
    if _git(where, "ls-files", "--error-unmatch", "--", "__init__.py") is None:
        return unknown
    commit = _git(where, "rev-parse", "HEAD")
    status = _git(where, "status", "--porcelain")
    if commit is None:
        return unknown
    return {"commit": commit.strip(), "dirty": None if status is None else bool(status.strip())}


def host_info() -> dict[str, str]:
    """Host name, Python version and platform string of this process."""
    return {
        "host": socket.gethostname(),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
