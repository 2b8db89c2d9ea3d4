"""The command line as a user meets it: clear one-line errors, run directories, Ctrl-C safety."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from typer.testing import CliRunner

from neurocb.cli import app
from neurocb.cli.common import parse_duration_ms
from _script import NEUROCB

ROOT = Path(__file__).resolve().parents[1]
CEREBELLUM = ROOT / "configs" / "network" / "cerebellum.yaml"
runner = CliRunner()


def _copy_with(tmp_path: Path, old: str, new: str) -> tuple[Path, int]:
    """cerebellum.yaml with one text edit; returns the file and the edited line (1-based)."""
    text = CEREBELLUM.read_text()
    assert text.count(old) == 1, old
    line = text[: text.index(old)].count("\n") + 1
    path = tmp_path / "net.yaml"
    path.write_text(text.replace(old, new))
    return path, line


BAD = {
    "typo": ("w_init: 3.6,", "w_inti: 3.6,", r"projections\.MF_GC\.w_inti: unknown field.*did you mean 'w_init'"),
    "unknown population": ("pre: GgC, post: GC,", "pre: GgC, post: GX,", r"projections\.GgC_GC\.post: unknown population 'GX'"),
    "probability": ("kind: prob, value: 0.01,", "kind: prob, value: 1.5,", r"projections\.GC_GgC: prob needs `value`: a connection probability in \[0, 1\]"),
    "negative N": ("N: 1500}", "N: -3}", r"populations\.GC\.N: expected a value > 0, got -3"),
    "non-numeric weight": ("w_init: -45.4}", "w_init: strong}", r"projections\.BC_PC\.w_init: expected a number, got 'strong'"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_config_gives_one_clear_line(tmp_path, case):
    old, new, pattern = BAD[case]
    path, line = _copy_with(tmp_path, old, new)
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"{path}:{line}: "), lines[0]
    assert re.search(pattern, lines[0]), lines[0]
    assert "Traceback" not in result.output + result.stderr


def test_missing_file_and_wrong_kind(tmp_path):
    result = runner.invoke(app, ["simulate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"{tmp_path / 'nope.yaml'}: file not found"
    robot = tmp_path / "robot.yaml"
    robot.write_text("kind: robot\n")
    result = runner.invoke(app, ["simulate", str(robot)])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"{robot}:1: kind: expected 'network', got kind 'robot'"


def test_bad_override_names_set(tmp_path):
    result = runner.invoke(app, ["validate", str(CEREBELLUM), "--set", "populations.GC.N=many"])
    assert result.exit_code == 2
    assert "populations.GC.N" in result.stderr and "<--set>" in result.stderr


def test_validate_accepts_shipped_configs():
    configs = sorted((ROOT / "configs").rglob("*.yaml"))
    assert CEREBELLUM in configs
    result = runner.invoke(app, ["validate", *map(str, configs)])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.count(": ok") == len(configs)


def test_validate_accepts_shipped_experiments():
    """The experiments pass the pre-run checks too (networks' memory, reach, law design, spaces)."""
    experiments = sorted((ROOT / "experiments").glob("*.yaml"))
    result = runner.invoke(app, ["validate", *map(str, experiments)])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.count(": ok (experiment") == len(experiments) >= 4


RADIAL = ROOT / "experiments" / "radial.yaml"
REFUSED_BY_THE_RUN = {
    # what `eval radial` refuses before any stage runs (tests/test_bad_inputs.py), which validate used to pass
    "10^9 granule cells": ("cerebellum: {populations: {GC: {N: 1000000000}}}", "cerebellum.populations.GC.N",
                           r"network 'cerebellum_efference' would need ≈ 5364\.\d GiB \(GC: N = 1,000,000,000"),
    "centre at 5, 5 m": ("robot: {workspace: {centre_m: [5.0, 5.0]}}", "robot.workspace.centre_m",
                         r"the centre \(robot\.workspace\.centre_m\) at \[5\.0, 5\.0\] m is out of the arm's reach"),
    "5 m star": ("radial: {radius_m: 5.0}", "radial.radius_m",
                 r"the 0° target \(radial\.radius_m = 5\.0\) at \[5\.313, 0\.018\] m is out of the arm's reach"),
    "no law at 1 cycle": ("cb: {control_law: smith}\n"
                          "robot: {sensors: {dead_time_cycles: 0, command_delay_cycles: 0, velocity_frames: 1}}",
                          "cb.control_law", r"loop analysis needs a latency of at least 2 cycles, got 1"),
    "space naming no number": ("optimise: {mf: {space: {cerebellum.populations.MF.name: [uniform, 0, 1]}}}",
                               "optimise.mf.space.cerebellum.populations.MF.name", r"does not name a number"),
}


@pytest.mark.parametrize("case", list(REFUSED_BY_THE_RUN))
def test_validate_refuses_what_the_run_refuses(tmp_path, monkeypatch, case):
    """`validate` makes the runs' pre-run checks: one line, file:line: field: what is wrong, status 2."""
    monkeypatch.setenv("NEUROCB_MEMORY_LIMIT_GB", "64")
    edit, field, pattern = REFUSED_BY_THE_RUN[case]
    path = tmp_path / "exp.yaml"
    path.write_text(f"extends: [{RADIAL}]\n{edit}\n")
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2, result.output
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"{path}:2: {field}: "), lines[0]
    assert re.search(pattern, lines[0]), lines[0]
    assert ": ok" not in result.stdout


def test_validate_refuses_a_network_too_large_and_names_the_field(monkeypatch):
    """The memory estimate `simulate` refuses, for a network file and a --set override: the largest
    population's N, or `scale` where the network as written would fit."""
    monkeypatch.setenv("NEUROCB_MEMORY_LIMIT_GB", "64")
    for override, field in (("populations.GC.N=1000000000", "populations.GC.N"), ("scale=100000", "scale")):
        result = runner.invoke(app, ["validate", str(CEREBELLUM), "--set", override])
        assert result.exit_code == 2, result.output
        assert re.fullmatch(rf"<--set>: {re.escape(field)}: network 'cerebellum' would need ≈ [\d.]+ GiB .*"
                            r"more than the 64\.0 GiB allowed \(\$NEUROCB_MEMORY_LIMIT_GB\)\n", result.stderr), result.stderr


@pytest.mark.parametrize("text,ms", [("10s", 10_000), ("250ms", 250), ("1.5s", 1500), ("2", 2000)])
def test_durations(text, ms):
    assert parse_duration_ms(text) == ms


def test_simulate_writes_a_complete_run(tmp_path):
    result = runner.invoke(app, ["simulate", str(CEREBELLUM), "--duration", "300ms", "--runs-dir", str(tmp_path),
                                 "--set", "seed=3"])
    assert result.exit_code == 0, result.stderr
    (run_dir,) = (tmp_path / "cerebellum").iterdir()
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "completed" and info["seeds"] == {"network": 3}
    assert {"numpy", "scipy", "neurocb"} <= set(info["versions"])
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert set(metrics["populations"]) == {"MF", "GC", "GgC", "PC", "BC", "IO", "DCN"}
    assert "seed: 3" in (run_dir / "config.yaml").read_text()
    counts: dict[str, int] = {}
    with open(run_dir / "log.mcap", "rb") as fh:
        reader = make_reader(fh)
        for _schema, channel, _message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        attachments = [a.name for a in reader.iter_attachments()]
    assert counts["/snn/GgC/spikes"] == 1 and counts["/snn/PC/rate"] == 1  # one batch: 300 ms < 1 s
    assert "config.yaml" in attachments
    # the GgC fire tonically (docs/model.md §2): the logged spikes must say so
    spikes = sum(len(json.loads(m.data)["neuron"]) for _s, c, m in make_reader(open(run_dir / "log.mcap", "rb")).iter_messages(topics=["/snn/GgC/spikes"]))
    assert spikes > 7 * 0.3 * 150
    shown = runner.invoke(app, ["inspect", str(run_dir)])
    assert shown.exit_code == 0 and "completed" in shown.stdout and "/snn/MF/spikes" in shown.stdout


def test_same_seed_same_numbers(tmp_path):
    rates = []
    for k in range(2):
        result = runner.invoke(app, ["simulate", str(CEREBELLUM), "--duration", "200ms",
                                     "--runs-dir", str(tmp_path / str(k)), "--no-mcap"])
        assert result.exit_code == 0, result.stderr
        (run_dir,) = (tmp_path / str(k) / "cerebellum").iterdir()
        rates.append(json.loads((run_dir / "metrics.json").read_text())["populations"])
    assert rates[0] == rates[1]


def test_output_to_a_pipe_is_not_wrapped(tmp_path):
    """Written to a pipe (a log, `| grep`), a path and a table row stay one line each: rich wrapped
    them at 80 columns there, e.g. `figures/deformable_distan` / `ce.png`."""
    runs = tmp_path / ("a-runs-folder-whose-name-alone-is-wider-than-the-eighty-columns-rich-wraps-at-" * 2)
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "FORCE_COLOR", "TTY_COMPATIBLE")}
    res = subprocess.run([os.sys.executable, "-m", "neurocb.cli", "simulate", str(CEREBELLUM), "--duration", "20ms",
                          "--runs-dir", str(runs), "--name", "piped"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         stdin=subprocess.DEVNULL, text=True, cwd=tmp_path, timeout=300, env=env)
    assert res.returncode == 0, res.stderr
    (run_dir,) = (runs / "cerebellum").iterdir()
    assert f"run directory: {run_dir}\n" in res.stdout, res.stdout
    assert len(str(run_dir)) > 160


def test_a_table_printed_off_a_terminal_keeps_each_row_on_one_line(capsys):
    from rich.table import Table

    from neurocb.cli.common import console, out

    table = Table("figure", "what")
    cell = "runs/deformable/20261215-103754-deformable/figures/deformable_distance.png"
    table.add_row(cell, "the distance to each target, reach by reach, every condition " * 2)
    for shown in (out, console(stderr=True)):
        shown.print(table)
    captured = capsys.readouterr()
    for text in (captured.out, captured.err):
        (row,) = [line for line in text.splitlines() if cell in line]
        assert "every condition the distance" in row


def _start_simulation(tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    """A long `neurocb simulate` in `tmp_path`, once its run directory exists and it has run a while."""
    env = {**os.environ, "NEUROCB_RUNS_DIR": str(tmp_path)}
    proc = subprocess.Popen([NEUROCB, "simulate", str(CEREBELLUM), "--duration", "600s", "--backend", "numpy"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not list(tmp_path.glob("cerebellum/*/run.json")):
        time.sleep(0.2)
    time.sleep(2.0)
    (run_dir,) = (tmp_path / "cerebellum").iterdir()
    return proc, run_dir


@pytest.mark.skipif(NEUROCB is None, reason="console script not installed")
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_and_sigterm_leave_an_interrupted_readable_run(tmp_path, sig, code):
    proc, run_dir = _start_simulation(tmp_path)
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "interrupted" and info["pid"] == proc.pid
    with open(run_dir / "log.mcap", "rb") as fh:
        n = sum(1 for _ in make_reader(fh).iter_messages())
    assert n > 0


def _catches_sigterm(pid: int) -> bool:
    """Whether process `pid` has a handler for SIGTERM (Linux: the SigCgt mask of /proc/PID/status)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) & (1 << (signal.SIGTERM - 1)))
    return False


@pytest.mark.skipif(NEUROCB is None or not Path("/proc/self/status").exists(), reason="console script, Linux")
def test_sigterm_while_the_commands_are_imported_is_one_line_and_143():
    """SIGTERM as soon as the process handles it, within the second of imports before a command
    has started: said in one line, exit status 143 (it used to end silently)."""
    proc = subprocess.Popen([NEUROCB, "validate", str(Path(__file__).parents[1] / "experiments" / "radial.yaml")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline and proc.poll() is None and not _catches_sigterm(proc.pid):
        time.sleep(0.002)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, (out, err)
    assert "Traceback" not in err and re.fullmatch(r"interrupted \(SIGTERM\)[^\n]*\n", err), err


@pytest.mark.skipif(NEUROCB is None, reason="console script not installed")
def test_a_killed_run_shows_as_crashed(tmp_path):
    proc, run_dir = _start_simulation(tmp_path)
    assert runner.invoke(app, ["inspect", str(run_dir)]).output.count("status: running") == 1
    live = runner.invoke(app, ["inspect", str(run_dir), "--repair"])
    assert live.exit_code == 2 and "still running" in live.output and not (run_dir / "log.mcap.truncated").exists()
    from neurocb.runs import summarize

    deadline = time.time() + 60                 # a busy machine may take a while to finish a chunk
    while time.time() < deadline and summarize(run_dir / "log.mcap")["message_count"] == 0:
        time.sleep(0.5)
    proc.kill()
    proc.communicate(timeout=60)
    assert json.loads((run_dir / "run.json").read_text())["status"] == "running"
    result = runner.invoke(app, ["inspect", str(run_dir)])
    assert result.exit_code == 0, result.output
    assert "status: crashed" in result.output and f"process {proc.pid}" in result.output
    cut = summarize(run_dir / "log.mcap")
    assert cut["truncated"] and cut["message_count"] > 0
    repaired = runner.invoke(app, ["inspect", str(run_dir), "--repair"])
    assert repaired.exit_code == 0 and f"repaired, {cut['message_count']} messages" in repaired.output, repaired.output
    with open(run_dir / "log.mcap", "rb") as fh:
        reader = make_reader(fh)
        assert reader.get_summary().statistics.message_count == cut["message_count"]
        dirty = (json.loads((run_dir / "run.json").read_text()).get("git") or {}).get("dirty")
        assert [a.name for a in reader.iter_attachments()] == ["config.yaml", *(["git.diff"] if dirty else [])]
    assert (run_dir / "log.mcap.truncated").is_file()
    again = runner.invoke(app, ["inspect", str(run_dir), "--repair"])
    assert "complete, nothing to repair" in again.output


def test_observed_status_trusts_other_hosts_and_finished_runs():
    from neurocb.runs import observed_status

    gone = {"status": "running", "pid": 2 ** 22 + 12345, "host": socket.gethostname(),
            "start_time": "2026-01-01T00:00:00+00:00"}
    assert observed_status(gone) == "crashed"
    assert observed_status({**gone, "host": "elsewhere"}) == "running"
    assert observed_status({**gone, "status": "completed"}) == "completed"
    assert observed_status({k: v for k, v in gone.items() if k != "pid"}) == "running"
    reused = {**gone, "pid": os.getpid(), "start_time": "2000-01-01T00:00:00+00:00"}
    assert observed_status(reused) == "crashed"  # this process started long after that run
    assert observed_status({**reused, "start_time": "2999-01-01T00:00:00+00:00"}) == "running"


KILL_BUDGET = ["babble.n_targets=150", "dm.training.epochs=1", "radial.directions=2", "radial.train_repetitions=4",
               "radial.test_repetitions=3", "reach.timeout_s=2", "robot.camera.mode=ideal", "cb.soa_iterations=200"]
"""A small experiment whose every stage takes long enough (≈ 1 s or more) to be killed midway."""


def _eval_radial(root: Path) -> list[str]:
    return [NEUROCB, "eval", "radial", str(ROOT / "experiments" / "radial.yaml"), "--jobs", "1",
            "--runs-dir", str(root), *[a for kv in KILL_BUDGET for a in ("--set", kv)]]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> bytes:
    """metrics.json of the test of a run never interrupted."""
    root = tmp_path_factory.mktemp("clean")
    subprocess.run(_eval_radial(root), capture_output=True, timeout=600, check=True)
    (reference,) = root.glob("radial/*-radial")
    return (reference / "metrics.json").read_bytes()


@pytest.mark.skipif(NEUROCB is None, reason="console script not installed")
@pytest.mark.parametrize("stage", ["babble", "dm", "cb", "radial"])
def test_a_stage_killed_midway_is_crashed_then_redone_alone_to_the_same_numbers(tmp_path, stage, uninterrupted):
    """`kill -9` while `stage` runs: inspect says crashed and what its log holds; the next
    invocation reuses the stages before it, redoes it, and ends with the metrics of a run that
    was never interrupted, byte for byte."""
    proc = subprocess.Popen(_eval_radial(tmp_path), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while time.time() < deadline and not list(tmp_path.glob(f"radial/*-{stage}/log.mcap")):
        time.sleep(0.02)
    time.sleep(0.1)
    proc.kill()
    proc.communicate(timeout=60)
    (run_dir,) = tmp_path.glob(f"radial/*-{stage}")
    shown = runner.invoke(app, ["inspect", str(run_dir)]).output
    assert "status: crashed" in shown and "log.mcap" in shown, shown
    again = subprocess.run(_eval_radial(tmp_path), capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    before = {"babble": [], "dm": ["babble"], "cb": ["babble", "dm"], "radial": ["babble", "dm", "cb"]}[stage]
    assert all(f"{s}: reusing" in again.stdout for s in before) and f"{stage}: running" in again.stdout
    completed = [d for d in tmp_path.glob("radial/*-radial") if json.loads((d / "run.json").read_text())["status"] == "completed"]
    assert (completed[0] / "metrics.json").read_bytes() == uninterrupted


def test_cli_modules_form_a_tree_under_common():
    """The shared modules (`common`: options, errors, progress; `tables`: what a stage's results
    print as) import no command module, and no command module imports another: the package's
    only edges are command → shared and __init__ → all."""
    import ast

    package = ROOT / "neurocb" / "cli"
    shared = {"common", "tables"}
    commands = {p.stem for p in package.glob("*.py")} - {"__init__", "__main__"} - shared
    assert commands == {"validate", "simulate", "inspect", "render", "experiment", "optimise", "plot", "export"}
    for path in package.glob("*.py"):
        if path.stem in ("__init__", "__main__"):
            continue
        imported = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                imported |= {node.module} if node.module else {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("neurocb.cli"):
                imported.add(node.module.removeprefix("neurocb.cli").lstrip(".") or "__init__")
        allowed = set() if path.stem == "common" else {"common"} if path.stem in shared else shared
        assert imported <= allowed, f"{path.name} imports {sorted(imported)}"


def test_every_command_is_on_the_console_script_and_python_m():
    """The installed `neurocb` entry point is `neurocb.console:main` (`neurocb.cli:main` behind a
    start-up SIGTERM handler), and `python -m neurocb.cli`
    lists every command `app` registers (the README's table of them included)."""
    from importlib.metadata import entry_points

    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "neurocb"]
    assert script.value == "neurocb.console:main"
    commands = {c.name or c.callback.__name__ for c in app.registered_commands} | {g.name for g in app.registered_groups}
    assert {"validate", "simulate", "inspect", "render", "babble", "train", "eval", "optimise", "plot", "report",
            "export"} <= commands
    res = subprocess.run([os.sys.executable, "-m", "neurocb.cli", "--help"], capture_output=True, text=True,
                         cwd=ROOT, timeout=120, env={**os.environ, "COLUMNS": "200"})
    assert res.returncode == 0, res.stderr
    for command in commands:
        assert re.search(rf"│ {command} ", res.stdout), command


def test_inspect_and_plot_find_a_run_under_the_runs_folder(tmp_path):
    """RUN_DIR relative to --runs-dir ($NEUROCB_RUNS_DIR): the same run as its full path."""
    runs = tmp_path / "runs"
    assert runner.invoke(app, ["simulate", str(CEREBELLUM), "--duration", "200ms", "--runs-dir", str(runs)]).exit_code == 0
    (run_dir,) = (runs / "cerebellum").iterdir()
    name = f"cerebellum/{run_dir.name}"
    by_path = runner.invoke(app, ["inspect", str(run_dir)])
    by_name = runner.invoke(app, ["inspect", name, "--runs-dir", str(runs)])
    assert by_name.exit_code == 0 and by_name.output == by_path.output and "firing rates" in by_name.output
    from_env = runner.invoke(app, ["inspect", name], env={"NEUROCB_RUNS_DIR": str(runs)})
    assert from_env.exit_code == 0 and from_env.output == by_path.output
    missing = runner.invoke(app, ["inspect", "cerebellum/nothing", "--runs-dir", str(runs)])
    assert missing.exit_code == 2 and "cerebellum/nothing: not a run directory" in missing.output
    plotted = runner.invoke(app, ["plot", name, "--runs-dir", str(runs), "--no-table", "-p", "MF"])
    assert plotted.exit_code == 0, plotted.output
    assert all(Path(line).is_file() and Path(line).parent == run_dir / "figures" for line in plotted.stdout.split())


def test_report_finds_a_run_under_the_runs_folder_as_plot_does(tmp_path, monkeypatch):
    """`report radial/<stamp> --runs-dir DIR` ($NEUROCB_RUNS_DIR) is that run, as for `plot`
    (`common.find_run_dir`); it used to say 'no such run directory'. The report itself (tested
    on a real run in tests/analysis/test_paper_report.py) is replaced by a stub here."""
    from neurocb.analysis import paper_report

    runs = tmp_path / "runs"
    run_dir = runs / "radial" / "20261215-103754-radial"
    run_dir.mkdir(parents=True)
    (run_dir / "run.json").write_text(json.dumps({"stage": "radial", "status": "completed"}))
    made = []
    monkeypatch.setattr(paper_report, "write_report", lambda radial, out: made.append(radial) or out / "index.md")
    monkeypatch.chdir(tmp_path / "runs" / "radial")     # where neither ./radial nor ./runs exists
    name = "radial/20261215-103754-radial"
    for argv, env in ((["report", name, "--runs-dir", str(runs)], None),
                      (["report", name], {"NEUROCB_RUNS_DIR": str(runs)}),
                      (["report", str(run_dir)], None)):
        res = runner.invoke(app, argv, env=env)
        assert res.exit_code == 0, res.output
        assert res.stdout.strip() == str(run_dir / "report" / "index.md")
    assert made == [run_dir] * 3
    missing = runner.invoke(app, ["report", "radial/20261215-000000-radial", "--runs-dir", str(runs)])
    assert missing.exit_code == 2 and "radial/20261215-000000-radial: no such run directory" in missing.stderr
    (runs / "radial" / "20261215-000000-simulate").mkdir()
    (runs / "radial" / "20261215-000000-simulate" / "run.json").write_text(json.dumps({"stage": "simulate"}))
    other = runner.invoke(app, ["report", "radial/20261215-000000-simulate", "--runs-dir", str(runs)])
    assert other.exit_code == 2 and "a 'simulate' run; the report needs a radial run" in other.stderr


def test_validate_accepts_the_optimisers_overlays_and_places_their_mistakes(tmp_path):
    from neurocb.optimise.overlay import write_overlay

    good = write_overlay(tmp_path / "best.yaml", {"cerebellum.populations.MF.d": 9.0}, note="a note",
                         experiment="radial", layer="mf", loss=0.5, trial=0, start_loss=0.5, terms={"O1_1": 0.5},
                         frozen=[])
    res = runner.invoke(app, ["validate", str(good)])
    assert res.exit_code == 0 and "ok (overlay" in res.output, res.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: overlay\nlayer: mf\nset:\n  cerebellum.populations.MF.d: fast\n")
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2
    assert re.search(r"bad\.yaml:4: set\.cerebellum\.populations\.MF\.d: expected a number", res.output), res.output


def test_every_relative_import_of_the_cli_resolves():
    """Imports inside the commands' functions (made lazily, so a broken one would surface only
    when the command runs) name modules and names that exist: `..analysis`, not `.analysis`,
    from `neurocb.cli`."""
    import ast
    import importlib
    import importlib.util

    for path in (ROOT / "neurocb" / "cli").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = "neurocb.cli" if node.level == 1 else "neurocb.cli".rsplit(".", node.level - 1)[0]
                name = f"{base}.{node.module}" if node.module else base
                module = importlib.import_module(name)
                for alias in node.names:
                    assert hasattr(module, alias.name) or importlib.util.find_spec(f"{name}.{alias.name}"), \
                        f"{path.name}:{node.lineno}: {name} has no {alias.name}"


@pytest.mark.parametrize(("interruption", "status", "name"), [("ctrl-c", 130, "Ctrl-C"), ("sigterm", 143, "SIGTERM")])
def test_a_command_without_handling_of_its_own_ends_an_interruption_in_one_line(interruption, status, name):
    from neurocb.cli.common import Interruptible, Terminated

    toy = Interruptible()

    @toy.command()
    def work(n: int = 1) -> None:
        raise Terminated() if interruption == "sigterm" else KeyboardInterrupt()

    @toy.command()
    def other() -> None:
        pass

    done = CliRunner().invoke(toy, ["work", "--n", "2"])
    assert done.exit_code == status
    assert done.output.strip().splitlines() == [f"interrupted ({name}): a file it had not finished writing was left as it was"]


def test_repair_refuses_a_log_that_is_not_mcap_and_leaves_it_as_it_is(tmp_path):
    """A completed run whose log.mcap was overwritten with other bytes: `inspect --repair` says
    in one line that there is nothing to repair (it used to say "repaired, 0 messages")."""
    done = runner.invoke(app, ["simulate", str(CEREBELLUM), "--duration", "50ms", "--runs-dir", str(tmp_path)])
    assert done.exit_code == 0, done.output
    (run_dir,) = (tmp_path / "cerebellum").iterdir()
    junk = bytes(range(256)) * 8
    (run_dir / "log.mcap").write_bytes(junk)
    refused = runner.invoke(app, ["inspect", str(run_dir), "--repair"])
    assert refused.exit_code == 2, refused.output
    assert refused.output.strip().splitlines()[-1].endswith("not an MCAP file (it does not begin with MCAP's magic "
                                                             "bytes); nothing to repair, the file is left as it is")
    assert (run_dir / "log.mcap").read_bytes() == junk and not (run_dir / "log.mcap.truncated").exists()


@pytest.mark.parametrize("run_json, expected", [
    ("{\"status\": ", r"run\.json: not valid JSON"),
    ("[1, 2]", r"run\.json: not a run's record \(expected an object with a start_time\)"),
    ("{\"start_time\": \"yesterday\"}", r"run\.json: start_time 'yesterday' is not an ISO time"),
])
def test_inspect_refuses_a_damaged_run_record_in_one_line(tmp_path, run_json, expected):
    (tmp_path / "run.json").write_text(run_json)
    done = runner.invoke(app, ["inspect", str(tmp_path)])
    assert done.exit_code == 2, done.output
    assert len(done.output.strip().splitlines()) == 1 and re.search(expected, done.output), done.output
