"""Validating read data against a pydantic model, each error placed at the file and line it
was written at and said as "expected X, got Y" (with a did-you-mean for a misspelt key).
"""

from __future__ import annotations

import difflib
import json
import types
import typing
from collections.abc import Mapping, Sequence
from typing import Any

from pydantic import BaseModel, ValidationError

from ..names import name_rule
from .issues import ConfigError, ConfigIssue, DataPath, SourceMap, dotted, show

__all__ = ["validate_data", "locate_issues", "locate", "data_path", "expected_message", "suggestion"]


def validate_data(data: Any, smap: SourceMap, model: type[BaseModel], *, root_file: str,
                  prefix: DataPath = ()) -> BaseModel:
    """Validate already-read data as `model` (strictly: no value of another type is converted,
    see `_integral`), locating each pydantic error in the files.

    Parameters
    ----------
    data : Any
        Plain data, as from :func:`read_yaml` (or a section of it).
    smap : SourceMap
        Source map of the whole document.
    model : type of BaseModel
        Schema to validate against.
    root_file : str
        File reported for errors that the source map cannot place.
    prefix : tuple, optional
        Data path of `data` within the document when it is a section.

    Raises
    ------
    ConfigError
        One issue per failing field, messages rewritten to say what was expected.
    """
    try:
        return model.model_validate_json(json.dumps(_integral(data), default=str), strict=True)
    except ValidationError as exc:
        raise ConfigError(_issues(exc, data, smap, model, str(root_file), tuple(prefix))) from None


def _integral(data: Any) -> Any:
    """`data` with every float that is a whole number as an int, for validation in strict mode.

    Strict mode refuses what a value of the wrong type would silently become (``true`` or ``"5"``
    for a number, ``1`` or ``"yes"`` for a flag), and validating the data as JSON lets a list be a
    tuple and a mapping a model, as YAML writes them. A whole float stays an integer's value, as
    overlays write every hyperparameter (``delay_ms: 2.0``); a float field takes the int back.
    What YAML reads as neither (a date, ``!!binary``) is validated as its text."""
    if isinstance(data, dict):
        return {k: _integral(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_integral(v) for v in data]
    if isinstance(data, float) and data.is_integer():
        return int(data)
    return data


def locate_issues(problems: typing.Iterable[tuple[Sequence[str | int], str]], data: Any,
                  smap: SourceMap, *, root_file: str, prefix: DataPath = ()) -> list[ConfigIssue]:
    """Place ``(loc, message)`` problems found after validation (e.g. cross-references).

    Checks that need the whole validated config, such as a projection naming an unknown
    population, yield data paths rather than raise; this gives them the same ``file:line``.

    Parameters
    ----------
    problems : iterable of (loc, message)
        `loc` is a data path relative to `data`.
    data, smap, root_file, prefix
        As for :func:`validate_data`.
    """
    issues = []
    for loc, message in problems:
        file, line = locate(smap, prefix + data_path(data, tuple(loc)), str(root_file))
        issues.append(ConfigIssue(file, line, dotted(prefix + tuple(loc)), message))
    return issues


def _issues(exc: ValidationError, data: Any, smap: SourceMap, model: type[BaseModel],
            root_file: str, prefix: DataPath) -> list[ConfigIssue]:
    grouped: dict[tuple[str, int | None, str], list[str]] = {}
    errors = exc.errors(include_url=False)
    misspelt = _misspelt_fields(errors, model)
    for err in errors:
        if err["type"] == "missing" and tuple(err["loc"]) in misspelt:
            continue
        kind, loc = err["type"], tuple(err["loc"])
        if kind.startswith("union_tag_"):
            name = str((err.get("ctx") or {}).get("discriminator", "")).strip("'")
            if name.isidentifier():
                loc += (name,)
        path = data_path(data, loc)
        field = path
        message = expected_message(err)
        if kind in ("missing", "union_tag_not_found") and loc and path[-1:] != loc[-1:]:
            field = path + (loc[-1],)
        elif kind == "extra_forbidden" and loc:
            message += suggestion(model, loc)
        file, line = locate(smap, prefix + path, root_file)
        messages = grouped.setdefault((file, line, dotted(prefix + field)), [])
        if message not in messages:
            messages.append(message)
    return [ConfigIssue(f, ln, fd, _join(ms)) for (f, ln, fd), ms in grouped.items()]


def _join(messages: list[str]) -> str:
    """One message for the errors of a union's members: 'expected X or Y, got Z'."""
    heads = [m.partition(", got ") for m in messages]
    if len({got for _, _, got in heads}) == 1 and all(
            m.startswith("expected ") and sep for m, sep, _ in heads):
        wanted = " or ".join(m.removeprefix("expected ") for m, _, _ in heads)
        return f"expected {wanted}, got {heads[0][2]}"
    return " or ".join(messages)


def data_path(data: Any, loc: tuple) -> DataPath:
    """The elements of a pydantic `loc` that are keys or indices of `data`.

    Pydantic adds entries that are not in the data (union tags, ``function-after[...]``);
    they are skipped, so the result is the deepest node the error belongs to.
    """
    path: list[str | int] = []
    for elem in loc:
        if isinstance(data, dict) and isinstance(elem, str) and elem in data:
            data = data[elem]
        elif isinstance(data, list) and type(elem) is int and 0 <= elem < len(data):
            data = data[elem]
        else:
            continue
        path.append(elem)
    return tuple(path)


def locate(smap: SourceMap, path: DataPath, root_file: str) -> tuple[str, int | None]:
    for end in range(len(path), -1, -1):
        if path[:end] in smap:
            return smap[path[:end]]
    return root_file, None


_EXPECTED = {
    "float_type": "a number", "float_parsing": "a number",
    "int_type": "an integer", "int_parsing": "an integer", "int_from_float": "an integer",
    "bool_type": "true or false", "bool_parsing": "true or false",
    "string_type": "a string", "none_required": "null",
    "list_type": "a list", "tuple_type": "a list", "set_type": "a list",
    "dict_type": "a mapping", "model_type": "a mapping", "model_attributes_type": "a mapping",
    "finite_number": "a finite number",
}
_BOUNDS = {"greater_than": (">", "gt"), "greater_than_equal": (">=", "ge"),
           "less_than": ("<", "lt"), "less_than_equal": ("<=", "le")}


def expected_message(err: Mapping[str, Any]) -> str:
    """Pydantic's message for one error, said as 'expected X, got Y'."""
    kind, msg, ctx, value = err["type"], err["msg"], err.get("ctx") or {}, err.get("input")
    got = f", got {show(value)}"
    if kind in ("missing", "union_tag_not_found"):
        return "field required"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind in ("value_error", "assertion_error"):
        prefix = "Value error, " if kind == "value_error" else "Assertion failed, "
        return str(ctx.get("error") or msg.removeprefix(prefix))
    if kind == "string_pattern_mismatch" and (rule := name_rule(str(ctx.get("pattern", "")))):
        return f"expected {rule}{got}"
    if kind in _EXPECTED:
        return f"expected {_EXPECTED[kind]}{got}"
    if kind in _BOUNDS:
        op, name = _BOUNDS[kind]
        return f"expected a value {op} {ctx.get(name)}{got}"
    if kind in ("literal_error", "enum"):
        return f"expected {ctx.get('expected')}{got}"
    if kind == "union_tag_invalid":
        return f"unknown variant {ctx.get('tag')!r}, expected one of {ctx.get('expected_tags')}"
    if msg.startswith("Input should be "):
        return f"expected {msg.removeprefix('Input should be ')}{got}"
    return msg[:1].lower() + msg[1:]


def _misspelt_fields(errors: list[Mapping[str, Any]], model: type[BaseModel]) -> set[tuple]:
    """Locations of required fields reported missing only because the user misspelt them.

    A typo (`w_inti` for `w_init`) gives pydantic two errors; the unknown-field one, with its
    did-you-mean, says everything, so the matching `missing` error is dropped.
    """
    missing = {tuple(e["loc"]) for e in errors if e["type"] == "missing"}
    out = set()
    for e in errors:
        loc = tuple(e["loc"])
        if e["type"] == "extra_forbidden" and loc:
            close = difflib.get_close_matches(str(loc[-1]), _field_names(model, loc[:-1]), n=1, cutoff=0.6)
            if close and loc[:-1] + (close[0],) in missing:
                out.add(loc[:-1] + (close[0],))
    return out


def suggestion(model: type[BaseModel], loc: tuple) -> str:
    """', did you mean ...?' for an unknown key, from the fields of the model it was in."""
    names = _field_names(model, loc[:-1])
    close = difflib.get_close_matches(str(loc[-1]), names, n=1, cutoff=0.6)
    if close:
        return f", did you mean {close[0]!r}?"
    if 0 < len(names) <= 12:
        return f" (allowed: {', '.join(names)})"
    return ""


def _field_names(model: type[BaseModel], loc: tuple) -> list[str]:
    """Field names (and aliases) of the sub-model(s) at `loc`, found by walking the annotations.

    Loc entries that step into no annotation are skipped, except that a discriminated-union
    tag narrows a union to the members with a ``Literal`` field allowing it.
    """
    candidates: list[Any] = [model]
    for elem in loc:
        stepped = [t for c in _members(candidates) for t in _step(c, elem)]
        if stepped:
            candidates = stepped
        else:
            tagged = [m for m in _members(candidates) if _has_tag(m, elem)]
            candidates = tagged or candidates
    names: list[str] = []
    for member in _members(candidates):
        if _is_model(member):
            for name, info in member.model_fields.items():
                for n in (name, info.alias):
                    if n and n not in names:
                        names.append(n)
    return names


def _members(annotations: list[Any]) -> list[Any]:
    """Flatten ``Annotated``, ``Optional`` and unions into their member types."""
    out: list[Any] = []
    for ann in annotations:
        origin = typing.get_origin(ann)
        if origin is typing.Annotated:
            out.extend(_members([typing.get_args(ann)[0]]))
        elif origin is typing.Union or origin is types.UnionType:
            out.extend(_members(list(typing.get_args(ann))))
        else:
            out.append(ann)
    return out


def _is_model(ann: Any) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def _step(ann: Any, elem: Any) -> list[Any]:
    if _is_model(ann):
        for name, info in ann.model_fields.items():
            if elem in (name, info.alias):
                return [info.annotation]
        return []
    origin, args = typing.get_origin(ann), typing.get_args(ann)
    if origin is None or not args or not isinstance(origin, type):
        return []
    if issubclass(origin, Mapping) and isinstance(elem, str):
        return [args[-1]]
    if issubclass(origin, tuple) and type(elem) is int:
        return [args[0] if args[-1] is Ellipsis else args[min(elem, len(args) - 1)]]
    if issubclass(origin, (Sequence, set, frozenset)) and type(elem) is int:
        return [args[0]]
    return []


def _has_tag(ann: Any, tag: Any) -> bool:
    if not _is_model(ann):
        return False
    return any(typing.get_origin(info.annotation) is typing.Literal
               and tag in typing.get_args(info.annotation)
               for info in ann.model_fields.values())
