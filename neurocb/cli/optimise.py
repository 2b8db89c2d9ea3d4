"""`neurocb optimise EXPERIMENT --layer mf|gc|pc|dcn | --all`: layer-by-layer hyperopt (docs/model.md §8).

Registered on the main typer app by `register(app)`; the work is `neurocb.optimise.optimise_layer`.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Optional

import typer
from rich.progress import TextColumn

from . import tables
from .common import BackendOption, RunsDirOption, SetOption, config_errors, err, fail, interrupted_status, out, progress


def register(app: typer.Typer) -> None:
    """Add the `optimise` command to `app`."""

    @app.command()
    def optimise(experiment: Path = typer.Argument(..., help="An experiment config (kind: experiment)."),
                 layer: Optional[str] = typer.Option(None, "--layer", "-l", help="mf | gc | pc | dcn"),
                 all_layers: bool = typer.Option(False, "--all", help="Run the stages in order MF, GC, PC, DCN."),
                 trials: Optional[int] = typer.Option(None, "--trials", min=1, help="Trial budget, trial 0 (the config as given) "
                                       "included (default: the stage's n_trials)."),
                 spark_on: bool = typer.Option(False, "--spark", help="Evaluate trials with hyperopt's SparkTrials "
                                               "on MASTER (default local[2]): --spark [MASTER]."),
                 master: Optional[str] = typer.Argument(None, metavar="[MASTER]",
                                                        help="Spark master URL for --spark, e.g. local[4] or spark://host:7077."),
                 fresh: bool = typer.Option(False, "--fresh", help="Start from trial 0, ignoring earlier runs of the stage."),
                 overrides: Optional[list[str]] = SetOption,
                 backend: str = BackendOption,
                 jobs: Optional[int] = typer.Option(
                     None, "--jobs", min=1, help="Worker processes for a stage's batch of suggestions (its `batch`; "
                     "default: the cores available). The results do not depend on it."),
                 runs_dir: Optional[Path] = RunsDirOption) -> None:
        """Tune one cerebellar layer (or all, in order) with hyperopt ATPE; resumable; writes best.yaml."""
        from ..config import ConfigError
        from ..config.optimise import LAYERS
        from ..optimise import StudyError, optimise_layer
        from ..protocols.parallel import usable_jobs

        workers, capped = usable_jobs(jobs)
        if capped:
            err.print(capped, markup=False, highlight=False)
        if all_layers == (layer is not None):
            fail("give exactly one of --layer mf|gc|pc|dcn and --all")
        if layer is not None and layer not in LAYERS:
            fail(f"--layer: expected one of {', '.join(LAYERS)}, got {layer!r}")
        if master is not None and not spark_on:
            fail(f"unexpected argument {master!r} (a Spark master URL goes after --spark)")
        spark = (master or "local[2]") if spark_on else None
        todo = [layer] if layer else list(LAYERS)
        if all_layers:
            from ..optimise import load_experiment
            with config_errors():
                cfg = load_experiment(experiment, (), overrides or ())
            todo = [name for name in LAYERS if getattr(cfg.optimise, name) is not None]
        failed_search = False
        for name in todo:
            if name == "dcn":
                err.print("optimise dcn: simulated reaches with the trained DM (babbling and DM training run first "
                          "unless cached in the runs directory)", markup=False, highlight=False)
            with progress(TextColumn("best loss {task.fields[best]}")) as bar:
                task = bar.add_task(f"optimise {name}", total=trials, best="–")

                def advance(done, total, best, task=task):
                    bar.update(task, completed=done, total=total, best="–" if best is None else f"{best:.4g}")

                try:
                    result = optimise_layer(experiment, name, overrides=overrides or (), n_trials=trials,
                                            runs_dir=runs_dir, spark=spark, fresh=fresh, backend=backend,
                                            progress=advance, jobs=workers)
                except ConfigError as exc:
                    fail(str(exc))
                except StudyError as exc:
                    fail(f"optimise {name}: {exc}", 1)
                except KeyboardInterrupt as exc:
                    fail(f"interrupted: optimise {name} resumes where it stopped when run again",
                          interrupted_status(exc))
            if result.missing_previous:
                err.print(f"note: no finished study of {', '.join(result.missing_previous)} for this experiment; "
                          "those layers keep their config values", markup=False, highlight=False)
            if result.reused:
                out.print(f"{name}: already optimised ({result.n_trials} trials) in {result.run_dir}; "
                          "--fresh to redo, --trials N to extend", markup=False, highlight=False)
            else:
                out.print(f"run directory: {result.run_dir}", markup=False, highlight=False)
            study = dataclasses.asdict(result)
            for table in tables.study_tables(study):
                out.print(table)
            out.print(tables.start_comparison(study), markup=False, highlight=False)
            if result.n_trials > 1 and result.n_failed == result.n_trials - 1:
                err.print(f"error: optimise {name}: every searched trial failed ({result.n_failed} of "
                          f"{result.n_failed}{'' if result.first_error is None else f'; the first: {result.first_error}'}): the search space reaches values "
                          "the model cannot run; best.yaml holds the starting point", markup=False, highlight=False)
                failed_search = True
            elif result.start_is_best:
                err.print(f"[bold red]warning:[/] optimise {name}: no searched trial beat the starting point "
                          f"(trial 0, the config as given): best.yaml holds its values unchanged. More trials "
                          "(--trials N) or another search space may find better.", highlight=False)
            out.print(f"{name}: {result.wall_s:.1f} s, {result.trial_wall_s:.3f} s per trial evaluation, "
                      f"{result.suggest_wall_s:.3f} s per suggestion"
                      + (f", {result.resumed} trials resumed" if result.resumed else "")
                      + f"; overlay {result.run_dir / 'best.yaml'}", markup=False, highlight=False)
        if failed_search:
            raise typer.Exit(1)
