"""The radial test in worker processes: the same metrics, trajectories and log as in-process, and
a pool that leaves no worker behind when interrupted."""

from __future__ import annotations

import json
import multiprocessing
import time
from pathlib import Path

import numpy as np
import pytest

from neurocb.config import load_config
from neurocb.protocols.evaluate import RADIAL_FILE, radial_stage
from neurocb.protocols.parallel import CallBuffer, run_pool
from neurocb.protocols.stages import Pipeline
from neurocb.runs import read_topic, summarize

from budget import TINY

RADIAL = Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml"


def _radial(root: Path, jobs: int) -> Path:
    exp = load_config(RADIAL, TINY + ["radial.cell_lesions=[golgi]"])
    p = Pipeline(exp, root=root, jobs=jobs, force={"radial"})
    return radial_stage(p)


def _log(path: Path) -> dict:
    topics = summarize(path)["topics"]
    return {topic: [(t, m) for t, m in read_topic(path, topic)] for topic in topics}


def test_two_jobs_give_the_same_results_and_log_as_one(tmp_path):
    one, two = _radial(tmp_path, 1), _radial(tmp_path, 2)
    assert one != two
    metrics = [json.loads((d / "metrics.json").read_text()) for d in (one, two)]
    assert json.dumps(metrics[0], sort_keys=True) == json.dumps(metrics[1], sort_keys=True)
    assert "Golgi cells removed" in metrics[0]["conditions"]
    arrays = [np.load(d / RADIAL_FILE) for d in (one, two)]
    assert sorted(arrays[0].files) == sorted(arrays[1].files)
    for name in arrays[0].files:
        np.testing.assert_array_equal(arrays[0][name], arrays[1][name], err_msg=name)
    logs = [_log(d / "log.mcap") for d in (one, two)]
    assert list(logs[0]) == list(logs[1]) and "/snn/PC/spikes" in logs[0]
    for topic in logs[0]:
        assert [t for t, _ in logs[0][topic]] == [t for t, _ in logs[1][topic]], topic
        assert logs[0][topic] == logs[1][topic], topic


def test_a_call_buffer_replays_its_calls_in_order():
    class Target:
        def __init__(self):
            self.seen = []

        def pose(self, topic, t_s, xyz):
            self.seen.append((topic, t_s, xyz.tolist()))

    buffer = CallBuffer()
    xyz = np.zeros(3)
    buffer.proxy("log").pose("/a", 1.0, xyz)
    xyz[:] = 1.0
    buffer.proxy("log").pose("/b", t_s=2.0, xyz=xyz)
    target = Target()
    buffer.replay({"log": target})
    assert target.seen == [("/a", 1.0, [0.0, 0.0, 0.0]), ("/b", 2.0, [1.0, 1.0, 1.0])]


def slow(task: float, report) -> float:
    report("started")
    time.sleep(task)
    return task


def test_an_interrupted_pool_leaves_no_worker(tmp_path):
    assert run_pool(slow, [0.0, 0.1], 2) == [0.0, 0.1]

    def interrupt(index, message):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_pool(slow, [60.0, 60.0], 2, on_report=interrupt)
    assert multiprocessing.active_children() == []


def note_pid(folder: str, report) -> None:
    """A worker task: leave its process id in `folder`, then wait (for a parent that never comes back)."""
    import os

    (Path(folder) / f"{os.getpid()}.pid").write_text("")
    time.sleep(60)


def test_workers_exit_when_their_parent_is_killed_outright(tmp_path):
    import os
    import signal
    import subprocess
    import sys

    here = Path(__file__).resolve().parent
    script = tmp_path / "parent.py"
    script.write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(here)!r})\n"
        "from neurocb.protocols.parallel import run_pool\n"
        "from test_parallel import note_pid\n"
        "if __name__ == '__main__':\n"
        f"    run_pool(note_pid, [{str(tmp_path)!r}] * 2, 2)\n")
    parent = subprocess.Popen([sys.executable, str(script)])
    deadline = time.time() + 60
    while time.time() < deadline and len(list(tmp_path.glob("*.pid"))) < 2:
        time.sleep(0.1)
    workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
    assert len(workers) == 2
    parent.send_signal(signal.SIGKILL)
    parent.wait()

    def alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return Path(f"/proc/{pid}/stat").exists() and " Z " not in Path(f"/proc/{pid}/stat").read_text()

    deadline = time.time() + 10
    while time.time() < deadline and any(alive(pid) for pid in workers):
        time.sleep(0.2)
    assert not any(alive(pid) for pid in workers)


def test_units_run_in_any_order_on_one_worker_give_the_in_process_reaches(tmp_path):
    """Every unit on one worker, last first, so that the networks and controllers a worker keeps
    (`radial_parallel._built_once`) carry whatever state one unit leaves into the next: the
    reaches must still be the in-process run's, bit for bit."""
    from neurocb.protocols import radial_parallel as rp

    exp = load_config(RADIAL, TINY + ["radial.directions=3", "radial.test_repetitions=2"])
    p = Pipeline(exp, root=tmp_path, jobs=1)
    reference = radial_stage(p)
    rp._built.clear()
    got = {}
    for unit in reversed(rp.units(p, log=False)):
        result = rp.run_unit(unit, lambda n: None)
        for k, reaches in zip(unit.directions, result.reaches):
            for r, done in enumerate(reaches):
                got[f"{unit.condition.label}/{k}/{r}/x_true"] = done.x_true
    rp._built.clear()
    with np.load(reference / RADIAL_FILE) as data:
        wanted = {name: data[name] for name in data.files if name.endswith("/x_true")}
    assert sorted(got) == sorted(wanted) and len(got) == 4 * 3 * 2
    for name in wanted:
        np.testing.assert_array_equal(got[name], wanted[name], err_msg=name)


def test_jobs_beyond_the_cores_are_capped_and_said_so(monkeypatch):
    from neurocb.protocols import parallel

    monkeypatch.setattr(parallel, "default_jobs", lambda: 2)
    assert parallel.usable_jobs(None) == (2, None)
    assert parallel.usable_jobs(1) == (1, None) and parallel.usable_jobs(2) == (2, None)
    assert parallel.usable_jobs(1000) == (2, "--jobs 1000: capped at the 2 cores this process may run on")
