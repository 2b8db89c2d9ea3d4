"""Declarative configs: pydantic schemas and a YAML loader with `file:line` errors.

`load_config(path)` reads any top-level config file and validates it against the schema its
`kind` names (`network`, `robot`, `dm`, `experiment`, `optimise-<layer>`, `overlay`), including the cross-reference checks a schema declares with
a `reference_issues()` method.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Iterable, Sequence

from pydantic import BaseModel

from .load import ConfigError, ConfigIssue, config_hash, dump_yaml, locate_issues, read_yaml, validate_data
from .dm import DMConfig
from .experiment import ExperimentConfig
from .optimise import STAGE_KINDS, Overlay
from .robot import RobotConfig
from .schema import NetworkConfig

KINDS: dict[str, type[BaseModel]] = {"network": NetworkConfig, "robot": RobotConfig, "experiment": ExperimentConfig,
                                    "dm": DMConfig, "overlay": Overlay, **STAGE_KINDS}

__all__ = ["KINDS", "ConfigError", "ConfigIssue", "DMConfig", "ExperimentConfig", "NetworkConfig", "RobotConfig", "config_hash",
           "dump_yaml", "load_config"]


def load_config(path: str | os.PathLike[str], overrides: Sequence[str] = (),
                expect: type[BaseModel] | None = None,
                checks: Callable[[BaseModel], Iterable[tuple[Sequence[str | int], str]]] | None = None) -> BaseModel:
    """Read `path`, pick its schema by the top-level `kind`, validate, check cross-references.

    `expect`, if given, is the schema the caller needs; a file of another kind is an error at
    its `kind` line rather than a confusing list of unknown fields. `checks`, if given, makes
    further checks of a config that passed those (`neurocb validate` passes the runs'
    `protocols.checks.prerun_problems`): ``(loc, message)`` pairs, placed like cross-references.
    """
    data, smap = read_yaml(path, overrides)
    root = str(path)
    kind = data.get("kind") if isinstance(data, dict) else None
    model = KINDS.get(kind) if isinstance(kind, str) else None
    wanted = [k for k, m in KINDS.items() if expect in (None, m)]
    if model is None or (expect is not None and model is not expect):
        file, line = smap.get(("kind",), smap.get((), (root, None)))
        got = "no `kind`" if kind is None else f"kind {kind!r}"
        raise ConfigError([ConfigIssue(file, line, "kind", f"expected {' or '.join(map(repr, wanted))}, got {got}")])
    cfg = validate_data(data, smap, model, root_file=root)
    stages = [getattr(cfg, "reference_issues", None), None if checks is None else functools.partial(checks, cfg)]
    for check in filter(None, stages):     # the further checks only once the references hold
        issues = locate_issues(check(), data, smap, root_file=root)
        if issues:
            raise ConfigError(issues)
    return cfg
