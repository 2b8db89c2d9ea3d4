"""`runs.atomic`: an output is replaced only when complete; a write that fails or is interrupted
leaves the previous file byte for byte, and no temporary file behind."""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.analysis import plots
from neurocb.cli.common import Terminated
from neurocb.runs.atomic import atomic_path, atomic_write_text, save_figure


@pytest.mark.parametrize("interruption", [RuntimeError("disk full"), KeyboardInterrupt(), Terminated()])
def test_a_write_that_stops_leaves_the_previous_file_and_nothing_beside_it(tmp_path, interruption):
    path = tmp_path / "export.nwb"
    path.write_bytes(b"the previous export")
    with pytest.raises(type(interruption)):
        with atomic_path(path) as tmp:
            tmp.write_bytes(b"half of the n")
            raise interruption
    assert path.read_bytes() == b"the previous export"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["export.nwb"]


def test_a_complete_write_replaces_the_file_from_a_temporary_name_with_its_suffix(tmp_path):
    path = tmp_path / "arrays.npz"
    path.write_bytes(b"old")
    with atomic_path(path) as tmp:
        assert tmp.parent == path.parent and tmp.suffix == ".npz" and tmp != path
        np.savez(tmp, x=np.arange(3))          # np.savez adds .npz unless the name has it
    with np.load(path) as data:
        np.testing.assert_array_equal(data["x"], [0, 1, 2])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arrays.npz"]
    atomic_write_text(tmp_path / "index.md", "# ü\n")
    assert (tmp_path / "index.md").read_text(encoding="utf-8") == "# ü\n"


def test_save_figure_writes_the_format_its_name_asks_for(tmp_path):
    fig = plots.series(np.arange(3), {"a": np.arange(3.0)}, "x", "y")
    assert save_figure(fig, tmp_path / "f.png") == tmp_path / "f.png"
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    save_figure(fig, tmp_path / "f.svg")
    assert b"<svg" in (tmp_path / "f.svg").read_bytes()[:400]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "f.svg"]
