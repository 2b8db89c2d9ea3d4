"""Config overlays: a stage's winning hyperparameters as ``--set`` overrides (``best.yaml``).

An overlay file is YAML::

    kind: overlay
    experiment: radial
    layer: mf
    loss: 0.41
    set:                                   # experiment path → value, applied as --set path=value
      cerebellum.inputs.mossy.i_max: 15.25
      cerebellum.populations.MF.d: 9.0

:func:`overlay_overrides` turns overlay files into the override strings every `neurocb` command
takes (`--overlay FILE` is shorthand for their ``--set`` lines); :func:`load_experiment` loads an
experiment with overlays and overrides applied, through the ordinary config loader.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from ..config import ConfigError, ConfigIssue, ExperimentConfig, load_config
from ..config.issues import SET_FILE, display
from ..config.reader import read_yaml
from ..config.optimise import Overlay
from ..runs.atomic import atomic_write_text

__all__ = ["format_value", "to_overrides", "write_overlay", "read_overlay", "overlay_overrides", "load_experiment"]


def format_value(value: float) -> str:
    """A number as YAML that reads back as the same float (PyYAML wants a '.' before an exponent)."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"cannot set a non-finite value {value!r}")
    text = repr(value)
    mantissa, e, exp = text.partition("e")
    if e and "." not in mantissa:
        text = f"{mantissa}.0e{exp}"
    return text


def to_overrides(params: Mapping[str, float]) -> list[str]:
    """``path=value`` override strings for a parameter mapping, in its order."""
    return [f"{path}={format_value(v)}" for path, v in params.items()]


def write_overlay(path: str | os.PathLike, params: Mapping[str, float], note: str | None = None,
                  **info: Any) -> Path:
    """Write an overlay file: `info` fields (experiment, layer, loss, terms …) then ``set``; a
    `note` goes into the file both as a comment at its top and as its ``note`` field."""
    path = Path(path)
    doc = {"kind": "overlay", **({"note": note} if note else {}), **info,
           "set": {k: float(v) for k, v in params.items()}}
    head = "# neurocb optimise: winning hyperparameters; apply with --overlay " + path.name + "\n"
    if note:
        head += f"# NOTE: {note}\n"
    atomic_write_text(path, head + yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
    return path


def read_overlay(path: str | os.PathLike) -> dict[str, float]:
    """The ``set`` mapping of an overlay file, checked by the config loader (`config.optimise.Overlay`).

    Raises
    ------
    ConfigError
        When the file is missing, not an overlay, or its ``set`` is not a mapping of numbers;
        each issue names the file, line and field.
    """
    cfg = load_config(path, expect=Overlay)
    return {k: float(v) for k, v in cfg.values.items()}


def overlay_overrides(paths: Sequence[str | os.PathLike]) -> list[str]:
    """Override strings of several overlay files, applied in order (later ones win)."""
    return [o for p in paths for o in to_overrides(read_overlay(p))]


def load_experiment(path: str | os.PathLike, overlays: Sequence[str | os.PathLike] = (),
                    overrides: Sequence[str] = ()) -> ExperimentConfig:
    """Load an experiment with overlay files, then ``--set`` overrides, applied.

    Each overlay is applied on the ones before it (with the overrides) and checked there: a value
    of its own that the experiment refuses is reported at the overlay's file (not at ``<--set>``,
    where its lines travel), and an overlay naming an experiment other than the one it is applied
    to (by the file's name or the name the overrides give it) is refused."""
    applied: list[str] = []
    written_for = {}
    exp = None
    for overlay in overlays:
        cfg = load_config(overlay, expect=Overlay)
        written_for[overlay] = cfg.experiment
        applied += to_overrides({k: float(v) for k, v in cfg.values.items()})
        try:
            exp = load_config(path, [*applied, *overrides], expect=ExperimentConfig)
        except ConfigError as exc:
            _, smap = read_yaml(overlay)
            raise ConfigError([issue._replace(file=display(Path(overlay)),
                                              line=smap.get(("set", issue.field), (None, None))[1])
                               if issue.file == SET_FILE and issue.field in cfg.values else issue
                               for issue in exc.issues]) from None
    if exp is None:
        exp = load_config(path, overrides, expect=ExperimentConfig)
    others = {name for name in written_for.values() if name is not None and name != exp.name}
    names = {exp.name, load_config(path, expect=ExperimentConfig).name} if others else {exp.name}
    for overlay, name in written_for.items():
        if name is not None and name not in names:
            line = read_yaml(overlay)[1].get(("experiment",), (None, None))[1]
            raise ConfigError([ConfigIssue(display(Path(overlay)), line,
                                           "experiment", f"written for experiment {name!r}, applied to "
                                           f"{' or '.join(map(repr, sorted(names)))} ({display(Path(path))}); its "
                                           "values tune another experiment")])
    return exp

