"""The one YAML reader of every spec: parsed once, with positions, and bounded.

A spec file is small and written by hand, so anything else is refused with one located line
before it can cost time or memory: files over :data:`MAX_BYTES`, trees that expand (through
aliases) to more than :data:`MAX_NODES` nodes or nest deeper than :data:`MAX_DEPTH`, duplicate
keys (YAML would keep the last one silently), bytes that are not UTF-8, NUL bytes, and paths
that are not files. Booleans follow YAML 1.2 (only ``true``/``false``), so ``on: pad`` keeps the
key ``"on"``; everything else is PyYAML's safe loader, in its libyaml (C) build where the
wheel has it: the same nodes, marks and data, about 5x faster (a task's worker reads some 25
specs while it builds).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from skillchain.errors import SpecError

Loc = tuple[str | int, ...]
Marks = dict[Loc, tuple[int, int]]

MAX_BYTES = 1_000_000
"""A spec file's size limit (the largest shipped spec is a few kB)."""
MAX_NODES = 100_000
"""Nodes a spec may expand to, aliases followed (the shipped ones have hundreds)."""
MAX_DEPTH = 40
"""Nesting depth of mappings and lists (the shipped specs nest 6 deep)."""


_Safe: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_Safe):  # type: ignore[valid-type,misc]
    """SafeLoader with YAML 1.2 booleans: only true/false, so ``on: pad`` keeps the key "on"."""


_Loader.yaml_implicit_resolvers = {
    ch: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"),
)


def _at(path: Path, mark: yaml.Mark | None) -> str:
    return f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)


def _text(path: Path) -> str:
    """The file's text, or one located line saying why it is not a spec file."""
    try:
        if path.is_dir():
            raise SpecError(f"{path}: is a folder, not a spec file")
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise SpecError(f"{path}: {size:,} bytes; a spec file has at most {MAX_BYTES:,}")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SpecError(f"{path}: no such file") from None
    except OSError as exc:
        raise SpecError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if b"\0" in raw:
        line = raw[: raw.index(b"\0")].count(b"\n") + 1
        raise SpecError(f"{path}:{line}: a NUL byte; a spec is a YAML text file, not a binary one")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start]
        line = before.count(b"\n") + 1
        col = exc.start - (before.rfind(b"\n") + 1) + 1
        raise SpecError(
            f"{path}:{line}:{col}: not UTF-8 (byte 0x{raw[exc.start]:02x}); save the file as UTF-8"
        ) from None


def _check(path: Path, root: yaml.Node) -> Marks:
    """Refuses duplicate keys and trees too large or too deep; returns the (line, column) of
    every key and list item, by where it stands in the data."""
    marks: Marks = {}
    count = 0
    stack: list[tuple[yaml.Node, Loc]] = [(root, ())]
    while stack:
        node, loc = stack.pop()
        count += 1
        if count > MAX_NODES:
            raise SpecError(
                f"{_at(path, node.start_mark)}: the file expands to more than {MAX_NODES:,} values "
                "(aliases followed); a spec is much smaller"
            )
        if len(loc) > MAX_DEPTH:
            raise SpecError(f"{_at(path, node.start_mark)}: nested more than {MAX_DEPTH} levels deep")
        marks.setdefault(loc, (node.start_mark.line + 1, node.start_mark.column + 1))
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, yaml.Mark] = {}
            children = []
            for key_node, value_node in node.value:
                key = key_node.value
                if isinstance(key_node, yaml.ScalarNode) and key != "<<":
                    if key in seen:
                        where, first = _at(path, key_node.start_mark), seen[key].line + 1
                        raise SpecError(f"{where}: duplicate key {key!r} (first at line {first}); keep one")
                    seen[key] = key_node.start_mark
                marks[(*loc, key)] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
                children.append((value_node, (*loc, key)))
            stack.extend(reversed(children))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(reversed([(item, (*loc, i)) for i, item in enumerate(node.value)]))
    return marks


def read_yaml(path: Path) -> tuple[Any, Marks]:
    """Reads a YAML spec file once: its data, and the (line, column) of every key and list item.

    Raises:
        SpecError: One line naming the file (and the line where there is one): missing, a folder,
            too large, not UTF-8 text, a YAML syntax error, a duplicate key, or a tree too large
            or too deep.
    """
    text = _text(path)
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:  # a control character PyYAML refuses outright
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        raise SpecError(
            f"{path}:{line}:{col}: character #x{exc.character:04x} is not allowed in YAML"
        ) from None
    try:
        node = loader.get_single_node()
        marks = _check(path, node) if node is not None else {}
        data = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as exc:
        where = _at(path, exc.problem_mark or exc.context_mark)
        if "maximum nesting depth" in str(exc.problem):  # libyaml's own limit (1000)
            raise SpecError(f"{where}: nested more than {MAX_DEPTH} levels deep") from None
        raise SpecError(f"{where}: YAML syntax error: {exc.problem or exc.context}") from None
    except yaml.YAMLError as exc:
        raise SpecError(f"{path}: not YAML ({exc})") from None
    except RecursionError:  # PyYAML composes recursively: a pathological nesting ends here
        raise SpecError(f"{path}: nested more than {MAX_DEPTH} levels deep") from None
    finally:
        loader.dispose()
    return data, marks
