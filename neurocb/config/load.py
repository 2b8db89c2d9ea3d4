"""YAML → pydantic loading with ``file:line`` error messages.

The loader is model-agnostic: it reads YAML into plain Python data, remembering where every
mapping entry and list item was written, composes files (``!include`` tags and a top-level
``extends`` key), applies ``--set`` overrides, and validates the result against any pydantic
model.  Every user-caused problem (bad syntax, a missing file, a value the schema rejects)
raises :class:`ConfigError`, whose issues each name the file, line and dotted field path that
the user has to edit.

YAML in brief, as read here::

    extends: [base.yaml]                   # bases deep-merged in order, this file on top
    network: !include network/cerebellum.yaml   # path relative to this file
    projections:
      GC_PC: {w_init: 0.5}
    populations:
      MF: {assemblies: !replace {a: 10, b: 10}}   # replaces the base's mapping instead of merging

Overrides are ``dotted.path=value`` strings, the value parsed as YAML (``3.5``, ``true``,
``[1, 2]``, ``{a: 1}``); list items are addressed by index (``protocols.0.kind=reach``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from pydantic import BaseModel

from .canonical import config_hash, dump_yaml
from .issues import SET_FILE, ConfigError, ConfigIssue, DataPath, display
from .reader import read_yaml
from .validation import locate, locate_issues, validate_data

__all__ = [
    "SET_FILE",
    "ConfigError",
    "ConfigIssue",
    "config_hash",
    "dump_yaml",
    "load",
    "locate_issues",
    "read_yaml",
    "validate_data",
]


def load(path: str | os.PathLike[str], model: type[BaseModel], overrides: Sequence[str] = (),
         *, key: str | None = None) -> BaseModel:
    """Read a YAML file and validate it as `model`.

    Parameters
    ----------
    path : str or PathLike
        The file to read (see :func:`read_yaml`).
    model : type of BaseModel
        Schema to validate against.
    overrides : sequence of str
        ``dotted.path=value`` overrides, with paths of the whole document.
    key : str, optional
        Dotted path of the section to validate (e.g. ``"network"``) instead of the whole
        document; issues still name full paths.

    Raises
    ------
    ConfigError
        For anything wrong in the files, the overrides or the values.
    """
    data, smap = read_yaml(path, overrides)
    root_file = display(Path(path))
    prefix: DataPath = ()
    for part in key.split(".") if key else ():
        if not isinstance(data, dict) or part not in data:
            file, line = locate(smap, prefix, root_file)
            raise ConfigError([ConfigIssue(file, line, key, "section not found")])
        data, prefix = data[part], prefix + (part,)
    return validate_data(data, smap, model, root_file=root_file, prefix=prefix)
