"""Bad input, as a careless or hostile user gives it: each case is one line on stderr naming what
is wrong and where, a documented exit status (2: the input; 1: the run or the machine), no
traceback, and nothing left half-made. Run through `neurocb.cli.main`, the console script itself.

Here: values, names and types every schema must refuse (`CASES`); files that would hang or
exhaust the reader (`FILES`: include and extends bombs, special files, nesting) and overlays; runs
damaged after they completed, read by inspect, plot and export (`DAMAGES`); studies resumed from
a damaged trial log. Each has its control: the same command on the undamaged input runs.
The stage cache on damaged run folders is in tests/protocols/test_cache.py; interrupts and kills
in tests/test_cli.py; config syntax and schema errors also in tests/test_cli.py and tests/config/.
"""

from __future__ import annotations

import errno
import os
import json
import re
import shutil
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


# ------------------------------------------------------------------------------------------------
# Round two (issue 26): values every schema once took that no run can, types converted silently,
# names the run directory cannot hold, the commands that must refuse a task not theirs.

ADAPT = str(ROOT / "experiments" / "adapt.yaml")
DEFORMABLE_EXP = str(ROOT / "experiments" / "deformable.yaml")
_EXPECTED_NAME = r"expected one path component of letters, digits, '\.', '_' or '-', starting with a letter or digit"
_EXPECTED_ELEMENT = r"expected a name of letters, digits, '_', '\+' or '-', starting with a letter"
_POP = "{a: 0.02, b: 0.2, c: -65.0, d: 8.0, N: 1}"

MORE = {
    # names: one rule for the run directory and the schemas (neurocb.names)
    "experiment named ..": (["validate", RADIAL, "--set", "name=.."], 2, r"<--set>: name: " + _EXPECTED_NAME + r".*got '\.\.'"),
    "hidden experiment name": (["validate", RADIAL, "--set", "name=.x"], 2, r"name: " + _EXPECTED_NAME),
    "experiment name like an option": (["validate", RADIAL, "--set", "name=-x"], 2, r"name: " + _EXPECTED_NAME),
    "experiment name from _": (["validate", RADIAL, "--set", "name=_x"], 2, r"name: " + _EXPECTED_NAME),
    "experiment name with a slash": (["validate", RADIAL, "--set", "name=a/b"], 2, r"name: " + _EXPECTED_NAME),
    "experiment name with a space": (["validate", RADIAL, "--set", "name=a b"], 2, r"name: " + _EXPECTED_NAME),
    "experiment name of 101 characters": (["validate", RADIAL, "--set", "name=" + "a" * 101], 2, r"at most 100 characters"),
    "network named a/b in an experiment": (["validate", RADIAL, "--set", "cerebellum.name=a/b"], 2,
                                           r"cerebellum\.name: " + _EXPECTED_NAME),
    "DM network named ..": (["validate", RADIAL, "--set", "dm.network.name=.."], 2, r"dm\.network\.name: " + _EXPECTED_NAME),
    "network named ..": (["validate", NETWORK, "--set", "name=.."], 2, r"name: " + _EXPECTED_NAME),
    "population named A.B": (["validate", NETWORK, "--set", "populations={A.B: " + _POP + "}"], 2,
                             r"populations\.A\.B: " + _EXPECTED_ELEMENT),
    "population named x/y": (["validate", NETWORK, "--set", "populations={x/y: " + _POP + "}"], 2,
                             r"populations\.x/y: " + _EXPECTED_ELEMENT),
    "population named from a digit": (["validate", NETWORK, "--set", "populations={1x: " + _POP + "}"], 2,
                                      r"populations\.1x: " + _EXPECTED_ELEMENT),
    "projection named a=b": (["validate", NETWORK, "--set", "projections={a=b: {pre: MF, post: GC, kind: a2a, "
                              "value: 1.0, w_init: 1.0}}"], 2, r"expected 'path=value'|" + _EXPECTED_ELEMENT),
    "assembly named a.b": (["validate", NETWORK, "--set", "populations.MF.assemblies={a.b: 40}"], 2,
                           r"populations\.MF\.assemblies\.a\.b: " + _EXPECTED_ELEMENT),
    "simulate --name ..": (["simulate", NETWORK, "--name", ".."], 2, r"--name '\.\.': " + _EXPECTED_NAME),
    "simulate --name with a space": (["simulate", NETWORK, "--name", "a b"], 2, r"--name 'a b': " + _EXPECTED_NAME),
    "simulate --name of 101 characters": (["simulate", NETWORK, "--name", "a" * 101], 2, r"at most 100 characters"),
    # types: strictly, no value of another type converted
    "true for an integer": (["validate", RADIAL, "--set", "seed=true"], 2, r"seed: expected an integer, got true"),
    "a string for an integer": (["validate", RADIAL, "--set", "seed='3'"], 2, r"seed: expected an integer, got '3'"),
    "a fraction for an integer": (["validate", RADIAL, "--set", "seed=1.5"], 2, r"seed: expected an integer, got 1\.5"),
    "true for a number": (["validate", RADIAL, "--set", "reach.timeout_s=true"], 2,
                          r"reach\.timeout_s: expected a number, got true"),
    "a string for a number": (["validate", RADIAL, "--set", "reach.timeout_s='5'"], 2,
                              r"reach\.timeout_s: expected a number, got '5'"),
    "1 for a flag": (["validate", RADIAL, "--set", "radial.lesion_control=1"], 2,
                     r"radial\.lesion_control: expected true or false, got 1"),
    "a string for a flag": (["validate", RADIAL, "--set", "radial.lesion_control='true'"], 2,
                            r"radial\.lesion_control: expected true or false, got 'true'"),
    "a list for a number": (["validate", RADIAL, "--set", "radial.radius_m=[0.07]"], 2, r"radial\.radius_m: expected a number"),
    "a mapping for a number": (["validate", RADIAL, "--set", "radial.radius_m={a: 1}"], 2, r"radial\.radius_m: expected a number"),
    "null for a number": (["validate", RADIAL, "--set", "radial.radius_m=null"], 2, r"radial\.radius_m: expected a number"),
    "a string for a pair": (["validate", RADIAL, "--set", "robot.workspace.centre_m=x"], 2, r"robot\.workspace\.centre_m: expected a list"),
    "a pair of one": (["validate", RADIAL, "--set", "robot.workspace.centre_m=[0.3]"], 2, r"robot\.workspace\.centre_m"),
    "a flag in a pair": (["validate", RADIAL, "--set", "robot.workspace.centre_m=[0.3, true]"], 2,
                         r"robot\.workspace\.centre_m\.1: expected a number, got true"),
    "a number for a name": (["validate", RADIAL, "--set", "name=123"], 2, r"name: expected a string, got 123"),
    "a number for a control law": (["validate", RADIAL, "--set", "cb.control_law=1"], 2,
                                   r"cb\.control_law: expected 'smith' or 'paper', got 1"),
    "unknown control law": (["validate", RADIAL, "--set", "cb.control_law=pid"], 2, r"cb\.control_law: expected 'smith' or 'paper'"),
    "unknown camera mode": (["validate", RADIAL, "--set", "robot.camera.mode=lidar"], 2, r"robot\.camera\.mode: expected 'render' or 'ideal'"),
    "unknown perturbation": (["validate", ADAPT, "--set", "adapt.perturbation.kind=mirror"], 2,
                             r"adapt\.perturbation\.kind: expected 'none', 'rotation' or 'pose_rotation'"),
    "a rotation past 90°": (["validate", ADAPT, "--set", "adapt.perturbation.degrees=120"], 2,
                            r"adapt\.perturbation\.degrees: expected a value <= 90"),
    "one perturbation pass": (["validate", ADAPT, "--set", "adapt.perturbation_passes=1"], 2,
                              r"adapt\.perturbation_passes: expected a value >= 2"),
    "a lesion twice": (["validate", RADIAL, "--set", "radial.cell_lesions=[golgi, golgi]"], 2,
                       r"radial\.cell_lesions: a lesion is listed twice"),
    "an unknown lesion": (["validate", RADIAL, "--set", "radial.cell_lesions=[purkinje]"], 2, r"radial\.cell_lesions\.0: expected"),
    "gating an unknown projection": (["validate", RADIAL, "--set", "cb.gated=[XX_YY]"], 2,
                                     r"cb\.gated\.0: unknown projection 'XX_YY' of the cerebellum"),
    "no directions": (["validate", RADIAL, "--set", "radial.directions=0"], 2, r"radial\.directions: expected a value > 0"),
    "a negative radius": (["validate", RADIAL, "--set", "radial.radius_m=-0.07"], 2, r"radial\.radius_m: expected a value > 0"),
    "no test repetitions": (["validate", RADIAL, "--set", "radial.test_repetitions=0"], 2, r"radial\.test_repetitions: expected a value > 0"),
    "a negative seed": (["validate", RADIAL, "--set", "seed=-1"], 2, r"seed: expected a value >= 0"),
    "an empty population": (["validate", NETWORK, "--set", "populations.GC.N=0"], 2, r"populations\.GC\.N: expected a value > 0"),
    "a negative noise": (["validate", RADIAL, "--set", "robot.sensors.noise_std_m=-1.0"], 2, r"robot\.sensors\.noise_std_m: expected a value >= 0"),
    "a zero physics step": (["validate", REACH, "--set", "physics.timestep_ms=0"], 2, r"physics\.timestep_ms: expected a value > 0"),
    "a 20 ms physics step": (["validate", REACH, "--set", "physics.timestep_ms=20"], 2, r"physics\.timestep_ms: expected a value <= 10"),
    "a negative dead time": (["validate", RADIAL, "--set", "robot.sensors.dead_time_cycles=-1"], 2,
                             r"robot\.sensors\.dead_time_cycles: expected a value >= 0"),
    "no velocity frames": (["validate", RADIAL, "--set", "robot.sensors.velocity_frames=0"], 2,
                           r"robot\.sensors\.velocity_frames: expected a value >= 1"),
    "unknown scene": (["validate", REACH, "--set", "scene=kitchen"], 2, r"scene: expected 'reach' or 'deformable'"),
    "unknown field at the top": (["validate", RADIAL, "--set", "sede=1"], 2, r"sede: unknown field, did you mean 'seed'\?"),
    "unknown field in a section": (["validate", RADIAL, "--set", "reach.tolerence_m=0.003"], 2,
                                   r"reach\.tolerence_m: unknown field, did you mean 'tolerance_m'\?"),
    "an override with no =": (["validate", RADIAL, "--set", "seed"], 2, r"expected 'path=value', got 'seed' \(no '='\)"),
    "an override with an empty segment": (["validate", RADIAL, "--set", "reach..timeout_s=5"], 2, r"empty path segment"),
    "an override into a number": (["validate", RADIAL, "--set", "seed.x=5"], 2, r"cannot set 'x': seed is 0, not a mapping"),
    "an override past a list": (["validate", RADIAL, "--set", "robot.workspace.centre_m.5=1.0"], 2, r"index 5 out of range"),
    "an override with bad YAML": (["validate", RADIAL, "--set", "seed=[1, 2"], 2, r"seed: invalid value '\[1, 2'"),
    "an override nested 100 deep": (["validate", RADIAL, "--set", "x=" + "[" * 100 + "]" * 100], 2, r"x: nested more than 64 levels deep"),
    "an override nested 5000 deep": (["validate", RADIAL, "--set", "x=" + "[" * 5000 + "]" * 5000], 2, r"x: nested more than 64 levels deep"),
    "a date for a name": (["validate", RADIAL, "--set", "cerebellum.populations.MF.a=2024-05-01"], 2,
                          r"cerebellum\.populations\.MF\.a: expected a number, got '2024-05-01'"),
    "binary for a number": (["validate", RADIAL, "--set", "seed=!!binary aGk="], 2, r"seed: expected an integer"),
    "an unknown tag in an override": (["validate", RADIAL, "--set", "seed=!secret 3"], 2, r"seed: unknown tag '!secret'"),
    # limits a run has, which validate now knows
    "a dead time of 1000 cycles": (["validate", RADIAL, "--set", "robot.sensors.dead_time_cycles=1000"], 2,
                                   r"robot\.sensors\.dead_time_cycles: the loop's latency is 1003 cycles .* designed for at most 30"),
    "a command delay of 100 cycles": (["validate", RADIAL, "--set", "robot.sensors.command_delay_cycles=100"], 2,
                                      r"robot\.sensors\.dead_time_cycles: the loop's latency is \d+ cycles"),
    "a delay of 10^8 ms in a network": (["validate", NETWORK, "--set", "projections.PC_DCN.delay_ms=100000000"], 2,
                                        r"projections\.PC_DCN\.delay_ms: network 'cerebellum' would need .*PC_DCN: a delay of "
                                        r"100,000,000 ms keeps .* of spike history"),
    "a delay of 10^8 ms in an experiment": (["validate", RADIAL, "--set", "cerebellum.projections.PC_DCN.delay_ms=100000000"], 2,
                                            r"cerebellum\.projections\.PC_DCN\.delay_ms: network .* would need"),
    "a delay of 10^8 ms, simulate": (["simulate", NETWORK, "--set", "projections.PC_DCN.delay_ms=100000000"], 2,
                                     r"would need .* of spike history"),
    "a tolerance of 10 m": (["validate", RADIAL, "--set", "reach.tolerance_m=10"], 2,
                            r"reach\.tolerance_m: a tolerance of 10 m counts a reach as done before it moves: .*radial\.radius_m = 0\.07"),
    "a tolerance of the radius": (["validate", RADIAL, "--set", "reach.tolerance_m=0.07"], 2, r"reach\.tolerance_m: a tolerance of 0\.07 m"),
    "a tolerance of 10 m, eval": (["eval", "radial", RADIAL, "--set", "reach.tolerance_m=10"], 2, r"reach\.tolerance_m: a tolerance of 10 m"),
    "a deformable tolerance past the spacing": (["validate", DEFORMABLE_EXP, "--set", "reach.tolerance_m=0.03"], 2,
                                                r"reach\.tolerance_m: .*deformable\.min_spacing_m"),
    "a timeout of 1 ms": (["validate", RADIAL, "--set", "reach.timeout_s=0.001"], 2,
                          r"reach\.timeout_s: a reach of 0\.001 s ends before a command's effect is seen and corrected"),
    "a timeout of 1 ms, eval": (["eval", "radial", RADIAL, "--set", "reach.timeout_s=0.001"], 2, r"reach\.timeout_s: a reach of 0\.001 s"),
    "a settle of 10^8 ms": (["validate", REACH, "--set", "physics.settle_ms=100000000"], 2,
                            r"physics\.settle_ms: expected a value <= 60000"),
    "a settle of 10^8 ms in an experiment": (["validate", RADIAL, "--set", "robot.physics.settle_ms=100000000"], 2,
                                             r"robot\.physics\.settle_ms: expected a value <= 60000"),
    # command-line values
    "a duration of 10^20 s": (["simulate", NETWORK, "--duration", "99999999999999999999s"], 2, r"at most 86400s \(24 h of model time\) per run"),
    "a duration of 25 h": (["simulate", NETWORK, "--duration", "90000s"], 2, r"at most 86400s"),
    "a duration in exponent form": (["simulate", NETWORK, "--duration", "1e9s"], 2, r"expected a duration like 10s or 500ms"),
    "a duration in words": (["simulate", NETWORK, "--duration", "ten seconds"], 2, r"expected a duration like 10s or 500ms"),
    "a zero duration": (["simulate", NETWORK, "--duration", "0s"], 2, r"whole number of milliseconds ≥ 1"),
    "negative jobs": (["eval", "radial", RADIAL, "--jobs", "-1"], 2, r"--jobs"),
    "a sweep of one value written twice": (["eval", "radial", RADIAL, "--sweep", "seed=0,0"], 2, r"0 given twice"),
    "a sweep with no values": (["eval", "radial", RADIAL, "--sweep", "seed="], 2, r"expected FIELD=V1,V2"),
    "a sweep with no field": (["eval", "radial", RADIAL, "--sweep", "=1,2"], 2, r"expected FIELD=V1,V2"),
    "forcing two unknown stages": (["eval", "radial", RADIAL, "--force", "x", "--force", "y"], 2, r"--force: no stage 'x', 'y'"),
    "eval deformable on a radial experiment": (["eval", "deformable", RADIAL], 2,
                                               r"radial\.yaml: task: radial; eval deformable runs an experiment with task: deformable"),
    "eval adapt on a radial experiment": (["eval", "adapt", RADIAL], 2, r"task: radial; eval adapt runs an experiment with task: adapt"),
    "eval radial on a deformable experiment": (["eval", "radial", DEFORMABLE_EXP], 2,
                                               r"task: deformable; eval radial runs an experiment with task: radial"),
    "a picture with no suffix": (["render", REACH, "--out", "snapshot"], 2, r"--out snapshot: expected a picture's file name ending in \.png"),
    "a picture as text": (["render", REACH, "--out", "snapshot.txt"], 2, r"--out snapshot\.txt: expected a picture's file name"),
    "a picture into a folder": (["render", REACH, "--out", str(ROOT)], 2, r"--out .*: a folder; give a file name"),
    "export to an unknown format": (["export", NETWORK, "--to", "hdf5"], 2, r"--to 'hdf5': expected one of"),
    "export a non-run to NWB": (["export", str(ROOT), "--to", "nwb", "--out", "x.nwb"], 2, r"not a run directory \(no run\.json\)"),
    "optimise an unknown layer": (["optimise", RADIAL, "--layer", "io"], 2, r"io"),
    "optimise with no trials": (["optimise", RADIAL, "--layer", "mf", "--trials", "0"], 2, r"--trials"),
    "plot a non-run": (["plot", str(ROOT / "configs")], 2, r"log\.mcap"),
}
CASES.update(MORE)


def _chain(tmp_path: Path, key: str, times: int, links: int = 24) -> Path:
    """`links` files, each including (`key` = include) or extending (`key` = extends) the next
    `times` times: 2^24 reads for a doubling chain of 24."""
    for i in range(links):
        last = i == links - 1
        if last:
            text = "x: 1\n"
        elif key == "include":
            text = "kind: network\n" + "".join(f"a{j}: !include f{i + 1}.yaml\n" for j in range(times))
        else:
            text = "kind: network\nextends: [" + ", ".join([f"f{i + 1}.yaml"] * times) + "]\n"
        (tmp_path / f"f{i}.yaml").write_text(text)
    return tmp_path / "f0.yaml"


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def _fifo(tmp_path: Path) -> Path:
    os.mkfifo(tmp_path / "pipe")
    return _write(tmp_path, "c.yaml", "kind: network\na: !include pipe\n")


NET_TEXT = Path(NETWORK).read_text()
FILES = {
    # include and extends bombs, special files, nesting: bounded in config.reader
    "include doubling chain": (lambda t: _chain(t, "include", 2), r"more than 256 files read through !include and extends"),
    "extends doubling chain": (lambda t: _chain(t, "extends", 2), r"more than 256 files read through !include and extends"),
    "include tripling chain": (lambda t: _chain(t, "include", 3, 8), r"more than 256 files read"),
    "include /dev/zero": (lambda t: _write(t, "c.yaml", "kind: network\na: !include /dev/zero\n"),
                          r"c\.yaml:2: a: /dev/zero is a device, pipe or socket, not a regular file"),
    "extends /dev/zero": (lambda t: _write(t, "c.yaml", "extends: /dev/zero\n"),
                          r"c\.yaml:1: extends: /dev/zero is a device, pipe or socket, not a regular file"),
    "include /dev/null": (lambda t: _write(t, "c.yaml", "kind: network\na: !include /dev/null\n"), r"/dev/null is a device"),
    "include a pipe": (_fifo, r"c\.yaml:2: a: .*pipe is a device, pipe or socket, not a regular file"),
    "include a folder": (lambda t: _write(t, "c.yaml", "kind: network\na: !include .\n"), r"c\.yaml:2: a: .* is a folder, not a regular file"),
    "validate a folder": (lambda t: t, r"is a folder, not a regular file"),
    "validate /dev/zero": (lambda t: Path("/dev/zero"), r"/dev/zero is a device, pipe or socket"),
    "a file over 16 MiB": (lambda t: _write(t, "big.yaml", "kind: network\n#" + "x" * (17 * 2**20) + "\n"),
                           r"more than 16 MiB read through !include and extends \(reading .*big\.yaml\)"),
    "includes over 16 MiB together": (
        lambda t: (_write(t, "part.yaml", "#" + "x" * (6 * 2**20) + "\nx: 1\n"),
                   _write(t, "c.yaml", "kind: network\n" + "".join(f"a{j}: !include part.yaml\n" for j in range(3))))[1],
        r"more than 16 MiB read"),
    "nested 70 deep": (lambda t: _write(t, "c.yaml", "kind: network\nx: " + "[" * 70 + "]" * 70 + "\n"),
                       r"c\.yaml:2: x: nested more than 64 levels deep"),
    "nested 5000 deep": (lambda t: _write(t, "c.yaml", "kind: network\nx: " + "[" * 5000 + "]" * 5000 + "\n"),
                         r"c\.yaml: nested more than 64 levels deep"),
    "mappings nested 70 deep": (lambda t: _write(t, "c.yaml", "kind: network\nx: " + "{a: " * 70 + "1" + "}" * 70 + "\n"),
                                r"nested more than 64 levels deep"),
    "an include cycle": (lambda t: (_write(t, "b.yaml", "a: !include c.yaml\n"),
                                    _write(t, "c.yaml", "kind: network\nb: !include b.yaml\n"))[1], r"include cycle: .*c\.yaml -> .*b\.yaml -> .*c\.yaml"),
    "an extends cycle": (lambda t: _write(t, "c.yaml", "kind: network\nextends: c.yaml\n"), r"include cycle"),
    "an include of nothing": (lambda t: _write(t, "c.yaml", "kind: network\na: !include\n"), r"a: !include expects a file path"),
    "an include of a missing file": (lambda t: _write(t, "c.yaml", "kind: network\na: !include nope.yaml\n"),
                                     r"c\.yaml:2: a: file not found: .*nope\.yaml"),
    "extends a number": (lambda t: _write(t, "c.yaml", "kind: network\nextends: 3\n"), r"extends: expected a file path"),
    "an unknown tag": (lambda t: _write(t, "c.yaml", NET_TEXT + "notes: !python/object 3\n"),
                       r"c\.yaml:\d+: notes: unknown tag '!python/object' \(only !include and !replace are known\)"),
    "a !replace on a number": (lambda t: _write(t, "c.yaml", NET_TEXT.replace("seed: 0", "seed: !replace 0")),
                               r"!replace applies to a mapping"),
    "a recursive alias": (lambda t: _write(t, "c.yaml", "kind: network\na: &x [*x]\n"), r"c\.yaml:2: a\.0: recursive alias"),
    "a merge key of a number": (lambda t: _write(t, "c.yaml", "kind: network\na: {<<: 3}\n"), r"'<<' expects a mapping"),
    "a key that is a list": (lambda t: _write(t, "c.yaml", "kind: network\n[1, 2]: 3\n"), r"keys must be strings, got a mapping or list"),
    "a key that is a number": (lambda t: _write(t, "c.yaml", "kind: network\n3: 3\n"), r"keys must be strings, got 3 \(quote it\)"),
    "a duplicate key": (lambda t: _write(t, "c.yaml", NET_TEXT + "seed: 4\n"), r"seed: duplicate key \(first defined on line \d+\)"),
    "not UTF-8": (lambda t: _write(t, "c.yaml", b"kind: network\nname: \xff\xfe\n"), r"c\.yaml: not a UTF-8 text file"),
    "random bytes": (lambda t: _write(t, "c.yaml", bytes(range(256)) * 8), r"c\.yaml: not a UTF-8 text file"),
    "a tab for indentation": (lambda t: _write(t, "c.yaml", "kind: network\npopulations:\n\tGC: 1\n"), r"invalid YAML"),
    "an unclosed bracket": (lambda t: _write(t, "c.yaml", "kind: network\nx: [1, 2\n"), r"c\.yaml:\d: invalid YAML: expected ',' or ']'"),
    "an empty file": (lambda t: _write(t, "c.yaml", ""), r"kind: expected .*, got no `kind`"),
    "a list at the top": (lambda t: _write(t, "c.yaml", "[1, 2]\n"), r"got no `kind`"),
    "an unknown kind": (lambda t: _write(t, "c.yaml", "kind: brain\n"), r"kind: expected 'network' or .*got kind 'brain'"),
    # overlays
    "an overlay for another experiment": (lambda t: _write(t, "o.yaml", "kind: overlay\nexperiment: deformable\nset:\n"
                                                          "  cerebellum.populations.MF.d: 9.0\n"),
                                          r"o\.yaml:2: experiment: written for experiment 'deformable', applied to 'radial'"),
    "an overlay value of the wrong type": (lambda t: _write(t, "o.yaml", "kind: overlay\nset:\n  cerebellum.populations.MF.N: 0.5\n"),
                                           r"o\.yaml:3: cerebellum\.populations\.MF\.N: expected an integer, got 0\.5"),
    "an overlay of an unknown field": (lambda t: _write(t, "o.yaml", "kind: overlay\nset:\n  cerebellum.populations.MF.e: 1.0\n"),
                                       r"o\.yaml:3: cerebellum\.populations\.MF\.e: unknown field"),
    "an overlay of a string": (lambda t: _write(t, "o.yaml", "kind: overlay\nset:\n  seed: three\n"), r"o\.yaml:3: set\.seed: expected"),
    "an overlay that is a network": (lambda t: Path(NETWORK), r"kind: expected 'overlay', got kind 'network'"),
    "an overlay with no set": (lambda t: _write(t, "o.yaml", "kind: overlay\n"), r"set: field required"),
}
OVERLAY_CASES = {k for k in FILES if "overlay" in k}


@pytest.mark.parametrize("case", FILES)
def test_a_bad_file_is_refused_at_once_in_one_line(case, tmp_path, capsys, monkeypatch):
    """Each refused by `validate` (an overlay by the command it is given to) within seconds,
    exit status 2, the file and the field named; nothing read past the bounds."""
    build, pattern = FILES[case]
    path = build(tmp_path)
    argv = (["babble", RADIAL, "--overlay", str(path), "--runs-dir", str(tmp_path / "runs")] if case in OVERLAY_CASES
            else ["validate", str(path)])
    code, _, err = _run(argv, capsys, monkeypatch)
    assert code == 2, err
    assert re.search(pattern, _message(err)), err
    assert not (tmp_path / "runs").exists()


# ------------------------------------------------------------------------------------------------
# Damaged runs: every command that reads a run refuses it in one line naming the file, and leaves
# every file of it as it was.

@pytest.fixture(scope="module")
def simulated_run(tmp_path_factory) -> Path:
    """A completed `simulate` run (50 ms of the cerebellum): run.json, config.yaml, metrics.json and
    log.mcap, each hashed at completion."""
    root = tmp_path_factory.mktemp("runs")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "argv", ["neurocb", "simulate", NETWORK, "--duration", "50ms", "--runs-dir", str(root)])
        with pytest.raises(SystemExit) as done:
            cli.main()
    assert not done.value.code
    (run,) = (root / "cerebellum").iterdir()
    return run


def _random(path: Path) -> None:
    path.write_bytes(bytes((i * 97 + 13) % 256 for i in range(700)))


DAMAGES = {
    "run.json cut": ("run.json", lambda p: p.write_bytes(p.read_bytes()[:40]), r"run\.json: not valid JSON"),
    "run.json a list": ("run.json", lambda p: p.write_text("[1, 2]"), r"run\.json: not a run's record"),
    "run.json random": ("run.json", _random, r"run\.json: not valid JSON"),
    "run.json start_time null": ("run.json", lambda p: p.write_text(json.dumps({**json.loads(p.read_text()), "start_time": None})),
                                 r"run\.json: not a run's record \(expected an object with a start_time\)"),
    "run.json start_time not a time": ("run.json", lambda p: p.write_text(json.dumps({**json.loads(p.read_text()),
                                                                                       "start_time": "yesterday"})),
                                       r"start_time 'yesterday' is not an ISO time"),
    "metrics.json cut": ("metrics.json", lambda p: p.write_bytes(p.read_bytes()[:30]), r"metrics\.json: not valid JSON"),
    "metrics.json a list": ("metrics.json", lambda p: p.write_text("[]"), r"metrics\.json: expected an object of metrics"),
    "metrics.json random": ("metrics.json", _random, r"metrics\.json: not valid JSON"),
    "config.yaml random": ("config.yaml", _random, r"config\.yaml has changed since the run completed"),
    "config.yaml edited": ("config.yaml", lambda p: p.write_text(p.read_text() + "\n# edited\n"),
                           r"config\.yaml has changed since the run completed"),
    "log.mcap random": ("log.mcap", _random, r"log\.mcap has changed since the run completed|log\.mcap: holds no messages"),
    "log.mcap cut": ("log.mcap", lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),
                     r"log\.mcap has changed since the run completed|cut short|log\.mcap: holds no messages"),
    "log.mcap deleted": ("log.mcap", lambda p: p.unlink(), r"log\.mcap( is missing|: missing)"),
}
READERS = {
    "inspect": lambda run: ["inspect", str(run)],
    "plot": lambda run: ["plot", str(run)],
    "export": lambda run: ["export", str(run), "--to", "nwb", "--out", str(run.parent / "x.nwb")],
}
DAMAGED = [(d, r) for d in DAMAGES for r in READERS
           if not (r == "inspect" and d.startswith(("config", "log")))]  # inspect reports those (next test)


@pytest.mark.parametrize("damage, reader", DAMAGED)
def test_a_damaged_run_is_one_line_naming_the_file_and_nothing_is_touched(damage, reader, simulated_run, tmp_path,
                                                                         capsys, monkeypatch):
    if reader == "export":
        pytest.importorskip("pynwb")
    run = tmp_path / "cerebellum" / simulated_run.name
    shutil.copytree(simulated_run, run)
    name, spoil, pattern = DAMAGES[damage]
    spoil(run / name)
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    code, _, err = _run(READERS[reader](run), capsys, monkeypatch)
    assert code in (1, 2), err
    assert re.search(pattern, _message(err)), err
    assert {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()} == before
    assert not (run.parent / "x.nwb").exists() and not (run / "figures").exists()


@pytest.mark.parametrize("damage", [d for d in DAMAGES if d.startswith(("config", "log.mcap r", "log.mcap c"))])
def test_inspect_says_a_completed_run_is_damaged_and_exits_1(damage, simulated_run, tmp_path, capsys, monkeypatch):
    run = tmp_path / "cerebellum" / simulated_run.name
    shutil.copytree(simulated_run, run)
    name, spoil, _ = DAMAGES[damage]
    spoil(run / name)
    code, out, err = _run(["inspect", str(run)], capsys, monkeypatch)
    assert code == 1 and "Traceback" not in out + err
    assert re.search(rf"damaged: {re.escape(name)} has changed since the run completed", " ".join(out.split())), out


def test_an_undamaged_run_reads_cleanly(simulated_run, tmp_path, capsys, monkeypatch):
    """The control of the two tests above: the same commands on the run as it was."""
    run = tmp_path / "cerebellum" / simulated_run.name
    shutil.copytree(simulated_run, run)
    for reader in ("inspect", "plot"):
        code, out, err = _run(READERS[reader](run), capsys, monkeypatch)
        assert code == 0, err
    assert "damaged:" not in out


# ------------------------------------------------------------------------------------------------
# A study resumed from a damaged trial log

@pytest.fixture(scope="module")
def study(tmp_path_factory) -> tuple[Path, Path]:
    """Two trials of the MF stage: (runs folder, its trials.jsonl)."""
    root = tmp_path_factory.mktemp("study")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "argv", ["neurocb", "optimise", RADIAL, "--layer", "mf", "--trials", "2", "--runs-dir", str(root)])
        with pytest.raises(SystemExit) as done:
            cli.main()
    assert not done.value.code
    (log,) = root.rglob("trials.jsonl")
    return root, log


def _edit_line(n: int, change):
    def spoil(path: Path) -> None:
        lines = path.read_text().splitlines()
        lines[n] = change(json.loads(lines[n]))
        path.write_text("\n".join(lines) + "\n")
    return spoil


TRIAL_LOGS = {
    "a record without tid": (_edit_line(1, lambda r: json.dumps({k: v for k, v in r.items() if k != "tid"})),
                             r"trials\.jsonl:2: tid None: expected a whole number ≥ 0"),
    "a tid that is a string": (_edit_line(1, lambda r: json.dumps({**r, "tid": "1"})), r"trials\.jsonl:2: tid '1'"),
    "params not numbers": (_edit_line(1, lambda r: json.dumps({**r, "params": {"x": "big"}})),
                           r"trials\.jsonl:2: params: expected a mapping of numbers"),
    "an ok trial without a loss": (_edit_line(0, lambda r: json.dumps({**r, "loss": None})),
                                   r"trials\.jsonl:1: loss None: expected a finite number"),
    "a list for a record": (_edit_line(0, lambda r: "[1, 2]"), r"trials\.jsonl:1: not a trial's record"),
    "random bytes": (_random, r"trials\.jsonl:1: not a JSON line"),
}


@pytest.mark.parametrize("damage", TRIAL_LOGS)
def test_a_study_does_not_resume_from_a_damaged_log(damage, study, tmp_path, capsys, monkeypatch):
    root, log = study
    copy = tmp_path / "runs"
    shutil.copytree(root, copy)
    damaged = copy / log.relative_to(root)
    spoil, pattern = TRIAL_LOGS[damage]
    spoil(damaged)
    before = damaged.read_bytes()
    code, _, err = _run(["optimise", RADIAL, "--layer", "mf", "--trials", "3", "--runs-dir", str(copy)], capsys, monkeypatch)
    assert code in (1, 2), err
    assert re.search(pattern + r".*the study's log is damaged \(--fresh starts the study again\)", _message(err)), err
    assert damaged.read_bytes() == before


def test_a_gap_in_the_trials_resumes_from_before_it(study, tmp_path, capsys, monkeypatch):
    """A Spark study logs trials as they finish and leaves out failed tasks: trials 0 and 5 resume
    as trial 0, and the study runs trials 1 and 2 again (its log then 0, 1, 2)."""
    from neurocb.optimise.study import read_log

    root, log = study
    copy = tmp_path / "runs"
    shutil.copytree(root, copy)
    gap = copy / log.relative_to(root)
    _edit_line(1, lambda r: json.dumps({**r, "tid": 5}))(gap)
    assert [r["tid"] for r in read_log(gap)] == [0]
    code, _, err = _run(["optimise", RADIAL, "--layer", "mf", "--trials", "3", "--runs-dir", str(copy)], capsys, monkeypatch)
    assert code == 0, err
    (resumed,) = [p for p in copy.rglob("trials.jsonl") if p != gap]
    assert [r["tid"] for r in read_log(resumed)] == [0, 1, 2]


def test_a_log_cut_by_a_crash_resumes(study, tmp_path, capsys, monkeypatch):
    """The control: a last line cut off mid-write is the crash resumption expects, not damage."""
    root, log = study
    copy = tmp_path / "runs"
    shutil.copytree(root, copy)
    cut = copy / log.relative_to(root)
    cut.write_bytes(cut.read_bytes() + b'{"tid": 2, "par')
    code, _, err = _run(["optimise", RADIAL, "--layer", "mf", "--trials", "3", "--runs-dir", str(copy)], capsys, monkeypatch)
    assert code == 0, err
