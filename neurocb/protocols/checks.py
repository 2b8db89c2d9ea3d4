"""The checks a run makes before it starts, for `neurocb validate` to make too: a config the run
would refuse must not validate.

Each check lives with the run that makes it; this only collects them by config kind, as
``(loc, message)`` pairs that `config.load_config(..., checks=prerun_problems)` places at a file
and line: a network's estimated memory (`snn.size.check_size`, the one `neurocb simulate` makes),
a DM config's network's, an experiment's task (`pipeline.task_problems`: both networks' memory,
the control law's design, the radial star's reach) and its optimiser stages' search spaces
(`config.optimise.space_problems`, which `neurocb optimise` refuses before any trial).
"""

from __future__ import annotations

from typing import Iterator

from pydantic import BaseModel

from ..config import DMConfig, ExperimentConfig, NetworkConfig
from ..config.optimise import LAYERS, space_problems

__all__ = ["prerun_problems"]


def prerun_problems(cfg: BaseModel) -> Iterator[tuple[tuple[str | int, ...], str]]:
    """What a run of `cfg` would refuse before starting, each as the field to change and why;
    nothing for kinds no run checks further (robot, overlay, a stage file on its own)."""
    if isinstance(cfg, (NetworkConfig, DMConfig)):
        from ..snn.size import size_problem

        net, prefix = (cfg, ()) if isinstance(cfg, NetworkConfig) else (cfg.network, ("network",))
        if (exc := size_problem(net)) is not None:
            yield prefix + exc.field, str(exc)
    elif isinstance(cfg, ExperimentConfig):
        from .pipeline import task_problems

        for loc, exc in task_problems(cfg):
            yield loc, str(exc)
        for layer in LAYERS:
            yield from space_problems(cfg, layer)
