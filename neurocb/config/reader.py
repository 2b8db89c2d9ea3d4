"""Reading YAML into plain data with a source map: where every mapping entry and list item was
written, through ``!include``, a top-level ``extends``, ``!replace`` and ``--set`` overrides.

The reader is model-agnostic and collects every problem as a :class:`ConfigIssue` instead of
stopping at the first; see `load.py` for the YAML conventions in brief.
"""

from __future__ import annotations

import dataclasses
import os
import stat
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from .issues import SET_FILE, ConfigError, ConfigIssue, DataPath, SourceMap, display, dotted, show

__all__ = ["MAX_BYTES", "MAX_DEPTH", "MAX_FILES", "MAX_VALUES", "read_yaml"]

_YAML_TAG = "tag:yaml.org,2002:"
_INCLUDE_TAG = "!include"
_REPLACE_TAG = "!replace"
_EXTENDS_KEY = "extends"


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


MAX_VALUES = 200_000
"""Most values (mappings, lists, scalars) a config may reach again through YAML aliases (``*name``
repeats the node ``&name`` marks, with everything inside it). Values written out, however many,
do not count. The limit stops an alias bomb (a few lines of aliases of aliases that expand to
billions of values) with one error instead of a hang and a MemoryError; the shipped configs use
no aliases at all."""


MAX_FILES = 256
"""Most files one document may read through ``!include`` and ``extends``, counting a file each
time it is read. A chain of files each including the next twice doubles the reads per link: 24
links would read 16 million files and never finish; the shipped experiments read fewer than 20."""

MAX_BYTES = 16 * 2**20
"""Most bytes one document may read over all its files (16 MiB; the shipped experiments read about
50 kB). Only regular files are read at all: ``!include /dev/zero`` would never end."""

MAX_DEPTH = 64
"""Deepest nesting of mappings and lists (the shipped configs nest 6 deep). Deeper data would
exhaust Python's recursion limit somewhere between reading it and running it."""


class _Reader:
    """Builds :class:`_Node` trees from YAML files, collecting issues instead of stopping."""

    def __init__(self) -> None:
        self.issues: list[ConfigIssue] = []
        self._open: list[Path] = []
        self._active: set[int] = set()
        self._constructor = yaml.SafeLoader("")
        self._seen: set[int] = set()
        self._repeated = 0
        self._files = 0
        self._bytes = 0
        self._exhausted = False
        self._too_deep = False

    def issue(self, file: str, line: int | None, path: DataPath, message: str) -> None:
        self.issues.append(ConfigIssue(file, line, dotted(path), message))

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
        shown = display(path)
        resolved = path.resolve()
        if resolved in self._open:
            chain = self._open[self._open.index(resolved):] + [resolved]
            self.issue(*site, "include cycle: " + " -> ".join(display(p) for p in chain))
            return None
        if self._exhausted:
            return None
        try:
            text = self._read(path, shown, site)
            if text is None:
                return None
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
        before = len(self.issues)
        root = self._compose(text, shown, None, ())
        if root is None:
            return None if len(self.issues) > before else _Node(None, shown, None)
        self._open.append(resolved)
        try:
            node = self.node(root, shown, path.parent, prefix)
            return self._extends(node, path, prefix)
        finally:
            self._open.pop()

    def _read(self, path: Path, shown: str, site: tuple[str, int | None, DataPath] | None) -> str | None:
        """The text of `path` if it is a regular file within the document's budgets
        (`MAX_FILES`, `MAX_BYTES`), else ``None`` with an issue."""
        where = site if site is not None else (shown, None, ())
        self._files += 1
        if self._files > MAX_FILES:
            self._exhausted = True
            self.issue(*where, f"more than {MAX_FILES} files read through !include and extends "
                       "(does a file include another more than once, over and over?)")
            return None
        mode = path.stat().st_mode
        if not stat.S_ISREG(mode):
            kind = "a folder" if stat.S_ISDIR(mode) else "a device, pipe or socket"
            self.issue(*where, f"{shown} is {kind}, not a regular file")
            return None
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES - self._bytes + 1)
        self._bytes += len(data)
        if self._bytes > MAX_BYTES:
            self._exhausted = True
            self.issue(*where, f"more than {MAX_BYTES // 2**20} MiB read through !include and extends "
                       f"(reading {shown})")
            return None
        return data.decode("utf-8")

    def _compose(self, text: str, file: str, raw: str | None, path: DataPath) -> yaml.Node | None:
        """Compose `text` (a file's, or the override `raw`'s value); ``None`` for an empty
        document, or with an issue recorded."""
        try:
            return yaml.compose(text, Loader=yaml.SafeLoader)
        except RecursionError:
            self.issue(file, None, path, f"nested more than {MAX_DEPTH} levels deep")
        except yaml.YAMLError as exc:
            if raw is None:
                self._syntax_issue(exc, file)
            else:
                problem = getattr(exc, "problem", None) or str(exc)
                self.issue(file, None, path, f"invalid value {raw!r}: {problem}")
        return None

    def text(self, text: str, path: DataPath) -> _Node | None:
        """Parse an override value; its nodes have no line."""
        before = len(self.issues)
        root = self._compose(text, SET_FILE, text, path)
        if len(self.issues) > before:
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
        if len(path) > MAX_DEPTH:
            if not self._too_deep:
                self._too_deep = True
                self.issue(file, None if file == SET_FILE else line, path[:1], f"nested more than {MAX_DEPTH} levels deep")
            return _Node(None, file, line)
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
                shown = "a mapping or list" if isinstance(key, yaml.Node) else show(key)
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
                           f"expected a file path or a list of file paths, got {show(name.value)}")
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
            where = dotted(tuple(parts[:depth])) or "the document"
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
                           f"cannot set {part!r}: {where} is {show(container)}, not a mapping")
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
