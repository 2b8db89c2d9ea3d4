"""Cached pipeline stages: each stage's output lives in a run directory keyed by a hash of
everything it depends on (its config sections, the experiment seed, its inputs' keys).

`neurocb eval radial` asks for the stages it needs; a stage whose key matches a completed run is
reused if every file that run recorded at completion still has its content hash (else it runs
again, and says why); anything else runs and is recorded. A stage's key includes the content
digest of the stages it reads (`Pipeline.digest`), so a stage is redone when its input is. An
interrupted stage leaves its run directory marked interrupted and is simply run again next time:
finished stages are never lost.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
from pydantic import BaseModel

from .. import __version__
from ..config import ExperimentConfig, dump_yaml
from ..runs import Run, artefact_digest, default_runs_root, find_completed, start_run, verify_artefacts
from ..runs.locks import stage_lock

FORMAT = 10
"""Version of the stages' artefacts and metrics: bump it when their layout, or what a stage
computes from the same config, changes, so runs cached by an older version are not reused
(10: reach traces carry the olive's error, the CB stage its learning speeds)."""

Progress = Callable[[str, int], Callable[[int], None]]
"""`progress(description, total)` → `advance(n)`: how a stage reports progress to the CLI."""


def _quiet(description: str, total: int) -> Callable[[int], None]:
    return lambda n: None


def stage_key(stage: str, *parts: Any) -> str:
    """Content hash of a stage: its name, the package and artefact versions, every part it depends on."""
    def plain(x):
        return x.model_dump(mode="json") if isinstance(x, BaseModel) else x
    text = json.dumps([stage, __version__, FORMAT, *map(plain, parts)], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def rng_for(seed: int, *names: str) -> np.random.Generator:
    """A generator for one named use of the experiment seed (e.g. `rng_for(seed, "babble", "targets")`),
    independent of every other name and stable across versions."""
    words = [int.from_bytes(hashlib.sha256(n.encode()).digest()[:4], "little") for n in names]
    return np.random.default_rng(np.random.SeedSequence([seed, *words]))


@dataclass
class Pipeline:
    """Where stages run and how they report: the experiment, the runs root, progress, reuse policy,
    how many worker processes a stage may use."""

    experiment: ExperimentConfig
    root: Path | None = None
    progress: Progress = _quiet
    force: set[str] = field(default_factory=set)
    log: Callable[[str], None] = lambda message: None
    jobs: int = 1
    """Worker processes a stage may use (1: all in this process); no part of any key: results
    do not depend on it."""
    reused: list[str] = field(default_factory=list)
    ran: list[str] = field(default_factory=list)
    _known: dict[tuple[str, str], Path] = field(default_factory=dict, repr=False)
    _digests: dict[Path, str] = field(default_factory=dict, repr=False)

    def stage(self, name: str, key: str, compute: Callable[[Run], dict], *, mcap: bool = True) -> Path:
        """The run directory of stage `name` with key `key`: reused if completed, else computed.

        `compute(run)` does the work, writes artefacts with `run.artefact(...)`, and returns the
        stage's metrics (written to metrics.json).
        """
        if (name, key) in self._known:
            return self._known[(name, key)]
        root = Path(self.root) if self.root is not None else default_runs_root()
        with stage_lock(root, self.experiment.name, name, key, on_wait=lambda: self.log(f"{name}: waiting for another neurocb "
                                                                     f"process computing this stage ({key})")):
            path = self._reuse(name, key) if name not in self.force else None
            if path is None:
                path = self._compute(name, key, compute, mcap)
        self._known[(name, key)] = path
        return path

    def _reuse(self, name: str, key: str) -> Path | None:
        """The completed run of (`name`, `key`) whose files all match what it recorded, or None."""
        cached = find_completed(self.root, self.experiment.name, name, key)
        if cached is None:
            return None
        problems = verify_artefacts(cached)
        if problems:
            self.log(f"{name}: not reusing {cached}: {'; '.join(problems)} since it completed; running it again")
            return None
        self.reused.append(name)
        self.log(f"{name}: reusing {cached}")
        return cached

    def _compute(self, name: str, key: str, compute: Callable[[Run], dict], mcap: bool) -> Path:
        exp = self.experiment
        with start_run(exp.name, name, config_yaml=dump_yaml(exp), config_hash=key,
                       seeds={"experiment": exp.seed}, root=self.root, mcap=mcap, stage=name,
                       metadata={"stage": name}, artefact_format=FORMAT) as run:
            self.log(f"{name}: running in {run.path}")
            run.write_metrics(compute(run))
        self.ran.append(name)
        return run.path

    def digest(self, run_dir: Path) -> str:
        """Content digest of what a completed stage produced (`runs.artefact_digest`), for the
        keys of the stages that read it."""
        if run_dir not in self._digests:
            self._digests[run_dir] = artefact_digest(run_dir)
        return self._digests[run_dir]
