"""What the commands print of a stage's results, from its `metrics.json`: one function per table,
shared by the command that runs the stage and by `neurocb inspect`, which shows a finished run of
any stage the same way.

Every count says which figure it counts ("better in 8 of 8 directions by max deviation, 2 of 8
by execution time"), and every rate table says when the rates were measured.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rich.table import Table

PAPER = {"MF_max_hz": ("MF max (Hz)", "62"), "MF_active_mean_hz": ("MF mean of active (Hz)", "40"),
         "MF_Gmean_error": ("MF |G_mean − MF_nearest| (neurons)", "0"),
         "GC_active_mean": ("GC active per input", "6 ± 3"), "GC_active_sd": ("GC active per input, sd", "3"),
         "GC_max_hz": ("GC max (Hz)", "86"), "GgC_max_hz": ("GgC max (Hz)", "–"),
         "PC_SS_hz": ("PC simple spikes (Hz)", "70"), "PC_CS_hz": ("PC complex spikes (Hz)", "160"),
         "IO_mean_hz": ("IO mean (Hz)", "< 3"), "DCN_max_hz": ("DCN max (Hz)", "40"),
         "DCN_mean_hz": ("DCN mean (Hz)", "–"), "PC_mean_hz": ("PC mean during reaches (Hz)", "–"),
         "e_pred_mean_deg": ("e_pred, mean (°)", "–"),
         "e_pred_first_repeat_deg": ("e_pred, 1st repeat (°)", "–"),
         "e_pred_last_repeat_deg": ("e_pred, last repeat (°)", "falls"),
         "execution_time_mean_s": ("execution time Δ (s)", "–"), "reached_fraction": ("reaches on target", "–")}
TERMS = {"O1_1": "mean |MF max − desired|", "O1_2": "mean |G_mean − MF_nearest|",
         "O2_1": "mean |GC max − desired|", "O2_2": "mean |GgC max − desired|", "O2_3": "mean |Λ_n − 1| (active GC)",
         "O2_4": "0.3 μ_max + 0.7 μ_mean (repetitions)", "O3_1": "mean |SS − fr_SS|", "O3_2": "mean |CS − fr_CS|",
         "O3_3": "mean XNOR(A(PC+j), A(PC−j))", "O4_1": "mean e_pred (rad)",
         "O4_2": "1 − 0.33 per fall of mean e_pred", "O4_3": "1 − 0.33 per fall of Δ",
         "O4_4": "mean |DCN max − desired|", "O4_5": "mean XNOR(A(DCN+j), A(DCN−j))",
         "O4_6": "mean XNOR(A(DCN±j), A(PC±j))"}


def _num(x, scale: float = 1.0, fmt: str = ".2f", unit: str = "") -> str:
    """A figure for a table, or "–" where it does not exist (nothing reached, nothing to compare)."""
    if x is None or x != x:
        return "–"
    return f"{x * scale:{fmt}}{unit}"


def _fmt(x) -> str:
    if x is None:
        return "–"
    return f"{x:.4g}" if isinstance(x, float) else str(x)


# ---------------------------------------------------------------------------------------------
# Firing rates


def population_rates(populations: Mapping[str, Mapping[str, float]], title: str) -> Table:
    """Per-population mean and max rate and the active fraction (a `simulate` run's metrics)."""
    table = Table(title=title)
    for col in ("population", "mean (Hz)", "max (Hz)", "active"):
        table.add_column(col, justify="left" if col == "population" else "right")
    for pop, r in populations.items():
        table.add_row(pop, f"{r['mean_hz']:.1f}", f"{r['max_hz']:.1f}", f"{100 * r['active_frac']:.0f} %")
    return table


def rates_vs_paper(measured: Mapping[str, Mapping[str, Any]], during: str,
                   over: Mapping[str, Any] | None = None, *, window: str | None = None) -> Table:
    """Our rates beside the paper's model and the biology it cites (docs/model.md §10), titled with
    the window they were measured over: `window` in words if given, else `over` (``metrics.json``'s
    ``rates_over``, where the run states it: what and how many seconds of network time), else
    `during` ("the test")."""
    from ..analysis.plots import rate_table_vs_paper
    from ..analysis.rates import stated_window

    table = Table(title=f"cerebellar firing rates {window or stated_window(over, during)}, beside the paper's")
    for col in ("population", "ours", "paper's model", "biology cited"):
        table.add_column(col)
    for row in rate_table_vs_paper(measured):
        table.add_row(*row)
    return table


# ---------------------------------------------------------------------------------------------
# The experiment's stages


def babble_summary(metrics: Mapping[str, Any]) -> str:
    return (f"babbling: {metrics['targets']} targets, {metrics['cycles']} control cycles "
            f"({metrics['simulated_s']:.1f} s simulated)")


def dm_summary(metrics: Mapping[str, Any]) -> list[str]:
    check = metrics["map_check"]
    return [f"DM trained on {metrics['samples']} samples",
            f"map check (q̇ through MuJoCo's Jacobian vs v*): mean {check['mean_deg']:.1f}°, "
            f"median {check['median_deg']:.1f}°, 90th percentile {check['p90_deg']:.1f}°, "
            f"speed {check['speed_ratio_median']:.2f} × reference"]


def cb_summary(metrics: Mapping[str, Any]) -> list[str]:
    e = ", ".join(f"{x:.1f}" for x in metrics["e_pred_by_repetition_deg"])
    return [f"cerebellum trained on {len(metrics['trials'])} reaches",
            f"mean e_pred per training repetition (deg): {e}"]


def improvement_table(metrics: Mapping[str, Any]) -> Table:
    """Ours beside the paper's: "reduced by" as (DM − DMCB)/DMCB, the plain ratio, e_pred; then the
    controls: the lesioned cerebellum, the ideal model and the cerebellum's share of its gain."""
    n = len(metrics["targets_m"])
    table = Table(title="what the cerebellum buys, beside the paper")
    for col in ("figure", "DM", "DM+CB", "reduced by", "ratio DM/DMCB", "directions better", "paper"):
        table.add_column(col, justify="left" if col == "figure" else "right")
    for key, unit, scale, paper in (("max_deviation", "mm", 1000.0, "max_deviation_improvement_pct"),
                                     ("execution_time", "s", 1.0, "execution_time_improvement_pct")):
        m = metrics["improvement"][key]
        table.add_row(f"{key.replace('_', ' ')} ({unit})", _num(m["dm"], scale), _num(m["dmcb"], scale),
                      _num(m["reduction_pct"], fmt=".0f", unit=" %"), _num(m["ratio"]),
                      f"{m['directions_better']} of {n}", f"≈ {metrics['paper'][paper]:.0f} %")
    e = ", ".join(_num(x, fmt=".0f", unit="°") for x in metrics["e_pred_by_training_repetition_deg"])
    lines = [f"mean e_pred per training repetition: {e}"]
    for name, label in (("cerebellum_share", "lesioned"), ("ideal_vs_intact", "ideal")):
        share = metrics.get(name)
        if share:
            dev, time = share["max_deviation"], share["execution_time"]
            lines.append(f"{'cerebellum lesioned (ṽ ≡ 0)' if label == 'lesioned' else 'ideal forward model'}: "
                         f"{_num(dev[label], 1000)} mm, {_num(time[label])} s; the intact cerebellum is better in "
                         f"{dev['directions_better']} of {n} directions by max deviation, "
                         f"{time['directions_better']} of {n} by execution time")
    soi = metrics.get("share_of_ideal")
    if soi:
        lines.append(f"share of the ideal model's gain over the lesion: deviation {_num(soi['max_deviation'])}, "
                     f"time {_num(soi['execution_time'])} (– where the ideal model gains nothing)")
    table.caption = "\n".join(lines)
    return table


def radial_table(metrics: Mapping[str, Any]) -> Table:
    """One row per direction; each cell holds every condition's figure, in the caption's order."""
    conditions = list(metrics["conditions"])
    table = Table(title="radial reaching, per direction", caption="each cell: " + " / ".join(conditions))
    for col in ("direction", "success (%)", "max deviation (mm)", "execution time (s)"):
        table.add_column(col, justify="right")
    n = len(metrics["conditions"][conditions[0]]["per_direction"])

    def cells(rows: list[dict]) -> list[str]:
        return [" / ".join(f"{100 * r['success']:.0f}" for r in rows),
                " / ".join(_num(r["max_deviation_m"], 1000, ".1f") for r in rows),
                " / ".join(_num(r["execution_time_s"]) for r in rows)]

    for k in range(n):
        table.add_row(f"{360 * k // n}°", *cells([metrics["conditions"][c]["per_direction"][k] for c in conditions]))
    table.add_row("mean", *cells([metrics["conditions"][c]["mean"] for c in conditions]), style="bold")
    return table


def radial_tables(metrics: Mapping[str, Any]) -> list[Table]:
    """What `eval radial` prints of its test: per direction, against the paper, the test's rates."""
    over = (metrics.get("rates_over") or {}).get("cerebellum_test")
    return [radial_table(metrics), improvement_table(metrics),
            rates_vs_paper(metrics["rates"]["cerebellum_test"], "the test", over)]


def deformable_table(metrics: Mapping[str, Any]) -> Table:
    """One row per target, each cell every condition's figure in the caption's order; then each
    condition's totals beside the paper's."""
    conditions = list(metrics["conditions"])
    table = Table(title="deformable object: the centroid to each target, one after another")
    for col in ("target", "reached", "final error (mm)", "time (s)", "path (mm)"):
        table.add_column(col, justify="right")
    for k in range(len(metrics["targets_m"])):
        rows = [metrics["conditions"][c]["per_target"][k] for c in conditions]
        table.add_row(str(k), " / ".join("yes" if r["reached"] else "no" for r in rows),
                      " / ".join(_num(r["final_error_m"], 1000, ".1f") for r in rows),
                      " / ".join(_num(r["time_s"]) for r in rows),
                      " / ".join(_num(r["path_length_m"], 1000, ".0f") for r in rows))
    lines = [f"each cell: {' / '.join(conditions)}; reached: the camera's centroid within "
             f"{metrics['success_tolerance_m'] * 1000:g} mm before {metrics['timeout_s']:g} s"]
    for c in conditions:
        m = metrics["conditions"][c]
        paper = metrics["paper"].get(c)
        beside = f" (paper: {paper['reached']} of {paper['targets']}, {paper['reading']})" if paper else ""
        lines.append(f"{c}: {m['reached']} of {m['targets']} reached, mean final error "
                     f"{_num(m['mean']['final_error_m'], 1000, '.1f')} mm (cord's points: "
                     f"{_num(m['mean']['final_error_true_m'], 1000, '.1f')} mm){beside}")
    table.caption = "\n".join(lines)
    return table


def deformable_tables(metrics: Mapping[str, Any]) -> list[Table]:
    """What `eval deformable` prints of its test: per target, the totals beside the paper's, the rates."""
    over = (metrics.get("rates_over") or {}).get("cerebellum_test")
    return [deformable_table(metrics), rates_vs_paper(metrics["rates"]["cerebellum_test"], "the test", over)]


def adapt_table(metrics: Mapping[str, Any]) -> Table:
    """One row per condition: the adaptation figures of `analysis.adaptation` (deviations in mm)."""
    spec = metrics["perturbation"]
    what = "no perturbation" if spec["kind"] == "none" else f"{spec['kind']} {spec['degrees']:g}°"
    n = len(metrics["targets_m"])
    table = Table(title=f"adaptation ({what}): deviation of the reported path", caption=(
        f"excess: mean deviation of a block's first pass ({n} reaches) over the baseline; recovery: share of the "
        "perturbation's first excess gone by its second pass; aftereffect: washout's first pass bowing opposite "
        "to the perturbation's first error; savings: re-exposure's excess ÷ the perturbation's"))
    for col in ("condition", "baseline (mm)", "first excess (mm)", "recovery", "end (mm)", "aftereffect (mm)",
                "savings"):
        table.add_column(col, justify="right")
    for label, c in metrics["conditions"].items():
        s = c["summary"]
        table.add_row(label, _num(s["baseline_m"], 1000, ".1f"), _num(s["first_excess_m"], 1000, ".1f"),
                      _num(s["recovery"]), _num(s["end_m"], 1000, ".1f"), _num(s["aftereffect_m"], 1000, ".2f"),
                      _num(s["savings_ratio"]))
    return table


def adapt_tables(metrics: Mapping[str, Any]) -> list[Table]:
    """What `eval adapt` prints of its test: the adaptation figures, the test's rates."""
    over = (metrics.get("rates_over") or {}).get("cerebellum_test")
    tables = [adapt_table(metrics)]
    if metrics["rates"].get("cerebellum_test"):
        tables.append(rates_vs_paper(metrics["rates"]["cerebellum_test"], "the test", over))
    return tables


# ---------------------------------------------------------------------------------------------
# The optimiser's stages


def study_tables(study: Mapping[str, Any]) -> list[Table]:
    """The best hyperparameters beside the starting point's, and every term and statistic
    before/after; `study` is a stage's ``metrics.json`` (or a `StudyResult` as a dict)."""
    from ..optimise.objectives import label

    layer, n = study["layer"], study["n_trials"]
    params = Table(title=f"{layer}: best hyperparameters ({n} trials: the start and {n - 1} suggested; "
                         f"{study['n_failed']} failed)")
    for col in ("config path", "before", "best"):
        params.add_column(col, justify="left" if col == "config path" else "right")
    for path, value in study["best_params"].items():
        params.add_row(path, _fmt(study["baseline_params"].get(path)), _fmt(value))
    best, start = study["best"], study["baseline"]
    terms = Table(title=f"{layer}: objective terms (target 0)")
    for col in ("term", "what", "weight", "before", "after"):
        terms.add_column(col, justify="left" if col in ("term", "what") else "right")
    for key, after in best["terms"].items():
        terms.add_row(label(key), TERMS.get(key, ""), _fmt(study["weights"].get(key)),
                      _fmt(start["terms"].get(key)), _fmt(after))
    terms.add_row("f", "Σ w·O", "", _fmt(start["loss"]), _fmt(best["loss"]))
    stats = Table(title=f"{layer}: firing statistics vs the paper")
    for col in ("statistic", "before", "after", "paper"):
        stats.add_column(col, justify="left" if col == "statistic" else "right")
    for key, after in best["stats"].items():
        name, paper = PAPER.get(key, (key, "–"))
        stats.add_row(name, _fmt(start["stats"].get(key)), _fmt(after), paper)
    return [params, terms, stats]


def start_comparison(study: Mapping[str, Any]) -> str:
    """One line: the objective f at the starting point (trial 0), at the best searched trial and
    in best.yaml, so that a study that found nothing better says so."""
    n = study["n_trials"] - 1
    searched = study["best_searched"]
    best = ("no searched trial succeeded" if searched is None
            else f"best of {n} searched trial{'s' if n != 1 else ''}: {_fmt(searched['loss'])} (trial {searched['trial']})")
    start, best_loss, trial = study["baseline"]["loss"], study["best"]["loss"], study["best_trial"]
    if trial == 0:
        verdict = "best.yaml = the starting point (trial 0)"
    elif start > 0:
        verdict = f"best.yaml = trial {trial}, f {100 * (start - best_loss) / start:.0f} % below the start"
    else:
        verdict = f"best.yaml = trial {trial}"
    return f"{study['layer']}: f at the starting point (trial 0) {_fmt(start)}; {best}; {verdict}"


# ---------------------------------------------------------------------------------------------
# Any finished run


def stage_report(stage: str | None, metrics: Mapping[str, Any]) -> list[Table | str]:
    """What a finished run measured, by its stage, as the command that ran it printed it:
    `neurocb inspect` on any run directory."""
    stage = stage or ""
    if "populations" in metrics:                                    # simulate
        return [population_rates(metrics["populations"], "firing rates")]
    if stage == "babble" and "targets" in metrics:
        return [babble_summary(metrics)]
    if stage == "dm" and "map_check" in metrics:
        return dm_summary(metrics)
    if stage.startswith("cb") and "e_pred_by_repetition_deg" in metrics:
        out: list[Table | str] = cb_summary(metrics)
        if metrics.get("rates"):
            out.append(rates_vs_paper(metrics["rates"], "training", metrics.get("rates_over")))
        return out
    if stage == "radial" and "conditions" in metrics:
        return radial_tables(metrics)
    if stage == "deformable" and "conditions" in metrics:
        return deformable_tables(metrics)
    if stage == "adapt" and "conditions" in metrics:
        return adapt_tables(metrics)
    if stage.startswith("optimise-") and "best" in metrics:
        return [*study_tables(metrics), *([start_comparison(metrics)] if "best_trial" in metrics else [])]
    if metrics:
        return ["metrics.json: " + ", ".join(metrics)]
    return []
