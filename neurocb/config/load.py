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

import dataclasses
import difflib
import hashlib
import json
import os
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import yaml
from pydantic import BaseModel, ValidationError

__all__ = [
    "SET_FILE",
    "ConfigError",
    "ConfigIssue",
    "SourceMap",
    "config_hash",
    "dump_yaml",
    "load",
    "locate_issues",
    "read_yaml",
    "validate_data",
]

SET_FILE = "<--set>"
"""File name reported for ``--set`` overrides and the values they introduce."""

DataPath = tuple[str | int, ...]
SourceMap = dict[DataPath, tuple[str, int | None]]
"""Maps a data path (mapping keys and list indices) to the ``(file, line)`` it was written at.

For a mapping entry the line is that of its key, for a list item that of the item; ``()`` is
the document root.  Lines are 1-based; ``None`` when unknown (``--set`` values).
"""

_YAML_TAG = "tag:yaml.org,2002:"
_INCLUDE_TAG = "!include"
_REPLACE_TAG = "!replace"
_EXTENDS_KEY = "extends"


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


# ---------------------------------------------------------------------------------------------
# Reading


@dataclasses.dataclass
class _Node:
    """A value and where it was written, kept through composition and overrides.

    ``value`` is a ``dict[str, _Node]``, a ``list[_Node]`` or a plain scalar.
    """

    value: Any
    file: str
    line: int | None
    replace: bool = False
    """Written with ``!replace``: replaces the base's value in an ``extends`` merge, not merged into it."""


def _dotted(path: DataPath) -> str:
    return ".".join(map(str, path))


def _display(path: Path) -> str:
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


MAX_VALUES = 200_000
"""Most values (mappings, lists, scalars) a config may reach again through YAML aliases (``*name``
repeats the node ``&name`` marks, with everything inside it). Values written out, however many,
do not count. The limit stops an alias bomb (a few lines of aliases of aliases that expand to
billions of values) with one error instead of a hang and a MemoryError; the shipped configs use
no aliases at all."""


class _Reader:
    """Builds :class:`_Node` trees from YAML files, collecting issues instead of stopping."""

    def __init__(self) -> None:
        self.issues: list[ConfigIssue] = []
        self._open: list[Path] = []
        self._active: set[int] = set()
        self._constructor = yaml.SafeLoader("")
        self._seen: set[int] = set()
        self._repeated = 0

    def issue(self, file: str, line: int | None, path: DataPath, message: str) -> None:
        self.issues.append(ConfigIssue(file, line, _dotted(path), message))

    def file(self, path: Path, prefix: DataPath,
             site: tuple[str, int | None, DataPath] | None) -> _Node | None:
        """Read one file, expanding its includes and ``extends``.

        Parameters
        ----------
        path : Path
            File to read.
        prefix : tuple
            Data path at which the file's content lands, so that issues name full paths.
        site : (file, line, data path) or None
            The ``!include`` / ``extends`` entry that asked for the file, where a missing
            file or a cycle is reported.

        Returns
        -------
        _Node or None
            ``None`` when the file could not be read or parsed (an issue was recorded).
        """
        shown = _display(path)
        resolved = path.resolve()
        if resolved in self._open:
            chain = self._open[self._open.index(resolved):] + [resolved]
            self.issue(*site, "include cycle: " + " -> ".join(_display(p) for p in chain))
            return None
        try:
            text = path.read_bytes().decode("utf-8")
        except FileNotFoundError:
            if site is None:
                self.issue(shown, None, (), "file not found")
            else:
                self.issue(*site, f"file not found: {shown}")
            return None
        except UnicodeDecodeError as exc:
            self.issue(shown, None, (), f"not a UTF-8 text file ({exc.reason})")
            return None
        except OSError as exc:
            self.issue(shown, None, (), f"cannot read file: {exc.strerror}")
            return None
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as exc:
            self._syntax_issue(exc, shown)
            return None
        self._open.append(resolved)
        try:
            if root is None:
                return _Node(None, shown, None)
            node = self.node(root, shown, path.parent, prefix)
            return self._extends(node, path, prefix)
        finally:
            self._open.pop()

    def text(self, text: str, path: DataPath) -> _Node | None:
        """Parse an override value; its nodes have no line."""
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or str(exc)
            self.issue(SET_FILE, None, path, f"invalid value {text!r}: {problem}")
            return None
        if root is None:
            return _Node(None, SET_FILE, None)
        node = self.node(root, SET_FILE, Path.cwd(), path)
        _forget_lines(node)
        return node

    def _syntax_issue(self, exc: yaml.YAMLError, shown: str) -> None:
        """Report a parse error at the line the user has to fix.

        The scanner detects an unfinished token (a key without ':', an unclosed quote) only
        on a later line, so its context mark, the token's start, is used; the parser's
        problem mark is the offending line itself.
        """
        problem = getattr(exc, "problem", None) or str(exc)
        context = getattr(exc, "context", None) or ""
        mark = getattr(exc, "problem_mark", None)
        if context.startswith("while scanning") and getattr(exc, "context_mark", None):
            mark = exc.context_mark
        if context and not context.startswith("while"):
            problem = f"{context}, {problem}"
        elif "end of stream" in problem:
            problem = f"{problem} {context}".strip()
        if "<block" in problem:
            problem += " (check the indentation)"
        self.issue(shown, mark.line + 1 if mark else None, (), f"invalid YAML: {problem}")

    def node(self, ynode: yaml.Node, file: str, base: Path, path: DataPath,
             line: int | None = None) -> _Node:
        """Convert a composed YAML node; `line` overrides its own (a mapping key's line)."""
        line = line if line is not None else ynode.start_mark.line + 1
        if id(ynode) in self._seen:
            self._repeated += 1
            if self._repeated > MAX_VALUES:
                if self._repeated == MAX_VALUES + 1:
                    self.issue(file, line, path[:1], f"more than {MAX_VALUES:,} values repeated through aliases "
                               "(aliases nested in aliases?); write the values out or use fewer aliases")
                return _Node(None, file, line)
        else:
            self._seen.add(id(ynode))
        if ynode.tag == _INCLUDE_TAG:
            return self._include(ynode, file, base, path, line)
        if ynode.tag == _REPLACE_TAG:
            if not isinstance(ynode, yaml.MappingNode):
                self.issue(file, line, path, f"{_REPLACE_TAG} applies to a mapping")
                return _Node(None, file, line)
            ynode = yaml.MappingNode(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, ynode.value,
                                     ynode.start_mark, ynode.end_mark, ynode.flow_style)
            return dataclasses.replace(self.node(ynode, file, base, path, line), replace=True)
        if ynode.tag.startswith("!"):
            self.issue(file, line, path,
                       f"unknown tag {ynode.tag!r} (only {_INCLUDE_TAG} and {_REPLACE_TAG} are known)")
            return _Node(None, file, line)
        if isinstance(ynode, yaml.ScalarNode):
            return _Node(self._scalar(ynode, file, path), file, line)
        if id(ynode) in self._active:
            self.issue(file, line, path, "recursive alias")
            return _Node(None, file, line)
        self._active.add(id(ynode))
        try:
            if isinstance(ynode, yaml.SequenceNode):
                items = [self.node(y, file, base, path + (i,)) for i, y in enumerate(ynode.value)]
                return _Node(items, file, line)
            return _Node(self._mapping(ynode, file, base, path), file, line)
        finally:
            self._active.discard(id(ynode))

    def _scalar(self, ynode: yaml.ScalarNode, file: str, path: DataPath) -> Any:
        try:
            return self._constructor.construct_object(ynode)
        except (yaml.YAMLError, ValueError) as exc:
            problem = getattr(exc, "problem", None) or str(exc)
            self.issue(file, ynode.start_mark.line + 1, path, f"invalid value: {problem}")
            return None

    def _mapping(self, ynode: yaml.MappingNode, file: str, base: Path,
                 path: DataPath) -> dict[str, _Node]:
        entries: dict[str, _Node] = {}
        merged: dict[str, _Node] = {}
        first_line: dict[str, int] = {}
        for knode, vnode in ynode.value:
            kline = knode.start_mark.line + 1
            if knode.tag == _YAML_TAG + "merge":
                merged.update(self._merge_key(vnode, file, base, path))
                continue
            key = self._scalar(knode, file, path) if isinstance(knode, yaml.ScalarNode) else knode
            if not isinstance(key, str):
                shown = "a mapping or list" if isinstance(key, yaml.Node) else _show(key)
                self.issue(file, kline, path, f"keys must be strings, got {shown} (quote it)")
                continue
            if key in first_line:
                self.issue(file, kline, path + (key,),
                           f"duplicate key (first defined on line {first_line[key]})")
                continue
            first_line[key] = kline
            entries[key] = self.node(vnode, file, base, path + (key,), line=kline)
        return {**merged, **entries}

    def _merge_key(self, vnode: yaml.Node, file: str, base: Path,
                   path: DataPath) -> dict[str, _Node]:
        """Entries of a YAML ``<<`` merge key; earlier mappings in a list take precedence."""
        sources = vnode.value if isinstance(vnode, yaml.SequenceNode) else [vnode]
        merged: dict[str, _Node] = {}
        for source in reversed(sources):
            node = self.node(source, file, base, path)
            if not isinstance(node.value, dict):
                self.issue(file, node.line, path, "'<<' expects a mapping or a list of mappings")
                continue
            merged.update(node.value)
        return merged

    def _include(self, ynode: yaml.Node, file: str, base: Path, path: DataPath,
                 line: int) -> _Node:
        target = ynode.value if isinstance(ynode, yaml.ScalarNode) else None
        if not target:
            self.issue(file, line, path, f"{_INCLUDE_TAG} expects a file path")
        else:
            node = self.file(base / target, path, (file, line, path))
            if node is not None:
                return node
        return _Node(None, file, line)

    def _extends(self, node: _Node, path: Path, prefix: DataPath) -> _Node:
        """Deep-merge the bases listed under a top-level ``extends`` key below `node`."""
        if not isinstance(node.value, dict) or _EXTENDS_KEY not in node.value:
            return node
        entry = node.value.pop(_EXTENDS_KEY)
        where = prefix + (_EXTENDS_KEY,)
        names = entry.value if isinstance(entry.value, list) else [entry]
        merged: _Node | None = None
        for name in names:
            if not isinstance(name.value, str) or not name.value:
                self.issue(name.file, name.line, where,
                           f"expected a file path or a list of file paths, got {_show(name.value)}")
                continue
            base = self.file(path.parent / name.value, prefix, (name.file, name.line, where))
            if base is not None:
                merged = base if merged is None else _merge(merged, base)
        return node if merged is None else _merge(merged, node)

    def override(self, root: _Node, text: str) -> None:
        """Apply one ``dotted.path=value`` override to `root` in place."""
        key, sep, value_text = text.partition("=")
        key = key.strip()
        if not sep:
            self.issue(SET_FILE, None, (key,), f"expected 'path=value', got {text!r} (no '=')")
            return
        parts = key.split(".")
        if not all(parts):
            self.issue(SET_FILE, None, (key,), "empty path segment")
            return
        value = self.text(value_text, (key,))
        if value is None:
            return
        parent = root
        for depth, part in enumerate(parts):
            where = _dotted(tuple(parts[:depth])) or "the document"
            last = depth == len(parts) - 1
            if parent.value is None:
                parent.value = {}
            container = parent.value
            if isinstance(container, dict):
                if last:
                    container[part] = value
                    return
                parent = container.setdefault(part, _Node(None, SET_FILE, None))
            elif isinstance(container, list):
                if not part.lstrip("-").isdigit():
                    self.issue(SET_FILE, None, (key,),
                               f"{where} is a list, {part!r} is not an index")
                    return
                index = int(part)
                if not -len(container) <= index < len(container):
                    self.issue(SET_FILE, None, (key,),
                               f"index {index} out of range ({where} has {len(container)} items)")
                    return
                if last:
                    container[index] = value
                    return
                parent = container[index]
            else:
                self.issue(SET_FILE, None, (key,),
                           f"cannot set {part!r}: {where} is {_show(container)}, not a mapping")
                return


def _forget_lines(node: _Node) -> None:
    node.line = None
    if isinstance(node.value, dict):
        children: typing.Iterable[_Node] = node.value.values()
    elif isinstance(node.value, list):
        children = node.value
    else:
        return
    for child in children:
        _forget_lines(child)


def _merge(base: _Node, over: _Node) -> _Node:
    """Deep merge: mappings merge key by key, anything else (or a ``!replace`` mapping) in `over`
    replaces `base`."""
    if over.replace or not (isinstance(base.value, dict) and isinstance(over.value, dict)):
        return over
    merged = dict(base.value)
    for key, node in over.value.items():
        merged[key] = _merge(merged[key], node) if key in merged else node
    return _Node(merged, over.file, over.line)


def _plain(node: _Node, path: DataPath, smap: SourceMap) -> Any:
    smap[path] = (node.file, node.line)
    if isinstance(node.value, dict):
        return {k: _plain(v, path + (k,), smap) for k, v in node.value.items()}
    if isinstance(node.value, list):
        return [_plain(v, path + (i,), smap) for i, v in enumerate(node.value)]
    return node.value


def read_yaml(path: str | os.PathLike[str], overrides: Sequence[str] = ()) -> tuple[Any, SourceMap]:
    """Read a YAML file with its includes, ``extends`` bases and overrides applied.

    Parameters
    ----------
    path : str or PathLike
        The file to read; includes and bases are relative to the file naming them.
    overrides : sequence of str
        ``dotted.path=value`` strings applied in order to the composed document; paths are
        those of the whole document.  Missing or null intermediate mappings are created.

    Returns
    -------
    data : Any
        Plain Python data (dicts, lists, scalars).
    smap : SourceMap
        Where each entry of `data` was written.

    Raises
    ------
    ConfigError
        With every syntax, include, key and override problem found.
    """
    reader = _Reader()
    root = reader.file(Path(path), (), None)
    if root is not None:
        for text in overrides:
            reader.override(root, text)
    if reader.issues:
        raise ConfigError(reader.issues)
    smap: SourceMap = {}
    return _plain(root, (), smap), smap


# ---------------------------------------------------------------------------------------------
# Validation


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
    root_file = _display(Path(path))
    prefix: DataPath = ()
    for part in key.split(".") if key else ():
        if not isinstance(data, dict) or part not in data:
            file, line = _locate(smap, prefix, root_file)
            raise ConfigError([ConfigIssue(file, line, key, "section not found")])
        data, prefix = data[part], prefix + (part,)
    return validate_data(data, smap, model, root_file=root_file, prefix=prefix)


def validate_data(data: Any, smap: SourceMap, model: type[BaseModel], *, root_file: str,
                  prefix: DataPath = ()) -> BaseModel:
    """Validate already-read data as `model`, locating each pydantic error in the files.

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
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_issues(exc, data, smap, model, str(root_file), tuple(prefix))) from None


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
        file, line = _locate(smap, prefix + _data_path(data, tuple(loc)), str(root_file))
        issues.append(ConfigIssue(file, line, _dotted(prefix + tuple(loc)), message))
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
        path = _data_path(data, loc)
        field = path
        message = _message(err)
        if kind in ("missing", "union_tag_not_found") and loc and path[-1:] != loc[-1:]:
            field = path + (loc[-1],)
        elif kind == "extra_forbidden" and loc:
            message += _suggestion(model, loc)
        file, line = _locate(smap, prefix + path, root_file)
        messages = grouped.setdefault((file, line, _dotted(prefix + field)), [])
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


def _data_path(data: Any, loc: tuple) -> DataPath:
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


def _locate(smap: SourceMap, path: DataPath, root_file: str) -> tuple[str, int | None]:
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


def _message(err: Mapping[str, Any]) -> str:
    """Pydantic's message for one error, said as 'expected X, got Y'."""
    kind, msg, ctx, value = err["type"], err["msg"], err.get("ctx") or {}, err.get("input")
    got = f", got {_show(value)}"
    if kind in ("missing", "union_tag_not_found"):
        return "field required"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind in ("value_error", "assertion_error"):
        prefix = "Value error, " if kind == "value_error" else "Assertion failed, "
        return str(ctx.get("error") or msg.removeprefix(prefix))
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


def _show(value: Any) -> str:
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


def _suggestion(model: type[BaseModel], loc: tuple) -> str:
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


# ---------------------------------------------------------------------------------------------
# Output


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
