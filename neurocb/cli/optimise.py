"""`neurocb optimise EXPERIMENT --layer mf|gc|pc|dcn | --all`: layer-by-layer hyperopt (docs/model.md §8).

Registered on the main typer app by `register(app)`; the work is `neurocb.optimise.optimise_layer`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from .common import RunsDirOption, SetOption, err, fail, interrupted_status, out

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


def _progress(console) -> Progress:
    return Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TextColumn("best loss {task.fields[best]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                    console=console, transient=False)


def _fmt(x) -> str:
    if x is None:
        return "–"
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def result_tables(result) -> list[Table]:
    """The best hyperparameters beside the baseline, and every term and statistic before/after."""
    from ..optimise.objectives import label

    params = Table(title=f"{result.layer}: best hyperparameters ({result.n_trials} trials, {result.n_failed} failed)")
    for col in ("config path", "before", "best"):
        params.add_column(col, justify="left" if col == "config path" else "right")
    for path, value in result.best_params.items():
        params.add_row(path, _fmt(result.baseline_params.get(path)), _fmt(value))
    terms = Table(title=f"{result.layer}: objective terms (target 0)")
    for col in ("term", "what", "weight", "before", "after"):
        terms.add_column(col, justify="left" if col in ("term", "what") else "right")
    for key, after in result.best["terms"].items():
        terms.add_row(label(key), TERMS.get(key, ""), _fmt(result.weights.get(key)),
                      _fmt(result.baseline["terms"].get(key)), _fmt(after))
    terms.add_row("f", "Σ w·O", "", _fmt(result.baseline["loss"]), _fmt(result.best["loss"]))
    stats = Table(title=f"{result.layer}: firing statistics vs the paper")
    for col in ("statistic", "before", "after", "paper"):
        stats.add_column(col, justify="left" if col == "statistic" else "right")
    for key, after in result.best["stats"].items():
        name, paper = PAPER.get(key, (key, "–"))
        stats.add_row(name, _fmt(result.baseline["stats"].get(key)), _fmt(after), paper)
    return [params, terms, stats]


def start_comparison(result) -> str:
    """One line: the objective f at the starting point (trial 0), at the best searched trial and
    in best.yaml, so that a study that found nothing better says so."""
    n = result.n_trials - 1
    searched = result.best_searched
    best = ("no searched trial succeeded" if searched is None
            else f"best of {n} searched trial{'s' if n != 1 else ''}: {_fmt(searched['loss'])} (trial {searched['trial']})")
    start = result.baseline["loss"]
    if result.start_is_best:
        verdict = "best.yaml = the starting point (trial 0)"
    else:
        verdict = (f"best.yaml = trial {result.best_trial}, f {100 * (start - result.best_loss) / start:.0f} % below the start"
                   if start > 0 else f"best.yaml = trial {result.best_trial}")
    return f"{result.layer}: f at the starting point (trial 0) {_fmt(start)}; {best}; {verdict}"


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
                 backend: str = typer.Option("auto", help="auto | numpy | numba"),
                 jobs: Optional[int] = typer.Option(
                     None, "--jobs", min=1, help="Worker processes for a stage's batch of suggestions (its `batch`; "
                     "default: the cores available). The results do not depend on it."),
                 runs_dir: Optional[Path] = RunsDirOption) -> None:
        """Tune one cerebellar layer (or all, in order) with hyperopt ATPE; resumable; writes best.yaml."""
        from ..config import ConfigError
        from ..config.optimise import LAYERS
        from ..optimise import StudyError, optimise_layer
        from ..protocols.parallel import default_jobs

        if all_layers == (layer is not None):
            fail("give exactly one of --layer mf|gc|pc|dcn and --all")
        if layer is not None and layer not in LAYERS:
            fail(f"--layer: expected one of {', '.join(LAYERS)}, got {layer!r}")
        if backend not in ("auto", "numpy", "numba"):
            fail(f"--backend: expected auto, numpy or numba, got {backend!r}")
        if master is not None and not spark_on:
            fail(f"unexpected argument {master!r} (a Spark master URL goes after --spark)")
        spark = (master or "local[2]") if spark_on else None
        todo = [layer] if layer else list(LAYERS)
        if all_layers:
            from ..optimise import load_experiment
            try:
                cfg = load_experiment(experiment, (), overrides or ())
            except ConfigError as exc:
                fail(str(exc))
            todo = [name for name in LAYERS if getattr(cfg.optimise, name) is not None]
        for name in todo:
            if name == "dcn":
                err.print("optimise dcn: simulated reaches with the trained DM (babbling and DM training run first "
                          "unless cached in the runs directory)", markup=False, highlight=False)
            with _progress(err) as bar:
                task = bar.add_task(f"optimise {name}", total=trials, best="–")

                def advance(done, total, best, task=task):
                    bar.update(task, completed=done, total=total, best="–" if best is None else f"{best:.4g}")

                try:
                    result = optimise_layer(experiment, name, overrides=overrides or (), n_trials=trials,
                                            runs_dir=runs_dir, spark=spark, fresh=fresh, backend=backend,
                                            progress=advance, jobs=jobs or default_jobs())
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
            for table in result_tables(result):
                out.print(table)
            out.print(start_comparison(result), markup=False, highlight=False)
            if result.start_is_best:
                err.print(f"[bold red]warning:[/] optimise {name}: no searched trial beat the starting point "
                          f"(trial 0, the config as given): best.yaml holds its values unchanged. More trials "
                          "(--trials N) or another search space may find better.", highlight=False)
            out.print(f"{name}: {result.wall_s:.1f} s, {result.trial_wall_s:.3f} s per trial evaluation, "
                      f"{result.suggest_wall_s:.3f} s per suggestion"
                      + (f", {result.resumed} trials resumed" if result.resumed else "")
                      + f"; overlay {result.run_dir / 'best.yaml'}", markup=False, highlight=False)
