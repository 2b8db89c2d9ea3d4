"""What a config problem is: a file, a line, a dotted field and what was expected.

Every user-caused problem in a configuration (bad YAML, a missing file, a value the schema
rejects, a bad ``--set``) becomes a :class:`ConfigIssue`; :class:`ConfigError` carries them all,
one per line of its text. The reader (`reader.py`) and the validator (`validation.py`) both
produce them; the helpers here say paths and values the way the user wrote them.
"""

from __future__ import annotations

import os
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

__all__ = ["SET_FILE", "DataPath", "SourceMap", "ConfigIssue", "ConfigError", "dotted", "display", "show"]

SET_FILE = "<--set>"
"""File name reported for ``--set`` overrides and the values they introduce."""

DataPath = tuple[str | int, ...]
SourceMap = dict[DataPath, tuple[str, int | None]]
"""Maps a data path (mapping keys and list indices) to the ``(file, line)`` it was written at.

For a mapping entry the line is that of its key, for a list item that of the item; ``()`` is
the document root.  Lines are 1-based; ``None`` when unknown (``--set`` values).
"""


class ConfigIssue(NamedTuple):
    """One problem in a configuration, located for the user.

    Attributes
    ----------
    file : str
        File to edit (``<--set>`` for command-line overrides).
    line : int or None
        1-based line in `file`, ``None`` when unknown.
    field : str
        Dotted data path, list indices as numbers (``projections.GC_PC.w_init``); empty for
        problems of the whole file.
    message : str
        What is wrong and what was expected.
    """

    file: str
    line: int | None
    field: str
    message: str

    def __str__(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}"
        return ": ".join(part for part in (where, self.field, self.message) if part)


class ConfigError(Exception):
    """A configuration the user has to fix; ``str()`` gives one issue per line.

    Parameters
    ----------
    issues : iterable of ConfigIssue
        Every problem found, in reading order.
    """

    def __init__(self, issues: typing.Iterable[ConfigIssue]):
        self.issues: list[ConfigIssue] = list(issues)
        super().__init__(self.issues)

    def __str__(self) -> str:
        return "\n".join(map(str, self.issues))


def dotted(path: DataPath) -> str:
    return ".".join(map(str, path))


def display(path: Path) -> str:
    """Shortest readable name of `path`: relative to the working directory when under it."""
    text = os.path.normpath(path)
    if os.path.isabs(text):
        try:
            rel = os.path.relpath(text)
        except (ValueError, OSError):
            return text
        if not rel.startswith(os.pardir):
            return rel
    return text


def show(value: Any) -> str:
    """`value` as the user wrote it in YAML, briefly."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)} item{'' if len(value) == 1 else 's'}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
