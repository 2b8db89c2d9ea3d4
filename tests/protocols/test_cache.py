"""The stage cache checks what it reuses: a run whose files changed since it completed is redone
(saying why), a stage's key follows its inputs' content, runs folders can move, and the same
config and seed give byte-identical metrics and artefacts."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from neurocb.analysis.radial_report import write_radial_figures
from neurocb.config import load_config
from neurocb.protocols import pipeline as pl
from neurocb.protocols.evaluate import radial_stage
from neurocb.protocols.stages import Pipeline
from neurocb.runs import verify_artefacts

from budget import TINY

RADIAL = Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml"
STAGES = ("babble", "dm", "cb", "radial")


def _pipeline(root: Path, extra=(), force=()) -> tuple[Pipeline, list[str]]:
    said: list[str] = []
    return Pipeline(load_config(RADIAL, TINY + list(extra)), root=root, force=set(force), log=said.append), said


def _stage_dirs(root: Path) -> dict[str, Path]:
    """The newest run of each stage under `root`."""
    infos = [(json.loads((d / "run.json").read_text()), d) for d in (root / "radial").iterdir()]
    return {s: max((i["start_time"], d) for i, d in infos if i["stage"] == s)[1] for s in STAGES}


def _outputs(run_dir: Path) -> dict[str, bytes]:
    """Everything a stage produced that must not depend on when or where it ran."""
    return {f.name: f.read_bytes() for f in sorted(run_dir.iterdir())
            if f.is_file() and f.name not in ("run.json", "log.mcap")}


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A runs folder with every stage of the tiny radial experiment completed once."""
    root = tmp_path_factory.mktemp("runs")
    radial_stage(_pipeline(root)[0])
    return root


@pytest.fixture
def runs(finished, tmp_path) -> Path:
    """A private copy of the finished runs folder, for a test to damage."""
    shutil.copytree(finished, tmp_path / "runs")
    return tmp_path / "runs"


def test_a_completed_run_records_the_hash_of_every_file(finished):
    for run_dir in _stage_dirs(finished).values():
        recorded = json.loads((run_dir / "run.json").read_text())["artefacts"]
        assert {"config.yaml", "metrics.json", "log.mcap"} <= set(recorded)
        assert verify_artefacts(run_dir) == []


@pytest.mark.parametrize("damage", ["truncate", "empty", "delete", "metrics", "config"])
def test_a_damaged_stage_is_redone_with_a_reason_and_the_rest_reused(runs, damage):
    before = _stage_dirs(runs)
    target = {"truncate": before["babble"] / "babble.npz", "empty": before["cb"] / "cerebellum.npz",
              "delete": before["dm"] / "dm.npz", "metrics": before["cb"] / "metrics.json",
              "config": before["dm"] / "config.yaml"}[damage]
    original = target.read_bytes()
    if damage == "truncate":
        target.write_bytes(original[: len(original) // 2])
    elif damage == "empty":
        target.write_bytes(b"")
    elif damage == "delete":
        target.unlink()
    elif damage == "metrics":
        target.write_text(target.read_text()[:-40])
    else:
        target.write_text(target.read_text().replace("seed: 0", "seed: 3", 1))
    stage = json.loads((target.parent / "run.json").read_text())["stage"]
    p, said = _pipeline(runs)
    radial_stage(p)
    assert p.ran == [stage], said
    (why,) = [line for line in said if line.startswith(f"{stage}: not reusing")]
    assert target.name in why and ("missing" in why if damage == "delete" else "changed" in why)
    assert _outputs(_stage_dirs(runs)[stage]) == _outputs(before[stage]) | {target.name: original}


def test_an_artefact_swapped_in_from_another_seed_is_not_used(runs, tmp_path):
    other = tmp_path / "other"
    pl.babble_stage(_pipeline(other, ["seed=1"])[0])
    theirs = sorted((other / "radial").glob("*-babble"))[-1] / "babble.npz"
    shutil.copyfile(theirs, _stage_dirs(runs)["babble"] / "babble.npz")
    p, said = _pipeline(runs)
    radial_stage(p)
    assert p.ran == ["babble"] and any("babble.npz has changed" in line for line in said)


def test_a_stage_is_keyed_on_its_inputs_content_not_on_which_run_made_them(runs):
    p, _ = _pipeline(runs, force=["babble"])
    radial_stage(p)
    assert p.ran == ["babble"] and set(p.reused) == {"dm", "cb", "radial"}


def test_a_moved_runs_folder_is_reused_whole(runs, tmp_path, monkeypatch):
    moved = tmp_path / "elsewhere" / "moved"
    shutil.move(str(runs), moved)
    monkeypatch.chdir(tmp_path / "elsewhere")
    p, _ = _pipeline(Path("moved"))
    run_dir = radial_stage(p)
    assert p.ran == [] and set(p.reused) == set(STAGES)
    assert [f.name for f in write_radial_figures(run_dir)][0] == "radial_training.png"


def test_the_same_config_and_seed_give_byte_identical_metrics_and_artefacts(finished, tmp_path):
    radial_stage(_pipeline(tmp_path)[0])
    first, second = _stage_dirs(finished), _stage_dirs(tmp_path)
    for stage in STAGES:
        assert _outputs(second[stage]) == _outputs(first[stage]), stage


def test_two_invocations_needing_one_stage_compute_it_once(tmp_path):
    """Two pipelines on one runs folder ask for the same babbling at once (threads stand in for
    processes: a `flock` is held per open file): one computes it, the other waits and reuses it."""
    import threading

    (a, said_a), (b, said_b) = _pipeline(tmp_path), _pipeline(tmp_path)
    done = {}
    threads = [threading.Thread(target=lambda p=p, k=k: done.__setitem__(k, pl.babble_stage(p)))
               for k, p in (("a", a), ("b", b))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert done["a"] == done["b"]
    assert sorted(a.ran + b.ran) == ["babble"] and sorted(a.reused + b.reused) == ["babble"]
    assert len([d for d in (tmp_path / "radial").iterdir() if (d / "run.json").is_file()]) == 1


def test_a_held_stage_lock_makes_the_next_one_wait(tmp_path):
    import threading

    from neurocb.runs.locks import stage_lock

    waited = []

    def second() -> None:
        with stage_lock(tmp_path, "radial", "babble", "k", on_wait=lambda: waited.append(1)):
            pass

    with stage_lock(tmp_path, "radial", "babble", "k"):
        t = threading.Thread(target=second)
        t.start()
        t.join(timeout=1.0)
        assert waited == [1] and t.is_alive()
    t.join(timeout=10)
    assert not t.is_alive()


def test_a_runs_folder_where_no_lock_can_be_made_is_still_reused(runs):
    """As on a read-only or archived runs folder: the lock file cannot be created (here a file
    stands where its folder would go); finished stages are reused all the same."""
    import shutil as sh

    sh.rmtree(runs / ".locks", ignore_errors=True)
    (runs / ".locks").write_text("in the way")
    p, _ = _pipeline(runs)
    radial_stage(p)
    assert p.ran == [] and set(p.reused) == set(STAGES)
