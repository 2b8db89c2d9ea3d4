"""Experiment commands: `neurocb babble`, `neurocb train --stage dm`, `neurocb eval radial|deformable`.

Each runs the stages it needs through a `protocols.stages.Pipeline`, reusing every completed
stage whose key matches (pass `--force STAGE` to redo one), with a progress bar per stage.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

DEFAULT_EXPERIMENT = Path("experiments/radial.yaml")
DEFORMABLE_EXPERIMENT = Path("experiments/deformable.yaml")


def _experiment_path(path: Path) -> Path:
    """`path` as given; the default also resolves from a source checkout when run elsewhere."""
    if path in (DEFAULT_EXPERIMENT, DEFORMABLE_EXPERIMENT) and not path.exists():
        checkout = Path(__file__).resolve().parents[1] / path
        if checkout.exists():
            return checkout
    return path


def _experiment_config(experiment: Path, overrides, overlays=()):
    """The experiment as the command line gives it: the optimiser's overlays, then `--set`."""
    from .cli import _fail, _load
    from .config import ConfigError, ExperimentConfig
    from .optimise.overlay import overlay_overrides

    try:
        tuned = overlay_overrides(overlays or ())
    except ConfigError as exc:
        _fail(str(exc))
    return _load(_experiment_path(experiment), [*tuned, *(overrides or ())], expect=ExperimentConfig)


def _checked_force(force) -> set[str]:
    """The stages `--force` names, each one that exists (else a one-line error listing them)."""
    from .cli import _fail
    from .protocols.pipeline import stage_names

    unknown = sorted(set(force or ()) - set(stage_names()))
    if unknown:
        _fail(f"--force: no stage {', '.join(map(repr, unknown))}; the stages are {', '.join(stage_names())}")
    return set(force or ())


def _pipeline(experiment: Path, overrides, runs_dir, force, bar, overlays=(), jobs: int = 1):
    from .cli import out
    from .protocols.stages import Pipeline

    cfg = _experiment_config(experiment, overrides, overlays)

    def progress(description: str, total: int):
        task = bar.add_task(description, total=total)
        return lambda n: bar.advance(task, n)

    return Pipeline(cfg, root=runs_dir, progress=progress, force=_checked_force(force), jobs=jobs,
                    log=lambda m: out.print(m, markup=False, highlight=False))


def _guard(body):
    """Run a command body; user-facing failures become one line and an exit status."""
    from .cli import _fail, interrupted_status
    from .models.ideal import IdealFitError
    from .models.smith import LoopDesignError
    from .protocols.deformable import TargetSpacingError
    from .robot import MarkerNotSeen, UnreachableError
    from .robot import SimulationError as PhysicsError
    from .snn import NetworkTooLarge, SimulationError

    try:
        return body()
    except KeyboardInterrupt as exc:
        _fail("interrupted: the running stage is marked interrupted; finished stages are kept and "
              "the next run resumes from them", interrupted_status(exc))
    except NetworkTooLarge as exc:
        _fail(str(exc))
    except (SimulationError, PhysicsError, MarkerNotSeen, UnreachableError, TargetSpacingError, LoopDesignError,
            IdealFitError) as exc:
        _fail(f"failed: {type(exc).__name__}: {exc}", 1)


def register(app: typer.Typer) -> None:
    from .cli import RunsDirOption, SetOption, _progress, out

    force_option = typer.Option(None, "--force", help="Redo this stage even if cached (repeatable).")
    overlay_option = typer.Option(None, "--overlay", help="best.yaml of `neurocb optimise` to apply, "
                                  "before --set (repeatable, in stage order)")

    @app.command()
    def babble(experiment: Path = typer.Argument(DEFAULT_EXPERIMENT, help="An experiment config."),
               overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
               force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option) -> None:
        """Motor babbling: random joint targets, straight joint-space moves, every cycle sensed (a
        finished babbling run of the same config is reused; --force babble redoes it)."""
        from .protocols.pipeline import babble_stage

        with _progress() as bar:
            p = _pipeline(experiment, overrides, runs_dir, force, bar, overlay)
            run_dir = _guard(lambda: babble_stage(p))
        metrics = json.loads((run_dir / "metrics.json").read_text())
        out.print(f"babbling: {metrics['targets']} targets, {metrics['cycles']} control cycles "
                  f"({metrics['simulated_s']:.1f} s simulated) → {run_dir}", markup=False, highlight=False)

    @app.command()
    def train(experiment: Path = typer.Argument(DEFAULT_EXPERIMENT, help="An experiment config."),
              stage: str = typer.Option("dm", "--stage", help="dm (the differential map) or cb (the cerebellum)"),
              overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
              force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option) -> None:
        """Train a stage, running or reusing the stages before it; a finished run of the same stage,
        config and inputs is reused (--force STAGE redoes it)."""
        from .cli import _fail
        from .protocols.pipeline import cb_stage, dm_stage

        stages = {"dm": dm_stage, "cb": cb_stage}
        if stage not in stages:
            _fail(f"--stage: expected one of {', '.join(stages)}, got {stage!r}")
        with _progress() as bar:
            p = _pipeline(experiment, overrides, runs_dir, force, bar, overlay)
            run_dir = _guard(lambda: stages[stage](p))
        metrics = json.loads((run_dir / "metrics.json").read_text())
        if stage == "dm":
            check = metrics["map_check"]
            out.print(f"DM trained on {metrics['samples']} samples → {run_dir}", markup=False, highlight=False)
            out.print(f"map check (q̇ through MuJoCo's Jacobian vs v*): mean {check['mean_deg']:.1f}°, "
                      f"median {check['median_deg']:.1f}°, 90th percentile {check['p90_deg']:.1f}°, "
                      f"speed {check['speed_ratio_median']:.2f} × reference", markup=False, highlight=False)
        else:
            e = ", ".join(f"{x:.1f}" for x in metrics["e_pred_by_repetition_deg"])
            out.print(f"cerebellum trained on {len(metrics['trials'])} reaches → {run_dir}", markup=False, highlight=False)
            out.print(f"mean e_pred per training repetition (deg): {e}", markup=False, highlight=False)

    evaluate = typer.Typer(help="Run an evaluation experiment end to end.", no_args_is_help=True)
    app.add_typer(evaluate, name="eval")
    jobs_option = typer.Option(None, "--jobs", min=1, help="Worker processes for the test's conditions (default: "
                               "the cores available; 1: all in this process). The results do not depend on it.")

    @evaluate.command("deformable")
    def deformable(experiment: Path = typer.Argument(DEFORMABLE_EXPERIMENT, help="An experiment config."),
                   overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
                   force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option,
                   jobs: Optional[int] = jobs_option) -> None:
        """The deformable-object experiment: every stage it needs, then the cord's centroid to 10
        targets one after another, in every condition of the radial test."""
        from .analysis.deformable_report import write_deformable_figures
        from .protocols.deformable_eval import deformable_stage

        with _progress() as bar:
            p = _pipeline(experiment, overrides, runs_dir, force, bar, overlay, jobs or 1)
            run_dir = _guard(lambda: deformable_stage(p))
        metrics = json.loads((run_dir / "metrics.json").read_text())
        out.print(_deformable_table(metrics))
        out.print(_rates_table(metrics["rates"]["cerebellum_test"]))
        out.print("figures: " + ", ".join(str(f) for f in write_deformable_figures(run_dir)), markup=False, highlight=False)
        out.print(f"reused: {', '.join(p.reused) or 'nothing'}; ran: {', '.join(p.ran) or 'nothing'} → {run_dir}",
                  markup=False, highlight=False)

    @evaluate.command("radial")
    def radial(experiment: Path = typer.Argument(DEFAULT_EXPERIMENT, help="An experiment config."),
               overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
               force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option,
               sweep: Optional[str] = typer.Option(
                   None, "--sweep", help="FIELD=V1,V2,...: the whole experiment at each value (stages cached "
                   "per point), then a table and a figure of every condition against the value, e.g. "
                   "robot.sensors.dead_time_cycles=1,2,4,6,8"),
               jobs: Optional[int] = jobs_option) -> None:
        """The radial (8-target star) experiment: every stage it needs, then the reaches, every condition paired reach by reach."""
        from .analysis.radial_report import write_radial_figures
        from .protocols.evaluate import radial_stage
        from .protocols.parallel import default_jobs

        if sweep is not None:
            _radial_sweep(experiment, overrides, runs_dir, force, overlay, sweep, jobs or default_jobs())
            return
        with _progress() as bar:
            p = _pipeline(experiment, overrides, runs_dir, force, bar, overlay, jobs or default_jobs())
            run_dir = _guard(lambda: radial_stage(p))
        metrics = json.loads((run_dir / "metrics.json").read_text())
        figures = write_radial_figures(run_dir)
        out.print(_radial_table(metrics))
        out.print(_improvement_table(metrics))
        out.print(_rates_table(metrics["rates"]["cerebellum_test"]))
        out.print("figures: " + ", ".join(str(f) for f in figures), markup=False, highlight=False)
        out.print(f"reused: {', '.join(p.reused) or 'nothing'}; ran: {', '.join(p.ran) or 'nothing'} → {run_dir}",
                  markup=False, highlight=False)


def _deformable_table(metrics: dict) -> Table:
    """One row per target; each cell holds every condition's figure, in the caption's order; then
    each condition's totals beside the paper's."""
    conditions = list(metrics["conditions"])
    table = Table(title="deformable object: the centroid to each target, one after another")
    for col in ("target", "reached", "final error (mm)", "time (s)", "path (mm)"):
        table.add_column(col, justify="right")
    n = len(metrics["targets_m"])
    for k in range(n):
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


def _rates_table(measured: dict) -> Table:
    from .analysis.plots import rate_table_vs_paper

    table = Table(title="cerebellar firing rates during the test, beside the paper's")
    for col in ("population", "ours", "paper's model", "biology cited"):
        table.add_column(col)
    for row in rate_table_vs_paper(measured):
        table.add_row(*row)
    return table


def _num(x, scale: float = 1.0, fmt: str = ".2f", unit: str = "") -> str:
    """A figure for a table, or "–" where it does not exist (nothing reached, nothing to compare)."""
    if x is None or x != x:
        return "–"
    return f"{x * scale:{fmt}}{unit}"


def _improvement_table(metrics: dict) -> Table:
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
                         f"{dev['directions_better']} and {time['directions_better']} of {n} directions")
    soi = metrics.get("share_of_ideal")
    if soi:
        lines.append(f"share of the ideal model's gain over the lesion: deviation {_num(soi['max_deviation'])}, "
                     f"time {_num(soi['execution_time'])} (– where the ideal model gains nothing)")
    table.caption = "\n".join(lines)
    return table


def _radial_table(metrics: dict) -> Table:
    """One row per direction; each cell holds every condition's figure, in the caption's order."""
    conditions = list(metrics["conditions"])
    table = Table(title="radial reaching, per direction", caption="each cell: " + " / ".join(conditions))
    for col in ("direction", "success (%)", "max deviation (mm)", "execution time (s)"):
        table.add_column(col, justify="right")
    n = len(metrics["conditions"][conditions[0]]["per_direction"])
    fmt = lambda x, scale=1.0, p=1: "-" if x is None or x != x else f"{x * scale:.{p}f}"  # noqa: E731

    def cells(rows: list[dict]) -> list[str]:
        return [" / ".join(f"{100 * r['success']:.0f}" for r in rows),
                " / ".join(fmt(r["max_deviation_m"], 1000) for r in rows),
                " / ".join(fmt(r["execution_time_s"], p=2) for r in rows)]

    for k in range(n):
        table.add_row(f"{360 * k // n}°", *cells([metrics["conditions"][c]["per_direction"][k] for c in conditions]))
    table.add_row("mean", *cells([metrics["conditions"][c]["mean"] for c in conditions]), style="bold")
    return table


def _radial_sweep(experiment, overrides, runs_dir, force, overlay, sweep: str, jobs: int = 1) -> None:
    """`eval radial --sweep`: every point through the cached pipeline, then one sweep run directory
    with `sweep.json`, `sweep.md` and `figures/sweep.png`."""
    import yaml

    from .analysis import plots
    from .cli import _fail, _progress, out
    from .protocols.evaluate import radial_stage
    from .analysis.tables import sweep_markdown
    from .protocols.sweep import parse_sweep, run_sweep
    from .runs import start_run

    try:
        field, values = parse_sweep(sweep)
    except ValueError as exc:
        _fail(str(exc))
    _check_sweep_points(experiment, overrides, overlay, field, values)
    p0 = None

    def radial_for(point: str) -> Path:
        nonlocal p0
        with _progress() as bar:
            p = _pipeline(experiment, [*(overrides or ()), point], runs_dir, force, bar, overlay, jobs)
            p0 = p0 or p
            out.print(f"sweep point {point}", markup=False, highlight=False)
            return _guard(lambda: radial_stage(p))

    rows = run_sweep(field, values, radial_for)
    exp = p0.experiment
    table = sweep_markdown(field, rows)
    spec = {"field": field, "values": [yaml.safe_load(v) for v in values], "overrides": list(overrides or ())}
    with start_run(exp.name, "sweep", config_yaml=yaml.safe_dump(spec, sort_keys=False), config_hash="sweep",
                   seeds={"experiment": exp.seed}, root=runs_dir, mcap=False, metadata=spec) as run:
        (run.path / "sweep.md").write_text(table)
        figures = run.path / "figures"
        figures.mkdir(exist_ok=True)
        plots.sweep(field, rows).savefig(figures / "sweep.png")
        run.write_metrics({"field": field, "rows": rows})
    out.print(table, markup=False, highlight=False)
    out.print(f"sweep → {run.path}", markup=False, highlight=False)


def _check_sweep_points(experiment, overrides, overlay, field: str, values: list[str]) -> None:
    """Every point's config and control-law design, checked before any point runs: a bad value
    must not surface after the earlier points have spent minutes."""
    from .cli import _fail
    from .models.smith import LoopDesignError
    from .protocols.pipeline import check_task, law_gains
    from .protocols.stages import Pipeline
    from .robot import UnreachableError
    from .snn import NetworkTooLarge

    for text in values:
        cfg = _experiment_config(experiment, [*(overrides or ()), f"{field}={text}"], overlay)
        try:
            law_gains(cfg)
            check_task(Pipeline(cfg))
        except (LoopDesignError, UnreachableError, NetworkTooLarge) as exc:
            _fail(f"--sweep point {field}={text}: {exc}")
