"""Figure functions: right number of axes, the data drawn equals the data given, paper values."""

from __future__ import annotations

import hashlib
import io
import time

import numpy as np
import pytest
from matplotlib.collections import PathCollection
from matplotlib.figure import Figure

from neurocb.analysis import plots
from neurocb.analysis.reference import PAPER_RATES, reference_for


@pytest.fixture
def rng(request: pytest.FixtureRequest) -> np.random.Generator:
    """A generator seeded from the test's node id, so a failure reproduces."""
    digest = hashlib.sha256(request.node.nodeid.encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=60)
    data = buf.getvalue()
    assert data.startswith(b"\x89PNG")
    return data


def _lines(ax, prefix: str):
    return [line for line in ax.get_lines() if (line.get_gid() or "").startswith(prefix)]


def _spikes(rng, n, count, t1=2.0):
    t = np.sort(rng.uniform(0, t1, count))
    return t, rng.integers(0, n, count)


# -------------------------------------------------------------------------------- raster
def test_raster_panels_offsets_and_heights(rng):
    sizes = {"MF": 40, "GC": 1500, "PC": 12}
    spikes = {p: _spikes(rng, n, 500) for p, n in sizes.items()}
    fig = plots.raster(spikes, sizes, 0.0, 2.0,
                       assemblies={"MF": {"q1": (0, 10), "q2": (10, 20), "vx": (20, 30), "vy": (30, 40)}})
    assert isinstance(fig, Figure)
    axes = fig.get_axes()
    assert len(axes) == 3
    for ax, pop in zip(axes, sizes):
        (coll,) = [c for c in ax.collections if isinstance(c, PathCollection)]
        t, n = spikes[pop]
        np.testing.assert_array_equal(coll.get_offsets(), np.column_stack([t, n]))
        assert ax.get_ylim() == (-0.5, sizes[pop] - 0.5)
        assert pop in ax.get_ylabel()
    assert axes[0].get_xlim() == (0.0, 2.0)
    assert "time (s)" in axes[-1].get_xlabel()
    # GC (1500) taller than MF (40) taller than PC (12), but not in proportion to N
    heights = [ax.get_position().height for ax in axes]
    _png(fig)
    heights = [ax.get_position().height for ax in axes]
    assert heights[1] > heights[0] > heights[2]
    assert heights[1] / heights[2] < 3
    # assembly labels drawn next to MF
    labels = {t.get_text() for t in axes[0].texts}
    assert labels == {"q1", "q2", "vx", "vy"}


def test_raster_window_and_missing_population(rng):
    t, n = _spikes(rng, 10, 200, t1=3.0)
    fig = plots.raster({"IO": (t, n)}, {"IO": 12, "DCN": 12}, t0=1.0, t1=2.0)
    io_ax, dcn_ax = fig.get_axes()
    keep = (t >= 1.0) & (t <= 2.0)
    np.testing.assert_array_equal(io_ax.collections[0].get_offsets(), np.column_stack([t[keep], n[keep]]))
    assert len(dcn_ax.collections[0].get_offsets()) == 0  # no spikes: empty panel, not an error
    _png(fig)


def test_raster_rejects_mismatched_arrays():
    with pytest.raises(ValueError, match="MF"):
        plots.raster({"MF": (np.zeros(3), np.zeros(2))}, {"MF": 4})


def test_raster_is_fast_for_a_million_spikes(rng):
    t, n = _spikes(rng, 1500, 1_000_000, t1=10.0)
    start = time.perf_counter()
    _png(plots.raster({"GC": (t, n)}, {"GC": 1500}, 0.0, 10.0))
    assert time.perf_counter() - start < 5.0


# ------------------------------------------------------------------------------ rates
def test_population_rates_data_and_paper_lines(rng):
    t = np.arange(200) * 0.01
    rates = {"MF": rng.uniform(10, 20, 200), "GgC": rng.uniform(200, 230, 200),
             "PC": rng.uniform(50, 90, 200), "IO": rng.uniform(0, 3, 200), "DCN": rng.uniform(0, 40, 200)}
    fig = plots.population_rates(t, rates)
    axes = fig.get_axes()
    assert len(axes) == len(rates)
    for ax, pop in zip(axes, rates):
        (line,) = _lines(ax, "mean:")
        np.testing.assert_array_equal(line.get_xdata(), t)
        np.testing.assert_array_equal(line.get_ydata(), rates[pop])
        ref = reference_for(pop)
        paper = sorted(line.get_ydata()[0] for line in _lines(ax, "paper:"))
        assert paper == sorted(v.paper_hz for v in ref.values) if ref else paper == []
    ax_mf = axes[0]
    assert sorted(line.get_ydata()[0] for line in _lines(ax_mf, "paper:")) == [40.0, 62.0]
    assert sorted(line.get_ydata()[0] for line in _lines(axes[2], "paper:")) == [70.0, 160.0]
    assert [line.get_ydata()[0] for line in _lines(axes[3], "paper:")] == [3.0]
    assert [line.get_ydata()[0] for line in _lines(axes[4], "paper:")] == [40.0]
    # biology: DCN's 30–50 Hz is a band, IO's ≈ 1 Hz a line
    (band,) = [p for p in axes[4].patches if p.get_gid() == "biology:max"]
    ys = band.get_patch_transform().transform(band.get_path().vertices)[:, 1]
    assert (ys.min(), ys.max()) == (30.0, 50.0)
    (bio_io,) = _lines(axes[3], "biology:")
    assert bio_io.get_ydata()[0] == 1.0
    assert "time (s)" in axes[-1].get_xlabel()
    _png(fig)


def test_population_rates_smoothing_max_and_no_reference(rng):
    t = np.arange(100) * 0.01
    r = rng.uniform(0, 50, 100)
    mt, mr = t, r + 10
    fig = plots.population_rates({"GC": t}, {"GC": r}, max_rates={"GC": (mt, mr)}, smooth_s=0.05,
                                 reference=False)
    (ax,) = fig.get_axes()
    np.testing.assert_array_equal(_lines(ax, "mean:")[0].get_ydata(), r)
    smooth = _lines(ax, "smooth:")[0].get_ydata()
    np.testing.assert_allclose(smooth[10], r[8:13].mean())
    np.testing.assert_array_equal(_lines(ax, "max:")[0].get_ydata(), mr)
    assert _lines(ax, "paper:") == []
    _png(fig)


def test_moving_average_keeps_constants_and_handles_2d():
    np.testing.assert_allclose(plots.moving_average(np.full(7, 3.0), 5), 3.0)
    x = np.arange(10.0)[:, None] * np.array([1.0, 2.0])
    out = plots.moving_average(x, 3)
    np.testing.assert_allclose(out[1:-1], x[1:-1])
    np.testing.assert_allclose(out[0], [0.5, 1.0])


def test_rate_table_vs_paper():
    rows = plots.rate_table_vs_paper({
        "MF": {"mean_hz": 15.7, "max_hz": 38.5, "active_frac": 0.5},
        "BC": {"mean_hz": 167.0, "max_hz": 169.0},
        "DCN": {"mean_hz": 8.1, "max_hz": 9.0},
    })
    assert [r.population for r in rows] == ["MF", "BC", "DCN"]
    mf, bc, dcn = rows
    assert mf == ("MF", mf.ours, "max 62 Hz; mean of active 40 Hz", "60 ± 35 Hz; 20 ± 21 Hz")
    assert "15.7" in mf.ours and "38.5" in mf.ours and "31.4" in mf.ours  # 15.7 / 0.5 active
    assert bc.paper == "–" and bc.biology == "–"
    assert dcn.paper == "max 40 Hz" and dcn.biology == "30–50 Hz"


def test_rates_vs_paper_bars_dots_and_reference_ticks():
    measured = {"MF": {"mean_hz": 12.0, "max_hz": 23.0}, "GgC": {"mean_hz": 227.0, "max_hz": 229.0},
                "DCN": {"mean_hz": 0.0, "max_hz": 115.0}}
    ax = plots.rates_vs_paper(measured).axes[0]
    bars = {p.get_gid(): p for p in ax.patches if p.get_gid()}
    dots = {line.get_gid(): line for line in ax.lines if line.get_gid()}
    for pop, m in measured.items():
        bar = bars[f"{pop}:mean"]
        assert bar.get_x() + bar.get_width() == pytest.approx(max(m["mean_hz"], 0.05))
        assert dots[f"{pop}:max"].get_xdata()[0] == m["max_hz"]
    assert bars["MF:mean"].get_y() > bars["DCN:mean"].get_y()  # first population on top
    ticks = {float(line.get_xdata()[0]) for line in ax.lines if line.get_linestyle() == "--"}
    assert ticks == {62.0, 40.0}  # MF max and mean of active; DCN max is 40 too; GgC has none
    assert ax.get_xscale() == "log"


def test_reference_table_is_spec_10():
    values = {p: {v.stat: v.paper_hz for v in ref.values} for p, ref in PAPER_RATES.items()}
    assert values == {"MF": {"max": 62, "mean_active": 40}, "GC": {"max": 86},
                      "PC": {"simple": 70, "complex": 160}, "IO": {"upper": 3}, "DCN": {"max": 40}}
    assert PAPER_RATES["MF"].values[0].biology_hz == (25, 95)
    assert PAPER_RATES["DCN"].values[0].biology_hz == (30, 50)
    assert reference_for("dcn") is PAPER_RATES["DCN"] and reference_for("GgC") is None


# ---------------------------------------------------------------------------- reaching
def _star(rng):
    centre = np.array([0.30, -0.10])
    angles = np.arange(8) * np.pi / 4
    targets = centre + 0.07 * np.column_stack([np.cos(angles), np.sin(angles)])
    paths = {label: [centre + np.linspace(0, 1, 30)[:, None] * (tg - centre)
                     + rng.normal(0, 0.002, (30, 2)) for tg in targets]
             for label in ("DM", "DM+CB")}
    return centre, targets, paths


def test_radial_star_draws_paths_in_cm_relative_to_centre(rng):
    centre, targets, paths = _star(rng)
    fig = plots.radial_star(centre, targets, paths)
    (ax,) = fig.get_axes()
    for label, colour in (("DM", "black"), ("DM+CB", "tab:red")):
        lines = _lines(ax, f"{label}:")
        assert len(lines) == 8
        for line, path in zip(lines, paths[label]):
            np.testing.assert_allclose(line.get_xydata(), (path - centre) * 100.0)
            assert line.get_color() == colour
    desired = _lines(ax, "desired:")
    assert len(desired) == 8 and all(line.get_color() == "tab:blue" for line in desired)
    np.testing.assert_allclose(desired[2].get_xydata(), [[0, 0], (targets[2] - centre) * 100])
    assert ax.get_aspect() == 1.0
    assert "(cm)" in ax.get_xlabel() and "(cm)" in ax.get_ylabel()
    (legend,) = fig.legends  # outside the axes: never over a path
    assert {t.get_text() for t in legend.get_texts()} == {"desired path", "DM alone", "DM + CB", "target",
                                                          "start (centre)"}
    _png(fig)


def test_radial_stars_one_panel_per_stage(rng):
    centre, targets, paths = _star(rng)
    fig = plots.radial_stars(centre, targets, {"start": paths, "middle": paths, "end": paths})
    axes = fig.get_axes()
    assert [ax.get_title() for ax in axes] == ["start", "middle", "end"]
    assert all(len(_lines(ax, "DM+CB:")) == 8 for ax in axes)
    _png(fig)


def test_series_plain_and_repetitions(rng):
    x = np.arange(1, 5)
    dm = rng.uniform(0.5, 1, 4)
    cb = rng.uniform(0, 0.5, (6, 4))
    fig = plots.series(x, {"DM": dm, "DM+CB": cb}, "trial", "mean e_pred (rad)")
    (ax,) = fig.get_axes()
    (line_dm,) = _lines(ax, "DM")[:1]
    np.testing.assert_array_equal(line_dm.get_xydata(), np.column_stack([x, dm]))
    (line_cb,) = [line for line in ax.get_lines() if line.get_gid() == "DM+CB"]
    np.testing.assert_allclose(line_cb.get_ydata(), cb.mean(axis=0))
    assert line_dm.get_color() == "black" and line_cb.get_color() == "tab:red"
    assert ax.get_xlabel() == "trial" and ax.get_ylabel() == "mean e_pred (rad)"
    with pytest.raises(ValueError):
        plots.series(x, {"DM": np.zeros(3)}, "trial", "e")
    _png(fig)


def test_phase_portrait_breaks_at_resets_and_nullclines():
    v = np.array([-65.0, -60.0, 30.0, -59.0, -55.0])
    u = np.array([-80.0, -79.0, -78.0, -72.0, -71.0])
    fig = plots.phase_portrait(v, u, b=1.24)
    (ax,) = fig.get_axes()
    (line,) = _lines(ax, "neuron:")
    xs, ys = line.get_xdata(), line.get_ydata()
    assert np.isnan(xs[3]) and np.isnan(ys[3])  # break between 30 and the reset to −59
    np.testing.assert_array_equal(xs[~np.isnan(xs)], v)
    np.testing.assert_array_equal(ys[~np.isnan(ys)], u)
    (uc,) = _lines(ax, "nullcline:u")
    np.testing.assert_allclose(uc.get_ydata(), 1.24 * uc.get_xdata())
    assert "(mV)" in ax.get_xlabel()
    two = plots.phase_portrait(np.column_stack([v, v]), np.column_stack([u, u]), labels=["PC0", "PC1"])
    assert len(_lines(two.get_axes()[0], "neuron:")) == 2
    _png(fig)


def test_trajectory_path_and_distance():
    t = np.linspace(0, 1, 11)
    xy = np.column_stack([0.3 + 0.05 * t, np.full(11, -0.1)])
    fig = plots.trajectory(t, xy, target_times_s=np.array([0.0, 0.5]),
                           targets_m=np.array([[0.35, -0.1], [0.30, -0.1]]))
    path_ax, time_ax = fig.get_axes()
    np.testing.assert_allclose(_lines(path_ax, "path")[0].get_xydata(), xy * 100)
    dist = _lines(time_ax, "distance")[0].get_ydata()
    np.testing.assert_allclose(dist[:5], (0.05 - 0.05 * t[:5]) * 100)
    np.testing.assert_allclose(dist[5:], 0.05 * t[5:] * 100)
    no_target = plots.trajectory(t, xy)
    assert len(no_target.get_axes()) == 2
    _png(fig)


def test_sweep_points_and_missed_markers():
    rows = [{"value": v, "conditions": {
        "DM": {"max_deviation_m": 0.005 * v, "execution_time_s": 2.0 + v, "success": 1.0},
        "DM+CB": {"max_deviation_m": 0.004 * v, "execution_time_s": None if v == 3 else 1.5, "success": 0.5 if v == 3 else 1.0},
    }} for v in (1, 2, 3)]
    fig = plots.sweep("robot.sensors.dead_time_cycles", rows)
    dev_ax, time_ax = fig.get_axes()
    dm_dev, cb_dev, missed = dev_ax.get_lines()
    np.testing.assert_allclose(dm_dev.get_ydata(), [5.0, 10.0, 15.0])
    np.testing.assert_allclose(missed.get_xydata(), [[3.0, 12.0]])
    assert np.isnan(time_ax.get_lines()[1].get_ydata()[2])
    assert "(mm)" in dev_ax.get_ylabel() and "(s)" in time_ax.get_ylabel()
    _png(fig)


def test_predictions_drawn_tau_cycles_later():
    sensed = np.column_stack([np.linspace(0, 1, 20), np.linspace(1, 0, 20)])
    pred = np.roll(sensed, -3, axis=0)
    fig = plots.predictions({"DM+CB, 0°": {"v_pred": pred, "v_sensed": sensed}}, 0.05, 3)
    ax_x, ax_y = fig.get_axes()
    sensed_line, pred_line = ax_x.get_lines()
    np.testing.assert_allclose(sensed_line.get_xydata(), np.column_stack([np.arange(20) * 0.05, sensed[:, 0]]))
    np.testing.assert_allclose(pred_line.get_xdata(), np.arange(3, 20) * 0.05)
    np.testing.assert_allclose(pred_line.get_ydata(), pred[:17, 0])
    assert "(s)" in ax_y.get_xlabel()
    _png(fig)


def test_public_figure_functions_stay_importable():
    for name in ("raster", "population_rates", "moving_average", "rate_table_vs_paper", "rates_vs_paper",
                 "radial_star", "radial_stars", "series", "phase_portrait", "trajectory", "sweep", "predictions",
                 "pop_colour", "POP_COLOURS", "REACH_COLOURS", "RateRow"):
        assert callable(getattr(plots, name)) or isinstance(getattr(plots, name), dict)


def test_distance_to_target_a_panel_per_phase_in_cm():
    t = np.linspace(0, 1, 5)
    panels = {"DM": [(t, 0.07 * (1 - t), 0), (t, 0.07 * (1 - t) ** 2, 1)], "DM+CB": [(t, 0.07 * (1 - t), 1)]}
    fig = plots.distance_to_target(panels, 2)
    dm, cb = fig.get_axes()
    np.testing.assert_allclose(_lines(dm, "DM:1")[0].get_xydata(), np.column_stack([t, 7 * (1 - t) ** 2]))
    assert _lines(cb, "DM+CB:0")[0].get_color() == _lines(dm, "DM:1")[0].get_color()  # colour = direction
    assert "(cm)" in dm.get_ylabel() and "(s)" in dm.get_xlabel()
    (legend,) = fig.legends
    assert [x.get_text() for x in legend.get_texts()] == ["0°", "180°"]
    _png(fig)


def test_rasters_compared_columns_share_populations(rng):
    on = {"MF": _spikes(rng, 40, 300, 1.0), "GC": _spikes(rng, 1500, 100, 1.0)}
    off = {"MF": on["MF"], "GC": _spikes(rng, 1500, 900, 1.0)}
    fig = plots.rasters_compared({"with": on, "without": off}, {"MF": 40, "GC": 1500}, ("MF", "GC"), 1.0)
    axes = np.array(fig.get_axes()).reshape(2, 2)
    (coll,) = axes[1, 1].collections
    np.testing.assert_array_equal(coll.get_offsets(), np.column_stack(off["GC"]))
    assert [ax.get_title() for ax in axes[0]] == ["with", "without"]
    assert f"mean {900 / 1500:.3g} Hz" in axes[1, 1].get_ylabel()
    _png(fig)


def test_rates_over_training_reference_lines_and_legend():
    fig = plots.rates_over_training([1, 2, 3], {"IO": [30, 28, 27], "DCN": [100, 90, 80]}, "repetition",
                                    test={"IO": 27.0, "DCN": 72.0})
    io, dcn = fig.get_axes()
    np.testing.assert_array_equal(_lines(dcn, "DCN")[0].get_ydata(), [100, 90, 80])
    assert _lines(io, "IO:test")[0].get_ydata()[0] == 27.0
    assert "(Hz)" in io.get_ylabel()
    texts = {x.get_text() for x in fig.legends[0].get_texts()}
    # IO's biology is one value (a dotted line), DCN's a range (a band): both in the legend
    assert {"paper's model", "biology cited (range)", "biology cited (value)", "ours, during the DM + CB test"} <= texts
    _png(fig)


def test_optimiser_progress_best_so_far():
    fig = plots.optimiser_progress({"optimise-mf": ([0, 1, 2, 3], [3.0, None, 1.5, 2.0])})
    (ax,) = fig.get_axes()
    best = [line for line in ax.get_lines() if line.get_gid() == "optimise-mf:best"][0]
    np.testing.assert_array_equal(best.get_ydata(), [3.0, 3.0, 1.5, 1.5])
    assert "failed trial (no loss)" in {x.get_text() for x in fig.legends[0].get_texts()}
    _png(fig)
