"""Strict JSON for run files and MCAP messages.

Everything neurocb writes as JSON (``run.json``, ``metrics.json``, MCAP message payloads) goes
through :func:`to_jsonable`, so numpy scalars and arrays serialise without callers converting them,
and non-finite floats become ``null``: Python's ``json`` would otherwise emit ``NaN``, which strict
parsers (Foxglove's ``JSON.parse``, ``jq``) reject.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write_text


def to_jsonable(obj: Any) -> Any:
    """Convert ``obj`` to plain JSON types.

    Parameters
    ----------
    obj
        Nested mappings, sequences, numpy scalars/arrays, paths, datetimes and JSON scalars.

    Returns
    -------
    Any
        The same structure built from ``dict``, ``list``, ``str``, ``int``, ``float``, ``bool``
        and ``None``. Mapping keys become strings; NaN and ±inf become ``None``.

    Raises
    ------
    TypeError
        For objects with no obvious JSON form.
    """
    if obj is None or isinstance(obj, (bool, str, int)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "biu" or (obj.dtype.kind == "f" and np.isfinite(obj).all()):
            return obj.tolist()
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, (_dt.datetime, _dt.date)):
        return obj.isoformat()
    raise TypeError(f"cannot serialise {type(obj).__name__} to JSON")


def dumps_compact(obj: Any) -> bytes:
    """Serialise already-clean JSON data (see :func:`to_jsonable`) compactly as UTF-8."""
    return json.dumps(obj, allow_nan=False, separators=(",", ":")).encode()


def atomic_write_json(path: Path, obj: Any) -> None:
    """Atomically write ``obj`` (via :func:`to_jsonable`) as indented, strict JSON."""
    text = json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n"
    atomic_write_text(path, text)
