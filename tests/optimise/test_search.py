"""The seeded suggest: the reused, one-thread ATPE optimizer suggests what hyperopt's own `atpe.suggest` does."""

from __future__ import annotations

import random

import numpy as np
from hyperopt import atpe
from hyperopt.base import Domain

from neurocb.config.optimise import Dimension
from neurocb.optimise import search

SPACE = {"a": Dimension(dist="loguniform", low=0.02, high=0.5), "b": Dimension(dist="uniform", low=-70, high=-45),
         "c": Dimension(dist="quniform", low=2, high=16, q=1)}


def _history(n: int) -> list[dict]:
    """n finished trials (one failed), losses of both signs (ATPE shifts negative ones)."""
    rng = np.random.default_rng(5)
    return [{"tid": t, "status": "ok" if t != 3 else "fail",
             "loss": None if t == 3 else float(rng.uniform(-1, 3)),
             "params": {"a": float(rng.uniform(0.02, 0.5)), "b": float(rng.uniform(-70, -45)),
                        "c": float(rng.integers(2, 17))}} for t in range(n)]


def _vals(docs):
    return [d["misc"]["vals"] for d in docs]


def test_reused_optimizer_suggests_what_atpe_suggest_does():
    domain = Domain(lambda p: 0.0, search.build_space(SPACE))
    optimizer = search.atpe_optimizer()
    for n in (2, 6, 11, 25):
        trials = search.records_to_trials(_history(n))
        for seed in (1, 2):
            random.seed(seed)
            np.random.seed(seed)
            reference = atpe.suggest([n], domain, trials, seed)
            random.seed(seed)
            np.random.seed(seed)
            got = search.atpe_suggest(optimizer, [n], domain, trials)
            assert _vals(got) == _vals(reference)
            assert [d["misc"]["tid"] for d in got] == [n]


def test_a_study_seed_gives_the_same_proposals_in_a_fresh_suggester():
    domain = Domain(lambda p: 0.0, search.build_space(SPACE))
    records = _history(8)
    first = [search.propose(records[:k], domain, search.SeededSuggest("atpe", 7), k) for k in range(3, 8)]
    algo = search.SeededSuggest("atpe", 7)
    again = [search.propose(records[:k], domain, algo, k) for k in range(3, 8)]
    assert first == again
