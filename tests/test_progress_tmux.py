"""Progress output in a real terminal: a tmux pane of 160 × 50 runs a small `neurocb eval radial`
(every stage, a bar each), and its scrollback is read back as a user would see it.

A message written past rich's live display (the stage's "running in …" line) used to be glued to
the end of the last bar, and the display was then redrawn below it, so finished bars were shown
two or three times. Here every bar must be one whole line of its own, shown once, and every
message a line of its own.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from budget import TINY as RADIAL_TINY

ROOT = Path(__file__).resolve().parents[1]
TINY = [*RADIAL_TINY, "radial.test_repetitions=2"]
BARS = ("babbling", "training DM", "training CB", "radial test, DM", "radial test, DM+CB",
        "radial test, CB lesioned", "radial test, ideal model")
BAR_LINE = re.compile(r"^(?P<what>\S.*?)\s+━+\s+\d+/\d+\s+\d+:\d\d:\d\d\s+(\d+:\d\d:\d\d|-:--:--)$")
DONE = "neurocb-exit-status"


def _tmux(socket: str, *args: str) -> str:
    return subprocess.run(["tmux", "-L", socket, *args], capture_output=True, text=True, check=True,
                          timeout=30).stdout


def run_in_tmux(argv: list[str], socket: str, timeout_s: float = 300) -> tuple[int, list[str]]:
    """Run `argv` in a detached 160 × 50 tmux pane; its exit status and every line of the pane
    (scrollback included), once it has finished."""
    # The pane's own size, not one a test runner put in the environment.
    command = "unset COLUMNS LINES; " + " ".join(map(_quote, argv)) + f"; echo {DONE}=$?; sleep 600"
    _tmux(socket, "new-session", "-d", "-s", "t", "-x", "160", "-y", "50", "-c", str(ROOT), command)
    try:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            lines = _tmux(socket, "capture-pane", "-p", "-J", "-t", "t", "-S", "-").splitlines()
            done = [line for line in lines if line.startswith(f"{DONE}=")]
            if done:
                return int(done[-1].split("=")[1]), [line.rstrip() for line in lines if line.strip()]
            time.sleep(1)
        raise AssertionError("the command did not finish in the tmux pane:\n" + "\n".join(lines))
    finally:
        subprocess.run(["tmux", "-L", socket, "kill-server"], capture_output=True, timeout=30)


def _quote(text: str) -> str:
    return "'" + text.replace("'", "'\\''") + "'"


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("tmux") is None, reason="needs tmux (apt-get install tmux)")
def test_progress_in_a_terminal_is_one_line_per_bar_shown_once(tmp_path):
    argv = [sys.executable, "-m", "neurocb.cli", "eval", "radial", "--runs-dir", str(tmp_path / "runs"),
            "--jobs", "2", *[a for s in TINY for a in ("--set", s)]]
    code, lines = run_in_tmux(argv, f"neurocb-test-{os.getpid()}")
    text = "\n".join(lines)
    assert code == 0, text
    bar_lines = [line for line in lines if "━━━" in line and "┃" not in line and "┏" not in line
                 and "┗" not in line and "┡" not in line]
    for line in bar_lines:
        assert BAR_LINE.match(line), f"a bar with something glued to it: {line!r}\n{text}"
    shown = [BAR_LINE.match(line)["what"] for line in bar_lines]
    assert sorted(shown) == sorted(BARS), f"each stage's bar once: {shown}\n{text}"
    for stage in ("babble", "dm", "cb", "radial"):
        messages = [line for line in lines if f"{stage}: running in " in line]
        assert len(messages) == 1 and messages[0].startswith(f"{stage}: running in "), text
    assert lines.index(next(line for line in lines if line.startswith("radial: running in"))) < \
        lines.index(next(line for line in bar_lines if line.startswith("babbling")))
