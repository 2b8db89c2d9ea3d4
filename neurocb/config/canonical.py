"""A resolved config as canonical text: its content hash (stage cache keys) and its YAML."""

from __future__ import annotations

import hashlib
import json

import yaml
from pydantic import BaseModel

__all__ = ["config_hash", "dump_yaml"]


def config_hash(obj: BaseModel) -> str:
    """Content hash of a resolved config: first 16 hex digits of SHA-256 of canonical JSON.

    Key order and formatting of the source files do not matter, only the validated values, so
    the hash can key caches of stage outputs (docs/architecture.md, "Run directories and the stage cache").
    """
    canonical = json.dumps(obj.model_dump(mode="json"), sort_keys=True,
                           separators=(",", ":"), ensure_ascii=False, allow_nan=True)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


def dump_yaml(obj: BaseModel) -> str:
    """The resolved config as YAML, fields in schema order, loadable again by :func:`load`."""
    return yaml.safe_dump(obj.model_dump(mode="json", by_alias=True), sort_keys=False,
                          allow_unicode=True, default_flow_style=False)
