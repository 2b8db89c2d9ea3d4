"""Fixtures for neurocb.runs tests."""

from __future__ import annotations

import hashlib
from typing import Any, Callable

import numpy as np
import pytest


@pytest.fixture
def rng(request: pytest.FixtureRequest) -> np.random.Generator:
    """A generator seeded from the test's node id, so a failure reproduces."""
    digest = hashlib.sha256(request.node.nodeid.encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


_TYPES = {
    "object": dict,
    "array": list,
    "string": str,
    "boolean": bool,
    "null": type(None),
}


def _is(value: Any, kind: str) -> bool:
    if kind == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "number":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    return isinstance(value, _TYPES[kind])


def _errors(instance: Any, schema: dict[str, Any], where: str = "$") -> list[str]:
    """Violations of ``schema`` by ``instance`` (empty list if it conforms)."""
    found: list[str] = []
    kinds = schema.get("type")
    if kinds is not None:
        kinds = [kinds] if isinstance(kinds, str) else kinds
        if not any(_is(instance, k) for k in kinds):
            return [f"{where}: {instance!r} is not {kinds}"]
    if isinstance(instance, dict):
        for key in schema.get("required", []):
            if key not in instance:
                found.append(f"{where}: missing {key!r}")
        for key, sub in schema.get("properties", {}).items():
            if key in instance:
                found += _errors(instance[key], sub, f"{where}.{key}")
    if isinstance(instance, list) and "items" in schema:
        for i, item in enumerate(instance):
            found += _errors(item, schema["items"], f"{where}[{i}]")
    for bound, ok in (("minimum", lambda v, b: v >= b), ("maximum", lambda v, b: v <= b)):
        if bound in schema and _is(instance, "number") and not ok(instance, schema[bound]):
            found.append(f"{where}: {instance} violates {bound} {schema[bound]}")
    return found


@pytest.fixture
def schema_errors() -> Callable[[Any, dict], list[str]]:
    """A tiny JSON-schema checker (type, properties, required, items, bounds), not a dependency."""
    return _errors
