"""The README's figures reproduce (docs/reproducibility.md).

Runs the shipped radial and deformable experiments at seed 0 from nothing, through the command a
user types, and compares each test stage's metrics.json with the committed reference
(tests/data/reference/, written by scripts/reference_metrics.py from the runs the README quotes):

- under the package set, Python, CPU (as LLVM names it, what Numba compiles for) and Mesa the
  reference was measured with (`spread.json`), every number is identical;
- under any other (`bash scripts/install.sh --latest` once newer releases exist, or another
  machine), each headline figure lies inside the prediction interval the reference's seeds give
  for a new draw (`headline.outside_band`: a change of package may move an experiment about as
  much as a change of seed, no more), and the claims the README makes of it still hold.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import os
import platform
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from neurocb.analysis.headline import headline, outside_band
from neurocb.runs.provenance import cpu_info, mesa_version

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "reference"
TASKS = ("radial", "deformable")


def reference() -> dict:
    path = REFERENCE / "spread.json"
    if not path.is_file():
        pytest.fail(f"{path} is missing: regenerate it with scripts/reference_metrics.py (docs/reproducibility.md)")
    return json.loads(path.read_text())


def _installed(name: str) -> str | None:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


def what_differs(spread: dict) -> list[str]:
    """What of this machine and environment is not the reference's: packages, Python, CPU, Mesa."""
    out = [f"{name} {_installed(name)} (reference {v})" for name, v in spread["versions"].items()
           if name != "neurocb" and _installed(name) != v]
    here = {"python": platform.python_version(), "cpu_llvm": cpu_info()["llvm_name"], "mesa": mesa_version()}
    out += [f"{k} {v} (reference {spread[k]})" for k, v in here.items() if v != spread[k]]
    return out


def claims(task: str, f: dict) -> list[str]:
    """The README's claims about seed 0, each that fails as one line."""
    out = []
    if task == "radial":
        dmcb, lesion, dm = (f[f"{c}.max_deviation_m"] for c in ("DM+CB", "CB lesioned", "DM"))
        if not dmcb <= 0.75 * lesion:
            out.append(f"DM + CB ({dmcb * 1e3:.1f} mm) is not ≥ 25 % straighter than its lesion ({lesion * 1e3:.1f} mm)")
        if not dmcb < dm:
            out.append(f"DM + CB ({dmcb * 1e3:.1f} mm) is not straighter than DM alone ({dm * 1e3:.1f} mm)")
    else:
        if not f["DM+CB.reached"] >= 9:
            out.append(f"DM + CB reaches {f['DM+CB.reached']:.0f} of 10 targets, not ≥ 9")
        if not f["DM+CB.final_error_m"] < 4e-3:
            out.append(f"DM + CB's mean final error is {f['DM+CB.final_error_m'] * 1e3:.1f} mm, not < 4 mm")
    return out


def differences(a, b, where: str = "") -> list[str]:
    """Where two JSON values differ (null for null, ints against floats of the same value count)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = [f"{where}.{k}: only in one" for k in sorted(a.keys() ^ b.keys())]
        for k in sorted(a.keys() & b.keys()):
            out += differences(a[k], b[k], f"{where}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items against {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{where}[{i}]")]
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return []
    return [] if a == b and type(a) is type(b) else [f"{where}: {a!r} against {b!r}"]


def run_experiment(task: str, runs: Path) -> dict:
    env = {**os.environ, "NEUROCB_RUNS_DIR": str(runs)}
    done = subprocess.run([sys.executable, "-m", "neurocb.cli", "eval", task], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    (metrics,) = sorted(runs.glob(f"{task}/*-{task}/metrics.json"))
    return json.loads(metrics.read_text())


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_shipped_experiment_reproduces_the_reference(task, tmp_path):
    spread = reference()
    got = run_experiment(task, tmp_path)
    ref = json.loads((REFERENCE / f"{task}.json").read_text())
    other = what_differs(spread)
    figures = headline(task, got)
    if not other:
        diff = differences(got, ref)
        assert not diff, (f"{task}: seed 0 under the reference's package set and machine differs from "
                          f"tests/data/reference/{task}.json (made at commit {spread['git'][:10]}; a change of "
                          f"code since is the other cause) in {len(diff)} places:\n" + "\n".join(diff[:20]))
    else:
        far = outside_band(figures, spread["tasks"][task]["spread"])
        assert not far, (f"{task} under {'; '.join(other)} moved beyond the seeds' spread:\n" + "\n".join(far))
    broken = claims(task, figures)
    assert not broken, f"{task}: the README's claims of seed 0 no longer hold:\n" + "\n".join(broken)


def test_the_reference_describes_its_files_and_the_lock():
    """spread.json's seed 0 is the committed files' (headline figures), the README's claims hold of
    them, and its package versions are uv.lock's pins for its Python (so that a `uv lock` that moves
    a pin without new reference runs is caught here, not by a test that silently turns to the band)."""
    spread = reference()
    for task in TASKS:
        figures = headline(task, json.loads((REFERENCE / f"{task}.json").read_text()))
        stored = {k: (math.nan if v is None else v) for k, v in spread["tasks"][task]["per_seed"]["0"].items()}
        assert figures == pytest.approx(stored, nan_ok=True)
        assert claims(task, figures) == []
    locked: dict[str, set[str]] = {}
    for pkg in tomllib.loads((ROOT / "uv.lock").read_text())["package"]:
        locked.setdefault(pkg["name"], set()).add(pkg["version"])
    norm = lambda n: n.lower().replace("_", "-").replace(".", "-")  # noqa: E731 (PEP 503 names)
    locked = {norm(k): v for k, v in locked.items()}
    stale = [f"{name} {v} (uv.lock: {', '.join(sorted(locked.get(norm(name), {'none'})))})"
             for name, v in spread["versions"].items() if name != "neurocb" and v not in locked.get(norm(name), set())]
    assert not stale, "tests/data/reference/ was not measured under uv.lock's versions: " + "; ".join(stale)


def test_differences_sees_what_json_equality_would_miss_or_invent():
    nan = float("nan")
    assert differences({"a": [1.0, nan, None]}, {"a": [1.0, nan, None]}) == []
    assert differences({"a": [1.0, 2.0]}, {"a": [1.0, 2.5]}) == [".a[1]: 2.0 against 2.5"]
    assert differences({"a": 1}, {"b": 1}) == [".a: only in one", ".b: only in one"]
    assert differences({"n": 1}, {"n": 1.0}) != [], "an int written as a float is a change of the file"


def test_claims_fail_where_the_readme_would_be_wrong():
    radial = {"DM+CB.max_deviation_m": 0.008, "CB lesioned.max_deviation_m": 0.010, "DM.max_deviation_m": 0.007}
    assert len(claims("radial", radial)) == 2
    assert claims("deformable", {"DM+CB.reached": 9.0, "DM+CB.final_error_m": 0.0039}) == []
    assert len(claims("deformable", {"DM+CB.reached": 8.0, "DM+CB.final_error_m": 0.005})) == 2
