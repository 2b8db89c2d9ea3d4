"""docs/python.md runs as written: its code, on the tiny radial budget, in a fresh folder."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "protocols"))
from budget import TINY  # noqa: E402


def test_the_python_page_runs_and_reaches(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    (code,) = re.findall(r"^```python\n(.*?)^```", (ROOT / "docs" / "python.md").read_text(), re.M | re.S)
    assert "overrides = []" in code and '"experiments/radial.yaml"' in code
    code = code.replace("overrides = []", f"overrides = {TINY!r}")
    code = code.replace('"experiments/radial.yaml"', repr(str(ROOT / "experiments" / "radial.yaml")))
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/python.md", "exec"), {})
    out = capsys.readouterr().out
    assert re.search(r"reached: (True|False), in (\d+\.\d\d|nan) s; largest deviation .* \d+\.\d mm", out), out
    assert re.search(r"^PC: mean \d+\.\d Hz$", out, re.M) and re.search(r"^DCN: mean \d+\.\d Hz$", out, re.M), out
    assert (tmp_path / "reach.png").stat().st_size > 10_000
    stages = sorted(d.name.split("-", 2)[-1] for d in (tmp_path / "runs" / "radial").iterdir())
    assert stages == ["babble", "cb", "dm"]
