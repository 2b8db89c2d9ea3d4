"""Dotted-path overrides applied to an already-validated config, without going back to YAML.

`with_values(cfg, {"cerebellum.populations.MF.d": 9.0})` is the config that
``load_config(file, ["cerebellum.populations.MF.d=9.0"])`` would give for the file `cfg` was
loaded from, at a fraction of the cost: the optimiser builds one candidate per trial, and
re-reading the YAML (compose, source map, whole-tree validation) was most of a cheap trial's
config time.

Only the models on the path to a changed value are validated again, each from its own fields
(sub-models already validated are passed as instances, which pydantic accepts as they are), so
every field and model validator that can see the new value runs, and nothing else does. The
cross-reference checks (`reference_issues`) of the root are run on the result, as the loader
runs them. Problems raise `ConfigError` naming the dotted path of the field, with the file
``<--set>``, as ``--set`` overrides are reported.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import BaseModel, ValidationError

from .issues import SET_FILE, ConfigError, ConfigIssue
from .validation import data_path, expected_message, suggestion

__all__ = ["with_values"]


def with_values(cfg: BaseModel, values: Mapping[str, Any]) -> BaseModel:
    """A copy of `cfg` with each ``dotted.path`` of `values` set, validated where it changed.

    Paths are those of ``--set``: field names (or aliases), mapping keys, and list indices as
    numbers. Values are plain Python data, as YAML would read them. `cfg` is not modified.

    Raises
    ------
    ConfigError
        For a path that names nothing or a value its field (or model) rejects; each issue's
        field is the full dotted path.
    """
    out = cfg
    for path, value in values.items():
        parts = path.split(".")
        if not path or not all(parts):
            raise ConfigError([ConfigIssue(SET_FILE, None, path, "empty path segment")])
        out = _set(out, parts, 0, value, path)
    check = getattr(out, "reference_issues", None)
    if check is not None:
        issues = [ConfigIssue(SET_FILE, None, ".".join(map(str, loc)), message) for loc, message in check()]
        if issues:
            raise ConfigError(issues)
    return out


def _set(node: Any, parts: list[str], depth: int, value: Any, path: str) -> Any:
    """`node` with ``parts[depth:]`` set to `value`; models along the way are re-validated."""
    if depth == len(parts):
        return value
    part, where = parts[depth], ".".join(parts[:depth]) or "the document"
    if isinstance(node, BaseModel):
        fields = type(node).model_fields
        name = next((n for n, info in fields.items() if part in (n, info.alias)), None)
        if name is None:
            raise ConfigError([ConfigIssue(SET_FILE, None, ".".join(parts[:depth + 1]),
                                           "unknown field" + suggestion(type(node), (part,)))])
        data = {info.alias or n: getattr(node, n) for n, info in fields.items()}
        key = fields[name].alias or name
        data[key] = _set(data[key], parts, depth + 1, value, path)
        try:
            return type(node).model_validate(data)
        except ValidationError as exc:
            raise ConfigError(_issues(exc, data, parts[:depth])) from None
    if isinstance(node, Mapping):
        out = dict(node)
        out[part] = _set(out.get(part), parts, depth + 1, value, path)
        return out
    if isinstance(node, (list, tuple)):
        if not part.lstrip("-").isdigit():
            raise ConfigError([ConfigIssue(SET_FILE, None, path, f"{where} is a list, {part!r} is not an index")])
        index = int(part)
        if not -len(node) <= index < len(node):
            raise ConfigError([ConfigIssue(SET_FILE, None, path,
                                           f"index {index} out of range ({where} has {len(node)} items)")])
        out = list(node)
        out[index] = _set(out[index], parts, depth + 1, value, path)
        return out
    if node is None:
        return _set({}, parts, depth, value, path)
    raise ConfigError([ConfigIssue(SET_FILE, None, path, f"cannot set {part!r}: {where} is not a mapping")])


def _issues(exc: ValidationError, data: Any, prefix: list[str]) -> list[ConfigIssue]:
    """One issue per distinct (field, message) of a model's validation error, full paths."""
    out: list[ConfigIssue] = []
    for err in exc.errors(include_url=False):
        field = ".".join(map(str, [*prefix, *data_path(data, tuple(err["loc"]))]))
        issue = ConfigIssue(SET_FILE, None, field, expected_message(err))
        if issue not in out:
            out.append(issue)
    return out
