"""The network recorder's batched MCAP layout, read back and checked against the spikes fed in."""

from __future__ import annotations

import numpy as np
import pytest

from neurocb.protocols.recording import McapRecorder
from neurocb.runs import McapLogger, read_topic, spike_raster, summarize
from neurocb.snn.network import PopulationView


class _Net:
    """Two populations in one index space, as the recorder sees a Network."""

    def __init__(self):
        self.t = 0
        self.pops = {"A": PopulationView("A", 0, 6, {"x+": slice(0, 2), "x-": slice(2, 6)}),
                     "B": PopulationView("B", 6, 3, {})}


def _feed(recorder, net, rng, n_steps, chunk=33):
    """Random spikes over `n_steps` 1 ms steps, handed over in chunks like a control loop."""
    fired = rng.random((n_steps, 9)) < 0.1
    steps, neurons = np.nonzero(fired)
    steps = steps + net.t
    for c0 in range(0, n_steps, chunk):
        n = min(chunk, n_steps - c0)
        sel = (steps >= net.t) & (steps < net.t + n)
        recorder.record_chunk(net.t, n, steps[sel], neurons[sel])
        net.t += n
    return steps, neurons


def _recorded(tmp_path, seed, n_steps):
    """A log of `n_steps` random steps through a recorder of both populations: its path and the
    spikes fed in."""
    net = _Net()
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        rec = McapRecorder(net, log)
        steps, neurons = _feed(rec, net, np.random.default_rng(seed), n_steps)
        rec.close()
    return path, steps, neurons


def test_batches_hold_exact_spikes_and_window_rates(tmp_path):
    path, steps, neurons = _recorded(tmp_path, 15, 2500)
    counts = {t: v["count"] for t, v in summarize(path)["topics"].items()}
    assert counts == {"/snn/A/spikes": 3, "/snn/B/spikes": 3, "/snn/A/rate": 3, "/snn/B/rate": 3}
    t, n = spike_raster(path, "B")
    in_b = neurons >= 6
    np.testing.assert_allclose(t, steps[in_b] * 1e-3, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(n, neurons[in_b] - 6)

    batches = list(read_topic(path, "/snn/A/rate"))
    assert [round(tb, 9) for tb, _ in batches] == [0.0, 1.0, 2.0]
    times = np.concatenate([m["t"] for _, m in batches])
    np.testing.assert_allclose(times, np.arange(250) * 0.01, atol=1e-12)
    assert batches[-1][1]["t_end"] == pytest.approx(2.5)
    mean = np.concatenate([m["mean_hz"] for _, m in batches])
    xplus = np.concatenate([m["assemblies"][0]["mean_hz"] for _, m in batches])
    in_a = neurons < 6
    window = steps // 10
    np.testing.assert_allclose(mean, np.bincount(window[in_a], minlength=250) * 100.0 / 6)
    np.testing.assert_allclose(xplus, np.bincount(window[neurons < 2], minlength=250) * 100.0 / 2)
    assert [a["name"] for a in batches[0][1]["assemblies"]] == ["x+", "x-"]
    last = (steps >= 2000) & in_a
    np.testing.assert_allclose(batches[-1][1]["rate_hz"], np.bincount(neurons[last], minlength=6) * 2.0)
    assert list(read_topic(path, "/snn/B/rate"))[0][1]["assemblies"] == []


def test_align_ends_a_batch_and_shifts_log_time(tmp_path):
    rng = np.random.default_rng(15)
    net = _Net()
    path = tmp_path / "log.mcap"
    with McapLogger(path) as log:
        rec = McapRecorder(net, log, populations=["B"])
        _feed(rec, net, rng, 400)
        rec.align(10.0)
        steps, neurons = _feed(rec, net, rng, 300)
        rec.close()
    batches = list(read_topic(path, "/snn/B/rate"))
    assert [(round(tb, 9), len(m["t"]), m["t_end"]) for tb, m in batches] == [(0.0, 40, 0.4), (10.0, 30, 10.3)]
    t, _ = spike_raster(path, "B")
    late = t[t >= 10.0]
    np.testing.assert_allclose(late, (steps[neurons >= 6] - 400) * 1e-3 + 10.0, atol=1e-9)


def test_batch_must_be_whole_windows():
    with pytest.raises(ValueError, match="whole number"):
        McapRecorder(_Net(), None, window_ms=10, batch_ms=995)


def test_the_recorder_describes_each_population_before_its_first_batch(tmp_path):
    from neurocb.runs import read_populations

    path, _, neurons = _recorded(tmp_path, 3, 1200)
    pops = read_populations(path)
    assert list(pops) == ["A", "B"]
    a, b = pops["A"], pops["B"]
    assert (a.n, a.first_neuron, a.assemblies) == (6, 0, {"x+": (0, 2), "x-": (2, 6)})
    assert (b.n, b.first_neuron, b.assemblies) == (3, 6, {})
    assert a.dt_s == 1e-3 and a.window_s == 0.01
    np.testing.assert_array_equal(b.spike_counts(), np.bincount(neurons[neurons >= 6] - 6, minlength=3))
    np.testing.assert_allclose(a.batches, [[0.0, 1.0], [1.0, 1.2]])
    assert list(a.assembly_labels()) == ["x+", "x+", "x-", "x-", "x-", "x-"]
