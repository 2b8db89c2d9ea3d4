"""Bad input, as a careless or hostile user gives it: each case is one line on stderr naming what
is wrong and where, a documented exit status (2: the input; 1: the run or the machine), no
traceback, and nothing left half-made. Run through `neurocb.cli.main`, the console script itself.

Run folders damaged after the fact are in tests/protocols/test_cache.py; interrupts and kills in
tests/test_cli.py; config syntax and schema errors in tests/test_cli.py and tests/config/.
"""

from __future__ import annotations

import errno
import json
import re
import signal
import sys
from pathlib import Path

import pytest

from neurocb import cli

ROOT = Path(__file__).resolve().parents[1]
RADIAL = str(ROOT / "experiments" / "radial.yaml")
NETWORK = str(ROOT / "configs" / "network" / "cerebellum.yaml")
REACH = str(ROOT / "configs" / "robot" / "ur3_reach.yaml")
DEFORMABLE = str(ROOT / "configs" / "robot" / "ur3_deformable.yaml")


def _run(argv: list[str], capsys, monkeypatch, env: dict[str, str] | None = None) -> tuple[int, str, str]:
    """`neurocb ARGV` in this process: its exit status, stdout and stderr."""
    for k, v in (env or {}).items():
        monkeypatch.setenv(k, v)
    monkeypatch.setattr(sys, "argv", ["neurocb", *argv])
    code = 0
    handler = signal.getsignal(signal.SIGTERM)
    try:
        cli.main()
    except SystemExit as done:
        code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    finally:
        signal.signal(signal.SIGTERM, handler)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _message(err: str) -> str:
    """What stderr says once progress bars and the usage panel's frame are left out; no traceback."""
    assert "Traceback" not in err, err
    frame = set("━─│╭╮╰╯ ")
    lines = [line.strip(" │") for line in err.splitlines() if line.strip() and not set(line.strip()) <= frame]
    return " ".join(line for line in lines if "━" not in line)


BOMB = "kind: network\na: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{b}: &{b} [{', '.join([f'*{a}'] * 9)}]\n" for a, b in zip("abcdefg", "bcdefgh"))

CASES = {
    # numbers that are not numbers
    "inf speed": (["validate", RADIAL, "--set", "babble.joint_speed_deg_s=.inf"], 2,
                  r"babble\.joint_speed_deg_s: expected a finite number, got inf"),
    "nan noise": (["validate", RADIAL, "--set", "robot.sensors.noise_std_m=.nan"], 2,
                  r"robot\.sensors\.noise_std_m: expected a finite number, got nan"),
    "-inf weight": (["validate", NETWORK, "--set", "projections.MF_GC.w_init=-.inf"], 2,
                    r"projections\.MF_GC\.w_init: expected a finite number"),
    "inf timeout": (["eval", "radial", RADIAL, "--set", "reach.timeout_s=.inf"], 2,
                    r"reach\.timeout_s: expected a finite number"),
    # names the scene must define
    "camera": (["validate", REACH, "--set", "camera.name=top"], 2,
               r"camera\.name: scene 'reach' has no camera 'top' \(its cameras: overhead\)"),
    "site": (["validate", REACH, "--set", "tracking.name=tip"], 2,
             r"tracking\.name: scene 'reach' has no site 'tip' \(its sites: flange, grip, marker\)"),
    "flex": (["validate", DEFORMABLE, "--set", "tracking.name=rope"], 2,
             r"tracking\.name: scene 'deformable' has no flex 'rope'"),
    "experiment camera": (["eval", "radial", RADIAL, "--set", "robot.camera.name=top"], 2,
                          r"robot\.camera\.name: scene 'reach' has no camera"),
    # a task the arm cannot do, refused before any stage runs
    "star too large": (["eval", "radial", RADIAL, "--set", "radial.radius_m=5.0"], 1,
                       r"the 0° target \(radial\.radius_m = 5\.0\) at \[5\.313, 0\.018\] m is out of the arm's reach"),
    "centre out of reach": (["eval", "radial", RADIAL, "--set", "robot.workspace.centre_m=[1.0, 0.0]"], 1,
                            r"the centre \(robot\.workspace\.centre_m\) .* is out of the arm's reach"),
    "sweep point out of reach": (["eval", "radial", RADIAL, "--sweep", "radial.radius_m=0.07,5"], 2,
                                 r"--sweep point radial\.radius_m=5: .*out of the arm's reach"),
    # sizes
    "huge population, simulate": (["simulate", NETWORK, "--set", "populations.GC.N=1000000000"], 2,
                                  r"network 'cerebellum' would need ≈ \d+\.\d GiB \(GC: N = 1,000,000,000"),
    "huge population, experiment": (["eval", "radial", RADIAL, "--set", "cerebellum.populations.GC.N=1000000000"], 2,
                                    r"network 'cerebellum_efference' would need"),
    "huge scale": (["simulate", NETWORK, "--set", "scale=100000"], 2, r"would need ≈ .* GiB"),
    "huge sweep point": (["eval", "radial", RADIAL, "--sweep", "cerebellum.populations.GC.N=1500,1000000000"], 2,
                         r"--sweep point cerebellum\.populations\.GC\.N=1000000000: network .* would need"),
    # command-line arguments
    "unknown stage": (["eval", "radial", RADIAL, "--force", "bable"], 2, r"--force: no stage 'bable'; the stages are babble"),
    "run name with a slash": (["simulate", NETWORK, "--name", "a/b"], 2, r"--name 'a/b': expected one path component"),
    "hidden run name": (["simulate", NETWORK, "--name", ".x"], 2, r"--name '\.x': expected one path component"),
    "bad duration": (["simulate", NETWORK, "--duration", "0.5ms"], 2, r"whole number of milliseconds"),
    "bad backend": (["simulate", NETWORK, "--backend", "gpu"], 2, r"--backend: expected auto, numpy or numba, got 'gpu'"),
    "bad stage": (["train", RADIAL, "--stage", "xx"], 2, r"--stage: expected one of dm, cb, got 'xx'"),
    "zero jobs": (["eval", "radial", RADIAL, "--jobs", "0"], 2, r"--jobs"),
    "malformed sweep": (["eval", "radial", RADIAL, "--sweep", "nonsense"], 2, r"expected FIELD=V1,V2"),
    "a sweep value twice": (["eval", "radial", RADIAL, "--sweep", "seed=0,1,0"], 2,
                            r"--sweep 'seed=0,1,0': 0 given twice; each value is one point"),
    "two sweeps": (["eval", "radial", RADIAL, "--sweep", "seed=0,1", "--sweep", "reach.timeout_s=5,6"], 2,
                   r"--sweep: one field at a time, given 2 \(seed=0,1; reach\.timeout_s=5,6\)"),
    "missing experiment": (["eval", "radial", "nope.yaml"], 2, r"nope\.yaml: file not found"),
    "network given as experiment": (["eval", "radial", NETWORK], 2, r"kind: expected 'experiment', got kind 'network'"),
    "report a network": (["report", NETWORK], 2, r"kind: expected 'experiment', got kind 'network'"),
    "inspect a non-run": (["inspect", str(ROOT)], 2, r"not a run directory \(no run\.json\)"),
    "bad memory limit": (["simulate", NETWORK], 2, r"\$NEUROCB_MEMORY_LIMIT_GB = 'lots': expected a number of GiB"),
}
ENV = {"bad memory limit": {"NEUROCB_MEMORY_LIMIT_GB": "lots"}}


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_one_line_and_a_documented_status(case, tmp_path, capsys, monkeypatch):
    argv, code, pattern = CASES[case]
    got, _, err = _run([*argv, "--runs-dir", str(tmp_path / "runs")] if argv[0] in ("simulate", "eval", "train")
                       else argv, capsys, monkeypatch, ENV.get(case))
    assert got == code, err
    assert re.search(pattern, _message(err)), err
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").rglob("run.json"))


def test_an_alias_bomb_is_refused_at_once_and_long_data_is_not(tmp_path, capsys, monkeypatch):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(BOMB)
    long = tmp_path / "long.yaml"
    long.write_text(Path(NETWORK).read_text() + "notes: [" + ", ".join(["[1.0, 2.0]"] * 70_000) + "]\n")
    code, _, err = _run(["validate", str(long)], capsys, monkeypatch)
    assert code == 2 and "notes: unknown field" in _message(err) and "aliases" not in err
    code, _, err = _run(["validate", str(bomb)], capsys, monkeypatch)
    assert code == 2 and re.search(r"bomb\.yaml:\d+: \w+: more than 200,000 values repeated through aliases", _message(err))


def _environment_cases(tmp_path: Path) -> dict[str, tuple[list[str], str]]:
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    cases = {
        "runs folder is a file": (["simulate", NETWORK, "--duration", "10ms", "--runs-dir", str(afile)],
                                  r"afile/cerebellum: Not a directory \(a part of that path is a file, not a folder\)"),
        "runs folder under a file, experiment": (["babble", RADIAL, "--runs-dir", str(afile / "x")],
                                                 r"Not a directory \(a part of that path is a file"),
        "runs folder under /proc": (["simulate", NETWORK, "--duration", "10ms", "--runs-dir", "/proc/neurocb"],
                                    r"/proc/neurocb: No such file or directory$"),
        "picture into /proc": (["render", REACH, "--out", "/proc/neurocb.png"], r"could not write /proc/neurocb\.png"),
    }
    cases["runs folder under /sys"] = (["simulate", NETWORK, "--duration", "10ms", "--runs-dir", "/sys/neurocb"],
                                       r"/sys/neurocb: ")
    return cases


SYSFS_READ_ONLY = Path("/sys/kernel").is_dir() and not Path("/sys/neurocb").exists()
ENVIRONMENT = ["runs folder is a file", "runs folder under a file, experiment", "runs folder under /proc",
               "picture into /proc",
               pytest.param("runs folder under /sys", marks=pytest.mark.skipif(not SYSFS_READ_ONLY, reason="no sysfs"))]


@pytest.mark.parametrize("case", ENVIRONMENT)
def test_a_machine_that_cannot_hold_the_run_is_one_line_and_status_1(case, tmp_path, capsys, monkeypatch):
    argv, pattern = _environment_cases(tmp_path)[case]
    code, _, err = _run(argv, capsys, monkeypatch)
    assert code == 1, err
    assert re.search(r"^error: .*" + pattern, _message(err)), err


def test_a_full_disk_fails_the_stage_and_keeps_the_finished_ones(tmp_path, capsys, monkeypatch):
    """The disk fills while DM's weights are written: one line, status 1, the DM run marked failed,
    the babbling kept and reused by the next invocation."""
    from neurocb.models import dm as dm_module

    tiny = ["--set", "babble.n_targets=6", "--set", "robot.camera.mode=ideal", "--runs-dir", str(tmp_path)]
    assert _run(["babble", RADIAL, *tiny], capsys, monkeypatch)[0] == 0

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "dm.npz"))

    with monkeypatch.context() as m:
        m.setattr(dm_module.np, "savez", full)
        code, _, err = _run(["train", RADIAL, "--stage", "dm", *tiny], capsys, monkeypatch)
    assert code == 1 and "No space left on device (the disk is full: finished stages are kept" in _message(err)
    runs = [json.loads((d / "run.json").read_text()) for d in (tmp_path / "radial").iterdir() if (d / "run.json").is_file()]
    assert sorted((r["stage"], r["status"]) for r in runs) == [("babble", "completed"), ("dm", "failed")]
    code, out, err = _run(["train", RADIAL, "--stage", "dm", *tiny], capsys, monkeypatch)
    assert code == 0 and "babble: reusing" in out and "DM trained on" in out, out + err
