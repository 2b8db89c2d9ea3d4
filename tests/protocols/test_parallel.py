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
