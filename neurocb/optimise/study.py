"""One stage of the layer-by-layer optimisation (docs/model.md §8): a persistent, resumable hyperopt study.

`optimise_layer(experiment, "gc")`:

1. loads the experiment with the winners of the previous stages frozen: the ``best.yaml`` of
   the newest completed run of each earlier stage whose inputs hash the same (run dirs, stage
   ``optimise-<layer>``) is applied as overrides; a stage not yet run keeps the config's values;
2. keys the stage by a content hash of that frozen experiment (less its ``optimise`` section),
   the layer and the stage's settings (less ``n_trials``), so the same study can be extended;
3. evaluates the starting point (the frozen config's own values) as trial 0, then the searcher's
   suggestions as trials 1, 2, … until `n_trials` trials in all, appending every finished trial
   to ``trials.jsonl`` in the run directory. Trial 0 is scored like any other trial and can be
   the best; it is not shown to the searcher, whose space it may lie outside. A study that was
   interrupted (or ran fewer trials) under the same hash is resumed: its records are copied into
   the new run and the search continues where it stopped, with the same suggestions an
   uninterrupted study makes (see `search`). Failed trials (invalid config, non-finite network
   state, NaN loss, any exception) are recorded with ``status: fail`` and the study goes on;
4. writes ``best.yaml`` (an overlay, see `overlay`) of the best trial, so never one worse than
   the starting point: when no suggestion beat it, ``best.yaml`` holds the starting values and
   says so (`StudyResult.start_is_best`, which the command prints as a warning), and
   ``metrics.json`` (before/after terms and statistics, the best searched trial, timings).

The DCN stage scores simulated reaches (`reach_layer`): before the baseline it finds or runs the
babbling and DM stages of the frozen experiment in the same runs root (cached by key, shared with
`neurocb eval`; the time is ``prepare_wall_s`` in ``run.json``), and every trial reuses them.

With `spark` set, trials are evaluated by hyperopt's `SparkTrials` (``pip install
'neurocb[spark]'``); its suggestions are made while other trials run, so it is not
reproducible trial for trial, and hyperopt cannot hand a `SparkTrials` an earlier history:
a Spark study always starts from trial 0. Its log has the same format, so a study begun under
Spark and interrupted can be resumed in-process (without ``--spark``).
"""

from __future__ import annotations

import contextlib
import functools

import hashlib
import json
import logging
import math
import multiprocessing.util
import os
import re
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hyperopt import STATUS_FAIL, STATUS_OK
from hyperopt.base import JOB_STATE_ERROR, Domain

from ..config import ConfigError, ExperimentConfig, dump_yaml, load_config
from ..config.update import with_values
from ..config.load import ConfigIssue, locate_issues, read_yaml
from ..config.optimise import LAYERS, lookup, space_problems
from ..runs import default_runs_root, find_completed, peek_run, start_run
from ..runs.jsonio import to_jsonable
from . import layers, overlay, search
from .objectives import Objective

__all__ = ["StudyError", "StudyResult", "TrialObjective", "optimise_layer", "stage_name", "stage_hash",
           "previous_overlays"]

TRIALS_LOG = "trials.jsonl"
BEST_YAML = "best.yaml"


class StudyError(RuntimeError):
    """The study cannot run or produced no result (message says why)."""


def stage_name(layer: str) -> str:
    return f"optimise-{layer}"


def stage_hash(experiment: ExperimentConfig, layer: str) -> str:
    """Hash of everything a stage's trials depend on: the frozen experiment less `optimise`, the
    layer, and the stage settings less `n_trials` (so a finished study can be extended); for DCN
    also the trials' camera mode and the PC threshold its O4⁶ borrows (`reach_layer`). ``trial_0``
    marks logs whose trial 0 is the starting point, so an older log is never resumed as one."""
    stage = getattr(experiment.optimise, layer)
    key = {"experiment": experiment.model_dump(mode="json", exclude={"optimise"}), "layer": layer,
           "stage": stage.model_dump(mode="json", exclude={"n_trials"}), "trial_0": "start"}
    if layer == "dcn":
        from .reach_layer import TRIAL_CAMERA_MODE

        key["trial_camera"] = TRIAL_CAMERA_MODE
        if experiment.optimise.pc is not None:          # A(PC) of O4⁶ uses the PC stage's threshold
            key["pc_threshold_hz"] = experiment.optimise.pc.threshold_hz
    canonical = json.dumps(key, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


# ---------------------------------------------------------------------------------------------
# Candidates


_MATERIALISED: dict[str, str] = {}


def _materialise(text: str) -> str:
    """A per-process file holding `text`, for the loader (works on Spark executors too), removed
    when the process exits: `multiprocessing.util.Finalize` runs in worker processes, which leave
    without running `atexit`, as well as in the main one (every study used to leave one behind)."""
    key = hashlib.sha256(text.encode()).hexdigest()
    path = _MATERIALISED.get(key)
    if path is None or not os.path.exists(path):
        fd, path = tempfile.mkstemp(prefix="neurocb-candidate-", suffix=".yaml")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        _MATERIALISED[key] = path
        multiprocessing.util.Finalize(None, _remove, args=(path,), exitpriority=0)
    return path


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


@functools.lru_cache(maxsize=4)
def _parsed(experiment_yaml: str) -> ExperimentConfig:
    """A frozen experiment's YAML as the loader reads it, once per process and text: a worker
    given a fresh unpickled objective for every trial parses it once."""
    return load_config(_materialise(experiment_yaml), expect=ExperimentConfig)


class TrialObjective:
    """Evaluate one candidate: the frozen experiment with `params` set, scored on one layer.

    Picklable (for Spark): holds the frozen experiment as YAML text, the test inputs and (DCN)
    the runs root of the cached babbling and DM stages. The YAML is loaded once per process
    (lazily, so a pickled objective carries no parsed config); each candidate is that config
    with `params` set by `config.with_values`, which validates what changed as ``--set`` would
    and gives the config re-reading the YAML with ``path=value`` overrides gives, without the
    cost of parsing the whole experiment again every trial. Returns a hyperopt result dict that
    also carries every objective term, the measured statistics and the wall time.
    """

    def __init__(self, experiment_yaml: str, layer: str, tests: layers.TestInputs, backend: str = "auto",
                 runs_dir: str | os.PathLike | None = None):
        self.experiment_yaml, self.layer, self.tests, self.backend = experiment_yaml, layer, tests, backend
        self.runs_dir = None if runs_dir is None else str(runs_dir)

    def base(self) -> ExperimentConfig:
        """The frozen experiment, parsed once per process (`_parsed`)."""
        return _parsed(self.experiment_yaml)

    def candidate(self, params: Mapping[str, float]) -> ExperimentConfig:
        values = {}
        for path, v in params.items():
            if not math.isfinite(v):
                raise ValueError(f"cannot set a non-finite value {v!r}")
            values[path] = float(v)
        return with_values(self.base(), values)

    def score(self, params: Mapping[str, float]) -> Objective:
        if self.layer == "dcn":
            return layers.evaluate_layer(self.candidate(params), self.layer, self.tests, self.backend,
                                         runs_dir=self.runs_dir)
        return layers.evaluate_layer(self.candidate(params), self.layer, self.tests, self.backend)

    def __call__(self, params: Mapping[str, float]) -> dict[str, Any]:
        t0 = time.perf_counter()
        try:
            obj = self.score(params)
            loss = obj.loss
            if not math.isfinite(loss):
                raise FloatingPointError(f"loss is {loss}")
        except KeyboardInterrupt:
            raise
        except Exception as exc:
            text = str(exc).replace(_materialise(self.experiment_yaml), "<candidate>")
            return {"status": STATUS_FAIL, "loss": None, "error": f"{type(exc).__name__}: {text}",
                    "wall_s": time.perf_counter() - t0}
        return {"status": STATUS_OK, "loss": loss, "terms": obj.terms, "stats": obj.stats,
                "wall_s": time.perf_counter() - t0}


# ---------------------------------------------------------------------------------------------
# Stage chaining


def previous_overlays(experiment_path: str | os.PathLike, layer: str, overrides: Sequence[str] = (),
                      runs_dir: str | os.PathLike | None = None) -> tuple[list[Path], list[str]]:
    """``best.yaml`` files of the earlier stages to freeze, and the earlier stages not yet run.

    Each earlier configured stage is looked up under the hash of the experiment frozen with
    the stages before it, so a stage whose inputs changed is not taken.
    """
    found, missing = [], []
    for prev in LAYERS[:LAYERS.index(layer)]:
        exp = overlay.load_experiment(experiment_path, found, overrides)
        if getattr(exp.optimise, prev) is None:
            continue
        run = find_completed(runs_dir, exp.name, stage_name(prev), stage_hash(exp, prev))
        if run is not None and (run / BEST_YAML).is_file():
            found.append(run / BEST_YAML)
        else:
            missing.append(prev)
    return found, missing


def _space_issues(experiment_path, layer: str, frozen: ExperimentConfig, overrides: Sequence[str]) -> list[ConfigIssue]:
    """Search-space paths that do not name a number of the experiment (`space_problems`), located in the YAML."""
    data, smap = read_yaml(experiment_path, overrides)
    return locate_issues(space_problems(frozen, layer), data, smap, root_file=str(experiment_path))


def _current_values(frozen: ExperimentConfig, space: Mapping[str, Any]) -> dict[str, float]:
    values = frozen.model_dump(mode="python")
    return {path: float(lookup(values, path)) for path in space}


def _unfinished_log(runs_dir, experiment: str, stage: str, digest: str) -> tuple[Path | None, list[dict]]:
    """Newest run of this stage and hash holding a trial log, with its records."""
    base = (Path(runs_dir) if runs_dir is not None else default_runs_root()) / experiment
    best: tuple[str, Path] | None = None
    if base.is_dir():
        for run in base.iterdir():
            info = peek_run(run)
            if info.get("stage") == stage and info.get("config_hash") == digest and (run / TRIALS_LOG).is_file():
                key = (info.get("start_time") or "", run.name)
                if best is None or key > best[0]:
                    best = (key, run)
    if best is None:
        return None, []
    return best[1], read_log(best[1] / TRIALS_LOG)


def read_log(path: Path) -> list[dict]:
    """Trial records of a ``trials.jsonl``, checked before a study resumes from them; a last line
    cut off by a crash is dropped.

    Only the trials 0, 1, 2, … up to the first gap are returned: Spark logs trials as they
    finish and leaves out those whose task failed, so an interrupted Spark study's log may skip
    one; the trials after it are run again.

    Raises
    ------
    StudyError
        Naming the file and line of a record that is not a trial's (an object with a whole
        ``tid``, ``params`` of numbers, a ``status``, and a finite ``loss`` where it is ok): a
        damaged log, from which no study resumes.
    """
    lines = path.read_bytes().split(b"\n")
    if lines and not lines[-1]:
        lines.pop()
    records = []
    for number, line in enumerate(lines, start=1):
        try:
            record = json.loads(line.decode("utf-8"))
            problem = _record_problem(record)
        except ValueError:
            record, problem = None, "not a JSON line"
        if problem is not None:
            if number == len(lines) and record is None:
                break                                     # the line a crash cut off
            raise StudyError(f"{path}:{number}: {problem}; the study's log is damaged (--fresh starts the "
                             "study again)")
        records.append(record)
    records = sorted({r["tid"]: r for r in records}.values(), key=lambda r: r["tid"])
    whole = next((i for i, r in enumerate(records) if r["tid"] != i), len(records))
    return records[:whole]


def _record_problem(record: Any) -> str | None:
    """What keeps `record` from being a trial's record, or None."""
    if not isinstance(record, dict):
        return "not a trial's record (an object)"
    tid, params = record.get("tid"), record.get("params")
    if type(tid) is not int or tid < 0:
        return f"tid {tid!r}: expected a whole number ≥ 0"
    if not isinstance(params, dict) or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                for v in params.values()):
        return "params: expected a mapping of numbers"
    if not isinstance(record.get("status"), str):
        return "status: expected a string"
    loss = record.get("loss")
    if record["status"] == STATUS_OK and not (isinstance(loss, (int, float)) and math.isfinite(loss)):
        return f"loss {loss!r}: expected a finite number for a trial whose status is ok"
    return None


def _append(path: Path, record: Mapping[str, Any]) -> None:
    with path.open("a", encoding="utf-8") as fh:
        fh.write(json.dumps(to_jsonable(dict(record)), allow_nan=False) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


# ---------------------------------------------------------------------------------------------
# The study


@dataclass
class StudyResult:
    """What a stage produced; `run_dir` holds ``trials.jsonl``, ``best.yaml``, ``metrics.json``."""

    layer: str
    run_dir: Path
    best_params: dict[str, float]
    baseline_params: dict[str, float]
    best: dict[str, Any]
    baseline: dict[str, Any]
    weights: dict[str, float]
    n_trials: int
    n_failed: int
    resumed: int
    wall_s: float
    trial_wall_s: float
    suggest_wall_s: float
    reused: bool = False
    missing_previous: list[str] = field(default_factory=list)
    overlays: list[str] = field(default_factory=list)
    best_trial: int = 0
    best_searched: dict[str, Any] | None = None
    """The best of the searched trials (1, 2, …) as ``{"trial", "loss"}``; None when none succeeded."""
    first_error: str | None = None
    """The first failed trial's error, where any failed (None in a study recorded before it was kept)."""

    @property
    def best_loss(self) -> float:
        return self.best["loss"]

    @property
    def start_is_best(self) -> bool:
        """No searched trial beat the starting point: ``best.yaml`` holds the starting values."""
        return self.best_trial == 0


def optimise_layer(experiment_path: str | os.PathLike, layer: str, *, overrides: Sequence[str] = (),
                   n_trials: int | None = None, runs_dir: str | os.PathLike | None = None,
                   spark: str | None = None, fresh: bool = False, backend: str = "auto",
                   progress: Callable[[int, int, float | None], None] | None = None,
                   stop_after: int | None = None, jobs: int = 1) -> StudyResult:
    """Run (or resume, or reuse) the study of one layer; see the module docstring.

    Parameters
    ----------
    experiment_path : path
        The experiment YAML (kind: experiment) with an ``optimise.<layer>`` section.
    layer : {"mf", "gc", "pc", "dcn"}
    overrides : sequence of str
        ``--set`` overrides applied before the earlier stages' winners.
    n_trials : int, optional
        Budget; default the stage's ``n_trials``.
    runs_dir : path, optional
        Runs root (default ``$NEUROCB_RUNS_DIR`` or ``./runs``).
    spark : str, optional
        Spark master URL (e.g. ``local[2]``): evaluate with `SparkTrials`.
    fresh : bool
        Ignore earlier runs of this stage (start from trial 0).
    n_trials : int, optional
        (see above) counts trial 0, the starting point: N trials are it and N − 1 suggestions.
    progress : callable(done, total, best_loss), optional
        Called after every trial, trial 0 included.
    stop_after : int, optional
        Stop (as if interrupted, raising KeyboardInterrupt) after this many new trials; for tests.

    Raises
    ------
    ConfigError
        For a bad experiment or search space.
    StudyError
        When the stage is not configured or every trial failed.
    """
    if layer not in LAYERS:
        raise StudyError(f"unknown layer {layer!r}; expected one of {', '.join(LAYERS)}")
    if spark is not None:
        _require_pyspark()
    experiment_path = Path(experiment_path)
    base = overlay.load_experiment(experiment_path, (), overrides)
    if getattr(base.optimise, layer) is None:
        raise StudyError(f"{experiment_path}: no optimise.{layer} section; nothing to optimise")
    found, missing = previous_overlays(experiment_path, layer, overrides, runs_dir)
    frozen_overrides = [*overlay.overlay_overrides(found), *overrides]
    frozen = overlay.load_experiment(experiment_path, found, overrides)
    issues = _space_issues(experiment_path, layer, frozen, frozen_overrides)
    if issues:
        raise ConfigError(issues)
    stage = getattr(frozen.optimise, layer)
    budget = stage.n_trials if n_trials is None else n_trials
    digest = stage_hash(frozen, layer)
    name = stage_name(layer)

    previous_run, records = (None, []) if fresh else _unfinished_log(runs_dir, frozen.name, name, digest)
    if previous_run is not None and len(records) >= budget and _status(previous_run) == "completed":
        return _reuse(previous_run, layer, budget, found, missing)
    if spark is not None and records:
        records = []
    records = records[:budget]

    tests = layers.draw_tests(frozen, layer)
    frozen_yaml = dump_yaml(frozen)
    objective = TrialObjective(frozen_yaml, layer, tests, backend, runs_dir)
    baseline_params = _current_values(frozen, stage.space)
    study_seed = int(frozen.seed) * len(LAYERS) + LAYERS.index(layer)
    meta = {"command": "optimise", "layer": layer, "n_trials": budget, "algorithm": stage.algorithm,
            "spark": spark, "overlays": [str(p) for p in found], "resumed_from": str(previous_run) if records else None,
            "resumed_trials": len(records)}
    if layer == "dcn":
        from . import reach_layer

        # Babbling and DM training (cached stages in the same runs root) before the first trial,
        # so that no trial pays for them and every trial loads the same trained DM.
        meta["prepare_wall_s"] = reach_layer.prepare(frozen, runs_dir)
        meta["trial_camera"] = reach_layer.TRIAL_CAMERA_MODE
        meta["test_directions"] = tests.directions.tolist()
    t0 = time.perf_counter()
    with start_run(frozen.name, name, config_yaml=frozen_yaml, config_hash=digest, mcap=False, stage=name,
                   seeds={"experiment": frozen.seed, "network": frozen.cerebellum.seed, "study": study_seed},
                   root=Path(runs_dir) if runs_dir is not None else None, metadata=meta) as run:
        log = run.path / TRIALS_LOG
        for r in records:
            _append(log, r)
        if not records:
            start = {"tid": 0, "params": baseline_params, "start": True, **objective(baseline_params)}
            _append(log, start)
            records.append(start)
        baseline = records[0]
        if baseline["status"] != STATUS_OK:
            raise StudyError(f"the starting point (the config as given) fails on {layer}: {baseline.get('error')}")
        best = min((r for r in records if r["status"] == STATUS_OK), key=lambda r: r["loss"], default=None)
        if progress is not None:
            progress(len(records), budget, best["loss"] if best else None)
        algo = search.SeededSuggest(stage.algorithm, study_seed)
        space = search.build_space(stage.space)
        timing = {"suggest": 0.0}

        def finished(record: dict) -> None:
            nonlocal best
            _append(log, record)
            records.append(record)
            if record["status"] == STATUS_OK and (best is None or record["loss"] < best["loss"]):
                best = record
            if progress is not None:
                progress(len(records), budget, best["loss"] if best else None)

        if spark is not None and budget > len(records):
            _run_spark(objective, space, algo, budget - len(records), spark, finished)
        elif spark is None:
            _run_local(objective, space, algo, budget, records, finished, timing, stop_after, stage.batch, jobs)
        wall = time.perf_counter() - t0
        ok = [r for r in records if r["status"] == STATUS_OK]
        if not ok:
            raise StudyError(f"all {len(records)} trials failed; first error: {records[0].get('error')}")
        best = min(ok, key=lambda r: (r["loss"], r["tid"]))
        searched = min((r for r in ok if r["tid"] > 0), key=lambda r: (r["loss"], r["tid"]), default=None)
        best_searched = None if searched is None else {"trial": searched["tid"], "loss": searched["loss"]}
        weights = dict(zip(best["terms"], stage.weights))
        note = None if best["tid"] else (
            "no searched trial beat the starting point (trial 0): these are the config's own values"
            + ("" if searched is None else f"; the best searched trial, {searched['tid']}, scored {searched['loss']:.6g}"))
        overlay.write_overlay(run.artefact(BEST_YAML), best["params"], note=note, experiment=frozen.name, layer=layer,
                              loss=best["loss"], trial=best["tid"], start_loss=baseline["loss"], terms=best["terms"],
                              frozen=[str(p) for p in found])
        result = StudyResult(layer, run.path, best["params"], baseline_params,
                             {"loss": best["loss"], "terms": best["terms"], "stats": best["stats"]},
                             {"loss": baseline["loss"], "terms": baseline["terms"], "stats": baseline["stats"]},
                             weights, len(records), len(records) - len(ok), meta["resumed_trials"], wall,
                             _mean([r.get("wall_s") for r in records[meta["resumed_trials"]:]]),
                             timing["suggest"] / max(1, len(records) - meta["resumed_trials"]),
                             missing_previous=missing, overlays=[str(p) for p in found],
                             best_trial=best["tid"], best_searched=best_searched,
                             first_error=next((str(r.get("error")) for r in records if r["status"] != STATUS_OK), None))
        run.write_metrics(_metrics(result))
        run.update(best_loss=best["loss"], n_trials=len(records), n_failed=result.n_failed)
    return result


def _status(run: Path) -> str | None:
    return peek_run(run).get("status")


def _mean(xs) -> float:
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else float("nan")


def _metrics(r: StudyResult) -> dict[str, Any]:
    return {"layer": r.layer, "best_params": r.best_params, "baseline_params": r.baseline_params,
            "best": r.best, "baseline": r.baseline, "weights": r.weights, "n_trials": r.n_trials,
            "n_failed": r.n_failed, "resumed_trials": r.resumed, "wall_s": r.wall_s,
            "trial_wall_s": r.trial_wall_s, "suggest_wall_s": r.suggest_wall_s,
            "overlays": r.overlays, "missing_previous": r.missing_previous, "best_trial": r.best_trial,
            "best_searched": r.best_searched, "start_is_best": r.start_is_best, "first_error": r.first_error}


def _reuse(run: Path, layer: str, budget: int, found, missing) -> StudyResult:
    m = json.loads((run / "metrics.json").read_text(encoding="utf-8"))
    return StudyResult(layer, run, m["best_params"], m["baseline_params"], m["best"], m["baseline"], m["weights"],
                       m["n_trials"], m["n_failed"], m["resumed_trials"], m["wall_s"], m["trial_wall_s"],
                       m["suggest_wall_s"], reused=True, missing_previous=list(missing),
                       overlays=[str(p) for p in found], best_trial=m["best_trial"], best_searched=m["best_searched"],
                       first_error=m.get("first_error"))


def _run_local(objective: TrialObjective, space, algo: search.SeededSuggest, budget: int, records: list[dict],
               finished: Callable[[dict], None], timing: dict, stop_after: int | None, batch: int = 1,
               jobs: int = 1) -> None:
    """Trials `len(records)` … `budget − 1` (after trial 0, the starting point, in `records`), in
    batches of `batch` counted from trial 1: every suggestion of a batch from the searched trials
    before the batch began (so a batch cut short by Ctrl-C is finished, on resume, with the
    suggestions it would have had), then the batch evaluated in up to `jobs` worker processes,
    its records kept in trial order. Trial 0 is left out of the searcher's history."""
    from ..protocols.parallel import WorkerPool

    domain = Domain(objective, space)
    done_here = 0
    pool = WorkerPool(min(jobs, batch), [__name__]) if jobs > 1 and batch > 1 else None
    with pool or contextlib.nullcontext():
        while len(records) < budget:
            start = 1 + (len(records) - 1) // batch * batch
            tids = range(len(records), min(start + batch, budget))
            t0 = time.perf_counter()
            proposals = [search.propose(records[1:start], domain, algo, tid) for tid in tids]
            timing["suggest"] += time.perf_counter() - t0
            if pool is not None and len(proposals) > 1:
                results = pool.run(_evaluate_trial, [(objective, params) for params in proposals])
            else:
                results = [objective(params) for params in proposals]
            for tid, params, result in zip(tids, proposals, results):
                finished({"tid": tid, "params": params, **result})
                done_here += 1
                if stop_after is not None and done_here >= stop_after and len(records) < budget:
                    raise KeyboardInterrupt


def _evaluate_trial(task: tuple[TrialObjective, dict[str, float]], report: Callable[[Any], None]) -> dict:
    """One trial in a worker process (`WorkerPool`): the objective at the parameters."""
    objective, params = task
    return objective(params)


def _require_pyspark() -> None:
    """A clear error, before anything runs, when pyspark is missing."""
    try:
        import pyspark.sql  # noqa: F401
    except ImportError:
        raise StudyError("--spark needs pyspark (and Java): pip install 'neurocb[spark]'") from None


PYTHON_ENV = ("PYSPARK_PYTHON", "PYSPARK_DRIVER_PYTHON")
"""The interpreters Spark starts for its Python workers and driver; `spark_session` makes them this
one unless they are set: from PATH (Spark's default, ``python3``) they are whatever Python comes
first there, not the one neurocb runs in when the console script is started without its venv."""


def spark_session(master: str):
    """A Spark session for `SparkTrials`, its Python workers this interpreter (`PYTHON_ENV`) and
    checked to run neurocb (`StudyError` where they cannot, or where Spark does not start); a
    clear error when pyspark is missing."""
    _require_pyspark()
    from pyspark.sql import SparkSession

    for name in PYTHON_ENV:
        os.environ.setdefault(name, sys.executable)
    try:
        spark = (SparkSession.builder.master(master).appName("neurocb-optimise")
                 .config("spark.ui.enabled", "false").config("spark.ui.showConsoleProgress", "false").getOrCreate())
    except Exception as exc:
        raise StudyError(f"Spark did not start on {master}: {_spark_message(exc)}") from None
    spark.sparkContext.setLogLevel("OFF")     # a failure is said in one line by neurocb, not by log4j
    try:
        spark.sparkContext.parallelize([0], 1).map(_worker_python).collect()
    except Exception as exc:
        spark.stop()
        raise StudyError(f"Spark's Python workers ({os.environ['PYSPARK_PYTHON']}) cannot run neurocb: "
                         f"{_spark_message(exc)} (set PYSPARK_PYTHON to a Python with neurocb installed, "
                         f"or unset it for this one, {sys.executable})") from None
    return spark


def _worker_python(_: Any) -> str:
    """Run in a Spark worker: importing this module there is the test that it can run trials."""
    return sys.executable


def _spark_message(exc: BaseException) -> str:
    """One line for a Spark or worker failure: the last Python exception line its text quotes
    (the worker's traceback is inside the Java one), else its first line."""
    text = str(exc)
    found = re.findall(r"^\s*((?:[\w.]+\.)?\w*(?:Error|Exception|Exit)(?:\[\w+\])?: .+)$", text, flags=re.M)
    python = [line for line in found if not line.startswith(("py4j.", "org.", "java."))]
    if python or found:
        return (python or found)[-1].strip()
    return next((line.strip() for line in text.splitlines() if line.strip()), type(exc).__name__)


def _run_spark(objective: TrialObjective, space, algo: search.SeededSuggest, budget: int, master: str,
               finished: Callable[[dict], None]) -> None:
    from hyperopt import fmin
    from hyperopt.spark import SparkTrials

    import numpy as np

    spark = spark_session(master)
    parallelism = max(1, spark.sparkContext.defaultParallelism)
    trials = SparkTrials(parallelism=parallelism, spark_session=spark)
    logged: set[int] = set()

    def log_new(trials_, *args):
        for r in search.trials_to_records(trials_):
            if r["tid"] not in logged:
                logged.add(r["tid"])
                finished({**r, "tid": r["tid"] + 1})     # after trial 0, the starting point
        return False, args

    with _spark_task_errors() as errors:
        try:
            fmin(objective, space, algo=algo, max_evals=budget, trials=trials,
                 rstate=np.random.default_rng(algo.study_seed), show_progressbar=False, early_stop_fn=log_new)
        except Exception as exc:
            cause = errors[0] if errors else _spark_message(exc)
            raise StudyError(f"Spark on {master}: {cause}") from None
    log_new(trials)
    failed = [doc for doc in trials.trials if doc["state"] == JOB_STATE_ERROR]
    if failed:
        cause = errors[0] if errors else str((failed[0]["misc"].get("error") or ("unknown error",))[0])
        raise StudyError(f"Spark on {master}: {len(failed)} of {len(trials.trials)} trial tasks failed; first: {cause}")


@contextlib.contextmanager
def _spark_task_errors():
    """The failures hyperopt's SparkTrials logs of its tasks (each a worker's whole traceback), as
    one line each (`_spark_message`) in the list yielded, instead of on stderr."""
    logger = logging.getLogger("hyperopt-spark")
    errors: list[str] = []

    class Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            errors.append(_spark_message(Exception(record.getMessage())))

    handler, propagate = Collect(logging.ERROR), logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield errors
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate
