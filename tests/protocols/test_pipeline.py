"""The experiment pipeline end to end on a tiny budget: every stage runs once, a second run reuses
every cached stage, a changed config reruns only what depends on it, and the same seed gives the
same trained weights bit for bit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from neurocb.analysis.radial_report import write_radial_figures
from neurocb.config import load_config
from neurocb.protocols import pipeline as pl
from neurocb.protocols.evaluate import radial_stage
from neurocb.protocols.stages import Pipeline
from neurocb.runs import read_topic, spike_raster, summarize

from budget import TINY

RADIAL = Path(__file__).resolve().parents[2] / "experiments" / "radial.yaml"


def _pipeline(root, extra=()):
    return Pipeline(load_config(RADIAL, TINY + list(extra)), root=root)


def test_stages_are_cached_and_invalidated_by_their_inputs(tmp_path):
    first = _pipeline(tmp_path)
    run_dir = radial_stage(first)
    assert first.ran == ["babble", "dm", "cb", "radial"]
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert list(metrics["conditions"]) == ["DM", "DM+CB", "CB lesioned", "ideal model"]
    assert set(metrics["cerebellum_share"]) == {"max_deviation", "execution_time"}
    assert set(metrics["share_of_ideal"]) == {"max_deviation", "execution_time"}
    topics = summarize(run_dir / "log.mcap")["topics"]
    assert {"/arm/ee", "/target", "/snn/PC/spikes", "/snn/IO/rate"} <= set(topics)
    ee, pc = topics["/arm/ee"], topics["/snn/PC/spikes"]
    phases = list(read_topic(run_dir / "log.mcap", "/protocol/phase"))
    cb_start = min(t for t, m in phases if m["phase"] == "DM+CB")
    lesioned = min(t for t, m in phases if m["phase"] == "CB lesioned")
    assert cb_start - 1e-3 <= pc["first_s"] and pc["last_s"] <= lesioned, (cb_start, lesioned, pc)
    times, _ = spike_raster(run_dir / "log.mcap", "GgC")
    assert times.size > 0 and times.min() >= cb_start - 1e-3
    figures = write_radial_figures(run_dir)
    assert [f.name for f in figures] == ["radial_training.png", "radial_test.png", "e_pred.png", "rates_vs_paper.png",
                                         "predictions.png"]
    assert all(f.stat().st_size > 10_000 for f in figures)

    again = _pipeline(tmp_path)
    assert radial_stage(again) == run_dir
    assert again.ran == [] and set(again.reused) == {"babble", "dm", "cb", "radial"}

    without = _pipeline(tmp_path, ["radial.lesion_control=false", "radial.ideal_control=false"])
    plain = json.loads((radial_stage(without) / "metrics.json").read_text())
    assert without.ran == ["radial"] and list(plain["conditions"]) == ["DM", "DM+CB"]
    assert {k: plain["conditions"][k] for k in ("DM", "DM+CB")} == {k: metrics["conditions"][k] for k in ("DM", "DM+CB")}

    changed = _pipeline(tmp_path, ["dm.training.epochs=2"])
    radial_stage(changed)
    assert changed.reused == ["babble"] and changed.ran == ["dm", "cb", "radial"]


def test_same_seed_same_dm_weights(tmp_path):
    weights = []
    for k in range(2):
        p = _pipeline(tmp_path / str(k))
        dm = pl.trained_dm(p)
        weights.append(dm.net.w.copy())
    np.testing.assert_array_equal(weights[0], weights[1])
    other = pl.trained_dm(_pipeline(tmp_path / "2", ["seed=1"]))
    assert not np.array_equal(weights[0], other.net.w)


def test_interrupted_stage_is_marked_and_resumed(tmp_path, monkeypatch):
    p = _pipeline(tmp_path)
    pl.babble_stage(p)

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pl, "samples_from_babbling", interrupt)
    with pytest.raises(KeyboardInterrupt):
        pl.dm_stage(_pipeline(tmp_path))
    statuses = {json.loads(f.read_text())["stage"]: json.loads(f.read_text())["status"]
                for f in (tmp_path / "radial").glob("*/run.json")}
    assert statuses == {"babble": "completed", "dm": "interrupted"}
    monkeypatch.undo()
    resumed = _pipeline(tmp_path)
    pl.dm_stage(resumed)
    assert resumed.reused == ["babble"] and resumed.ran == ["dm"]


@pytest.mark.parametrize("name", ["radial_paper.yaml", "radial_lesions.yaml"])
def test_the_other_shipped_experiments_run_end_to_end(tmp_path, name):
    """The paper's wiring (its law, its mossy layout) and the lesion experiment, on the tiny budget."""
    exp = load_config(RADIAL.parent / name, TINY + (["radial.cell_lesions=[golgi, pf_plasticity]"]
                                                    if name == "radial_lesions.yaml" else []))
    p = Pipeline(exp, root=tmp_path)
    metrics = json.loads((radial_stage(p) / "metrics.json").read_text())
    if name == "radial_paper.yaml":
        assert metrics["control_law"]["law"] == "paper" and metrics["prediction_delay_cycles"] == 3
        assert list(metrics["conditions"]) == ["DM", "DM+CB", "CB lesioned", "ideal model"]
    else:
        assert set(metrics["cell_lesions"]) == {"Golgi cells removed", "PF plasticity frozen"}
        assert {"cb", "cb-golgi", "cb-pf-plasticity"} <= set(p.ran)


def test_training_reaches_come_back_in_the_order_they_ran(tmp_path):
    """`training_reaches` reads a CB stage's training file in its writing order (repetition by
    repetition), not sorted by direction, with every signal of each reach."""
    import numpy as np

    from neurocb.protocols.pipeline import training_reaches

    ran = [(k, r) for r in range(2) for k in (0, 3, 1)]
    arrays = {}
    for i, (k, r) in enumerate(ran):
        arrays[f"{k}/{r}/signal/q"] = np.full((4, 2), i, float)
        arrays[f"{k}/{r}/signal/v_hat"] = np.full((4, 2), -i, float)
        arrays[f"{k}/{r}/v_sensed"] = np.full((4, 2), 10 * i, float)
        arrays[f"{k}/{r}/t_s"] = np.arange(4.0)
    np.savez_compressed(tmp_path / "cb_training.npz", **arrays)
    got = training_reaches(tmp_path / "cb_training.npz")
    assert [(g["direction"], g["repetition"]) for g in got] == ran
    for i, g in enumerate(got):
        assert set(g["signals"]) == {"q", "v_hat"}
        assert g["signals"]["q"][0, 0] == i and g["signals"]["v_hat"][0, 0] == -i and g["sensed"][0, 0] == 10 * i
