"""Experiment commands: `neurocb babble`, `neurocb train --stage dm`, `neurocb eval radial|deformable`.

Each runs the stages it needs through a `protocols.stages.Pipeline`, reusing every completed
stage whose key matches (pass `--force STAGE` to redo one), with a progress bar per stage.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer

from ..runs.atomic import atomic_write_text, save_figure
from . import tables
from .common import (Interruptible, RunsDirOption, SetOption, config_errors, err, fail, interrupted_status, narrate, out,
                     progress)

DEFAULT_EXPERIMENT = Path("experiments/radial.yaml")
DEFORMABLE_EXPERIMENT = Path("experiments/deformable.yaml")
ADAPT_EXPERIMENT = Path("experiments/adapt.yaml")
STAGES_HELP = ("babble (motor babbling), dm (DM training), cb (cerebellum training; cb-golgi, cb-basket, "
               "cb-pf-plasticity, cb-io-dcn-plasticity, cb-mf-dcn-plasticity: the lesioned cerebella of "
               "experiments/radial_lesions.yaml), radial, deformable or adapt (the test)")
"""The stages `--force` takes, as `protocols.pipeline.stage_names` lists them (a test checks)."""


def _experiment_path(path: Path) -> Path:
    """`path` as given; the default also resolves from a source checkout when run elsewhere."""
    if path in (DEFAULT_EXPERIMENT, DEFORMABLE_EXPERIMENT, ADAPT_EXPERIMENT) and not path.exists():
        checkout = Path(__file__).resolve().parents[2] / path
        if checkout.exists():
            return checkout
    return path


def _experiment_config(experiment: Path, overrides, overlays=()):
    """The experiment as the command line gives it: the optimiser's overlays, then `--set`."""
    from ..optimise.overlay import load_experiment

    with config_errors():
        return load_experiment(_experiment_path(experiment), overlays or (), overrides or ())


def _checked_force(force) -> set[str]:
    """The stages `--force` names, each one that exists (else a one-line error listing them)."""
    from ..protocols.pipeline import stage_names

    unknown = sorted(set(force or ()) - set(stage_names()))
    if unknown:
        fail(f"--force: no stage {', '.join(map(repr, unknown))}; the stages are {', '.join(stage_names())}")
    return set(force or ())


def _pipeline(experiment: Path, overrides, runs_dir, force, bar, overlays=(), jobs: int = 1):
    """The experiment's `Pipeline`, each stage a task of `bar`, its messages `narrate`d."""
    from ..protocols.stages import Pipeline

    cfg = _experiment_config(experiment, overrides, overlays)

    def progress(description: str, total: int):
        task = bar.add_task(description, total=total)
        return lambda n: bar.advance(task, n)

    return Pipeline(cfg, root=runs_dir, progress=progress, force=_checked_force(force), jobs=jobs,
                    log=narrate(bar))


def _guard(body):
    """Run a command body; user-facing failures become one line and an exit status."""
    from ..models.ideal import IdealFitError
    from ..models.smith import LoopDesignError
    from ..protocols.deformable import TargetSpacingError
    from ..protocols.pipeline import ReachError
    from ..robot import MarkerNotSeen, UnreachableError
    from ..robot import SimulationError as PhysicsError
    from ..snn import NetworkTooLarge, SimulationError

    try:
        return body()
    except KeyboardInterrupt as exc:
        fail("interrupted: the running stage is marked interrupted; finished stages are kept and "
              "the next run resumes from them", interrupted_status(exc))
    except NetworkTooLarge as exc:
        fail(str(exc))
    except ReachError as exc:
        fail(f"{'.'.join(exc.field)}: {exc}")
    except (SimulationError, PhysicsError, MarkerNotSeen, UnreachableError, TargetSpacingError, LoopDesignError,
            IdealFitError) as exc:
        fail(f"failed: {type(exc).__name__}: {exc}", 1)


def register(app: typer.Typer) -> None:
    """Add `babble`, `train` and `eval radial|deformable` to `app`."""
    force_option = typer.Option(None, "--force", metavar="STAGE",
                                help=f"Redo STAGE even if cached (repeatable). The stages: {STAGES_HELP}.")
    overlay_option = typer.Option(None, "--overlay", help="best.yaml of `neurocb optimise` to apply, "
                                  "before --set (repeatable, in stage order)")

    @app.command()
    def babble(experiment: Path = typer.Argument(DEFAULT_EXPERIMENT, help="An experiment config."),
               overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
               force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option) -> None:
        """Stage babble: motor babbling, random joint targets, every cycle sensed.

        Straight joint-space moves to random joint targets; a finished babbling run of the same
        config is reused (--force babble redoes it)."""
        from ..protocols.pipeline import babble_stage

        _, run_dir, metrics = _stage(babble_stage, experiment, overrides, runs_dir, force, overlay)
        out.print(f"{tables.babble_summary(metrics)} → {run_dir}", markup=False, highlight=False)

    @app.command()
    def train(experiment: Path = typer.Argument(DEFAULT_EXPERIMENT, help="An experiment config."),
              stage: str = typer.Option("dm", "--stage", help="dm (the differential map, after babble) or cb "
                                        "(the cerebellum, after babble and dm)"),
              overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
              force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option) -> None:
        """Stage dm or cb: train DM or the cerebellum, after the stages before it.

        The stages before it are run or reused; a finished run of the same stage, config and inputs
        is reused (--force STAGE redoes it)."""
        from ..protocols.pipeline import cb_stage, dm_stage

        stages = {"dm": dm_stage, "cb": cb_stage}
        if stage not in stages:
            fail(f"--stage: expected one of {', '.join(stages)}, got {stage!r}")
        _, run_dir, metrics = _stage(stages[stage], experiment, overrides, runs_dir, force, overlay)
        first, *rest = tables.dm_summary(metrics) if stage == "dm" else tables.cb_summary(metrics)
        for line in [f"{first} → {run_dir}", *rest]:
            out.print(line, markup=False, highlight=False)

    evaluate = Interruptible(help="Run an evaluation experiment end to end.", no_args_is_help=True)
    app.add_typer(evaluate, name="eval")
    jobs_option = typer.Option(None, "--jobs", min=1, help="Worker processes for the test's conditions (default: "
                               "the cores available; 1: all in this process). The results do not depend on it.")

    @evaluate.command("deformable")
    def deformable(experiment: Path = typer.Argument(DEFORMABLE_EXPERIMENT, help="An experiment config."),
                   overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
                   force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option) -> None:
        """The deformable-object experiment: stages babble, dm, cb, deformable (the test).

        The cord's centroid is servoed to 10 targets one after another, in every condition of the
        radial test, in this process (each condition's targets follow one another); each stage is
        reused when a finished run of it matches."""
        from ..analysis.deformable_report import write_deformable_figures
        from ..protocols.deformable_eval import deformable_stage

        _require_task(experiment, overrides, overlay, "deformable")
        p, run_dir, metrics = _stage(deformable_stage, experiment, overrides, runs_dir, force, overlay)
        _print_test(p, run_dir, tables.deformable_tables(metrics), write_deformable_figures(run_dir))

    @evaluate.command("adapt")
    def adapt(experiment: Path = typer.Argument(ADAPT_EXPERIMENT, help="An experiment config with task: adapt."),
              overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
              force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option) -> None:
        """The adaptation experiment: stages babble, dm, cb, adapt (the test).

        The radial star in blocks, baseline, perturbation, washout and re-exposure, the camera's
        report rotated (adapt.perturbation) in the perturbed ones, learning on, by the intact
        cerebellum, the same network with its parallel fibres, its MF→DCN synapses or all its
        plasticity frozen at the perturbation's onset, the cerebellum lesioned and an ideal model
        refitted online; each stage is reused when a finished run of it matches."""
        from ..analysis.adapt_report import write_adapt_figures
        from ..protocols.adapt import adapt_stage

        _require_task(experiment, overrides, overlay, "adapt")
        p, run_dir, metrics = _stage(adapt_stage, experiment, overrides, runs_dir, force, overlay)
        _print_test(p, run_dir, tables.adapt_tables(metrics), write_adapt_figures(run_dir))

    @evaluate.command("radial")
    def radial(experiment: Path = typer.Argument(DEFAULT_EXPERIMENT, help="An experiment config."),
               overrides: Optional[list[str]] = SetOption, runs_dir: Optional[Path] = RunsDirOption,
               force: Optional[list[str]] = force_option, overlay: Optional[list[Path]] = overlay_option,
               sweep: Optional[list[str]] = typer.Option(
                   None, "--sweep", help="FIELD=V1,V2,...: the whole experiment at each value (stages cached "
                   "per point), then a table and a figure of every condition against the value, e.g. "
                   "robot.sensors.dead_time_cycles=1,2,4,6,8; one field at a time"),
               jobs: Optional[int] = jobs_option) -> None:
        """The radial (8-target star) experiment: stages babble, dm, cb, radial (the test).

        Each stage is reused when a finished run of it matches; the test pairs every condition
        reach by reach."""
        from ..analysis.radial_report import write_radial_figures
        from ..protocols.evaluate import radial_stage
        from ..protocols.parallel import usable_jobs

        _require_task(experiment, overrides, overlay, "radial", "adapt")
        if sweep and len(sweep) > 1:
            fail(f"--sweep: one field at a time, given {len(sweep)} ({'; '.join(sweep)}); sweep one, or set the "
                 "others with --set")
        workers, capped = usable_jobs(jobs)
        if capped:
            err.print(capped, markup=False, highlight=False)
        if sweep:
            _radial_sweep(experiment, overrides, runs_dir, force, overlay, sweep[0], workers)
            return
        p, run_dir, metrics = _stage(radial_stage, experiment, overrides, runs_dir, force, overlay, workers)
        _print_test(p, run_dir, tables.radial_tables(metrics), write_radial_figures(run_dir))


TASK_EXAMPLES = {"radial": DEFAULT_EXPERIMENT, "deformable": DEFORMABLE_EXPERIMENT, "adapt": ADAPT_EXPERIMENT}


def _require_task(experiment: Path, overrides, overlay, command: str, *also: str) -> None:
    """Refuse, before any stage, an experiment whose `task` `eval COMMAND` does not test (eval
    radial also tests an adapt experiment's star: it trains like a radial one)."""
    task = _experiment_config(experiment, overrides, overlay).task
    if task not in (command, *also):
        fail(f"{experiment}: task: {task}; eval {command} runs an experiment with task: {command} "
             f"(e.g. {TASK_EXAMPLES[command]}), eval {task} runs this one")


def _stage(stage, experiment, overrides, runs_dir, force, overlay, jobs: int = 1):
    """Run (or reuse) `stage` of the experiment, with the stages before it, under progress bars:
    its pipeline, run directory and metrics."""
    with progress() as bar:
        p = _pipeline(experiment, overrides, runs_dir, force, bar, overlay, jobs)
        run_dir = _guard(lambda: stage(p))
    return p, run_dir, json.loads((run_dir / "metrics.json").read_text())


def _print_test(p, run_dir, test_tables, figures) -> None:
    """What a test command prints: its tables, its figures and which stages were reused or ran."""
    for table in test_tables:
        out.print(table)
    out.print("figures: " + ", ".join(str(f) for f in figures), markup=False, highlight=False)
    out.print(f"reused: {', '.join(p.reused) or 'nothing'}; ran: {', '.join(p.ran) or 'nothing'} → {run_dir}",
              markup=False, highlight=False)


def _radial_sweep(experiment, overrides, runs_dir, force, overlay, sweep: str, jobs: int = 1) -> None:
    """`eval radial --sweep`: every point through the cached pipeline, then one sweep run directory
    with `sweep.json`, `sweep.md` and `figures/sweep.png`."""
    import yaml

    from ..analysis import plots
    from ..protocols.evaluate import radial_stage
    from ..analysis.tables import sweep_markdown
    from ..protocols.sweep import parse_sweep, run_sweep
    from ..runs import start_run

    try:
        field, values = parse_sweep(sweep)
    except ValueError as exc:
        fail(str(exc))
    _check_sweep_points(experiment, overrides, overlay, field, values)
    p0 = None

    def radial_for(point: str) -> Path:
        nonlocal p0
        with progress() as bar:
            p = _pipeline(experiment, [*(overrides or ()), point], runs_dir, force, bar, overlay, jobs)
            p0 = p0 or p
            narrate(bar)(f"sweep point {point}")
            return _guard(lambda: radial_stage(p))

    rows = run_sweep(field, values, radial_for)
    exp = p0.experiment
    table = sweep_markdown(field, rows)
    spec = {"field": field, "values": [yaml.safe_load(v) for v in values], "overrides": list(overrides or ())}
    with start_run(exp.name, "sweep", config_yaml=yaml.safe_dump(spec, sort_keys=False), config_hash="sweep",
                   seeds={"experiment": exp.seed}, root=runs_dir, mcap=False, metadata=spec) as run:
        atomic_write_text(run.path / "sweep.md", table)
        figures = run.path / "figures"
        figures.mkdir(exist_ok=True)
        save_figure(plots.sweep(field, rows), figures / "sweep.png")
        run.write_metrics({"field": field, "rows": rows})
    out.print(table, markup=False, highlight=False)
    out.print(f"sweep → {run.path}", markup=False, highlight=False)


def _check_sweep_points(experiment, overrides, overlay, field: str, values: list[str]) -> None:
    """Every point's config and pre-run checks (`pipeline.task_problems`: sizes, control-law
    design, reach), made before any point runs: a bad value must not surface after the earlier
    points have spent minutes."""
    from ..protocols.pipeline import task_problems

    for text in values:
        cfg = _experiment_config(experiment, [*(overrides or ()), f"{field}={text}"], overlay)
        for _, exc in task_problems(cfg):
            fail(f"--sweep point {field}={text}: {exc}")
