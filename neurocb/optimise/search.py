"""Hyperopt plumbing: search spaces, a seeded ATPE/TPE suggest, and trial records ↔ `Trials`.

The history of a study is a list of plain trial records (``tid``, ``params``, ``status``,
``loss``, ``terms``, ``stats``, ``error``, ``wall_s``) — what the run directory's
``trials.jsonl`` holds. Before each suggestion a fresh `hyperopt.Trials` is rebuilt from the
finished records, so a study resumed from its log sees exactly the history an uninterrupted
one saw, and the suggestion for trial k is seeded from (study seed, k) alone. ATPE
(`hyperopt.atpe.suggest`) also draws from the global `random` and `numpy.random`; both are
seeded before every call (docs/architecture.md, "Randomness"); its first use in a process imports lightgbm and
scikit-learn, which draw from them too, so its optimizer is built once up front (and reused by
every suggestion, `atpe_suggest`). ATPE cannot start from a history without any successful
trial, so until one exists suggestions are random (`hyperopt.rand`), as ATPE's own
initialisation rounds are.
"""

from __future__ import annotations

import copy
import datetime as _dt
import math
import random
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from hyperopt import JOB_STATE_DONE, STATUS_FAIL, STATUS_OK, Trials, atpe, hp, rand, tpe
from hyperopt.base import Domain

from ..config.optimise import Dimension

__all__ = ["build_space", "suggest_seed", "records_to_trials", "trials_to_records", "SeededSuggest", "atpe_optimizer",
           "atpe_suggest", "propose"]

EPOCH = _dt.datetime(2000, 1, 1)


def build_space(space: Mapping[str, Dimension]) -> dict[str, Any]:
    """A flat hyperopt space, one label per config path; bounds positional (ATPE needs that)."""
    out = {}
    for path, d in space.items():
        if d.dist == "uniform":
            out[path] = hp.uniform(path, d.low, d.high)
        elif d.dist == "loguniform":
            out[path] = hp.loguniform(path, math.log(d.low), math.log(d.high))
        else:
            out[path] = hp.quniform(path, d.low, d.high, d.q)
    return out


def suggest_seed(study_seed: int, tid: int) -> int:
    """Seed of the suggestion for trial `tid`: a function of the study seed and `tid` only."""
    return int(np.random.SeedSequence([study_seed, tid]).generate_state(1)[0] & 0x7FFFFFFF)


def records_to_trials(records: Sequence[Mapping[str, Any]]) -> Trials:
    """A `Trials` holding finished trial records, as hyperopt's own would after evaluation."""
    trials = Trials()
    docs = []
    for r in records:
        tid = int(r["tid"])
        result = {"status": r["status"], "loss": r.get("loss") if r["status"] == STATUS_OK else None}
        misc = {"tid": tid, "cmd": ("domain_attachment", "FMinIter_Domain"), "workdir": None,
                "idxs": {k: [tid] for k in r["params"]}, "vals": {k: [v] for k, v in r["params"].items()}}
        doc = trials.new_trial_docs([tid], [None], [result], [misc])[0]
        doc.update(state=JOB_STATE_DONE, book_time=EPOCH, refresh_time=EPOCH)
        docs.append(doc)
    trials.insert_trial_docs(docs)
    trials.refresh()
    return trials


def trials_to_records(trials: Trials) -> list[dict[str, Any]]:
    """Finished trials of a (Spark)Trials as records; unfinished ones are left out."""
    out = []
    for doc in trials.trials:
        if doc["state"] != JOB_STATE_DONE:
            continue
        result = doc.get("result") or {}
        params = {k: float(v[0]) for k, v in doc["misc"]["vals"].items() if v}
        status = result.get("status", STATUS_FAIL)
        loss = result.get("loss")
        out.append({"tid": int(doc["tid"]), "params": params, "status": status,
                    "loss": None if status != STATUS_OK or loss is None else float(loss),
                    **{k: result[k] for k in ("terms", "stats", "error", "wall_s") if k in result}})
    return sorted(out, key=lambda r: r["tid"])


class SeededSuggest:
    """An fmin-compatible `algo` for ATPE or TPE, reproducible for a study seed.

    Called by `hyperopt.fmin` (e.g. with `SparkTrials`) it rebuilds the finished history and
    suggests each new id from :func:`suggest_seed`; the seed fmin passes is ignored.
    """

    def __init__(self, algorithm: str, study_seed: int):
        if algorithm not in ("atpe", "tpe"):
            raise ValueError(f"unknown algorithm {algorithm!r}; expected atpe or tpe")
        self.algorithm, self.study_seed = algorithm, study_seed
        self._atpe = atpe_optimizer() if algorithm == "atpe" else None

    def __call__(self, new_ids, domain: Domain, trials: Trials, seed=None) -> list[dict]:
        history = records_to_trials(trials_to_records(trials))
        docs = []
        for tid in new_ids:
            docs.extend(self._one(tid, domain, history))
        for doc in docs:
            doc["exp_key"] = getattr(trials, "_exp_key", None)
        return docs

    def _one(self, tid: int, domain: Domain, history: Trials) -> list[dict]:
        seed = suggest_seed(self.study_seed, tid)
        random.seed(seed)
        np.random.seed(seed)
        ok = any(loss is not None for loss in history.losses())
        if self.algorithm == "tpe":
            docs = tpe.suggest([tid], domain, history, seed)
        elif not ok:
            docs = rand.suggest([tid], domain, history, seed)
        else:
            docs = atpe_suggest(self._atpe, [tid], domain, history)
        for doc in docs:
            vals = doc["misc"]["vals"]
            doc["misc"]["idxs"] = {k: [tid] if v else [] for k, v in vals.items()}
            doc["misc"]["vals"] = {k: [float(x) for x in v] for k, v in vals.items()}
        return copy.deepcopy(docs)


class _OneThread:
    """A lightgbm `Booster` whose predictions run on one thread.

    ATPE predicts one row at a time, a dozen models per suggestion; on lightgbm's default
    OpenMP pool each such call costs milliseconds of thread start-up and spinning (more on a
    busy machine), against tens of microseconds on one thread, for the same values.
    """

    def __init__(self, booster):
        self.booster = booster

    def predict(self, data, **kwargs):
        return self.booster.predict(data, num_threads=1, **kwargs)

    def __getattr__(self, name):
        return getattr(self.booster, name)


def atpe_optimizer() -> atpe.ATPEOptimizer:
    """An `ATPEOptimizer` (its lightgbm models loaded once) predicting on one thread."""
    optimizer = atpe.ATPEOptimizer()
    optimizer.parameterModels = {k: _OneThread(b) for k, b in optimizer.parameterModels.items()}
    return optimizer


def atpe_suggest(optimizer: atpe.ATPEOptimizer, new_ids, domain: Domain, trials: Trials) -> list[dict]:
    """`hyperopt.atpe.suggest` with an `ATPEOptimizer` built once instead of on every call.

    hyperopt's `suggest` constructs a new optimizer per suggestion, which loads its dozen
    pretrained lightgbm models from disk: about half of a suggestion's time. The optimizer
    keeps nothing between recommendations that a later one reads (its ``last*`` attributes
    are reset here to the fresh state anyway), so the suggestions are the same; the body is
    hyperopt 0.3's, and a test compares it with `atpe.suggest` for the same seed.
    """
    optimizer.lastATPEParameters, optimizer.lastLockedParameters, optimizer.atpeParamDetails = None, [], None
    config = atpe.Hyperparameter.createHyperparameterConfigForHyperoptDomain(domain)
    results = optimizer.convertTrialsToResults(config, trials)
    if results:
        lowest = min(r["loss"] for r in results if r["loss"] is not None)
        if lowest < 0:
            for r in results:
                if r["loss"] is not None:
                    r["loss"] = r["loss"] - lowest + 0.1
    hyperparameters = atpe.Hyperparameter(config)
    out = []
    for new_id in new_ids:
        flat = hyperparameters.convertToFlatValues(optimizer.recommendNextParameters(config, results, currentTrials=[]))
        misc = {"tid": new_id, "cmd": domain.cmd, "workdir": domain.workdir, "idxs": {k: [0] for k in flat},
                "vals": {k: [v] for k, v in flat.items()}}
        out.extend(trials.new_trial_docs([new_id], [None], [domain.new_result()], [misc]))
    return out


def propose(records: Sequence[Mapping[str, Any]], domain: Domain, algo: SeededSuggest, tid: int) -> dict[str, float]:
    """The parameters algo suggests for trial `tid` after the finished `records`."""
    doc = algo([tid], domain, records_to_trials(records))[0]
    return {k: float(v[0]) for k, v in doc["misc"]["vals"].items() if v}
