"""Read a YAML config file strictly: UTF-8 only, no duplicate keys, one-line errors naming file and place.

PyYAML's ``safe_load`` keeps the last of two equal keys silently and a stray Latin-1 byte ends in a
``UnicodeDecodeError`` traceback. Here the file is decoded as UTF-8 (error: the byte offset), composed
into YAML nodes, checked for duplicate keys (error: the dotted key and both lines) and only then
constructed with the safe loader, so values and types are exactly what ``yaml.safe_load`` (and
Snakemake) give.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from cavefrag.core.textfiles import read_utf8

_MERGE_TAG = "tag:yaml.org,2002:merge"


class StrictYAMLError(ValueError):
    """A config file that cannot be read, is not UTF-8, is not YAML or repeats a key."""


def read_yaml_strict(path: str | Path) -> Any:
    """The document in ``path`` (``None`` if empty); :class:`StrictYAMLError` with a one-line message."""
    path = Path(path)
    text = read_utf8(path, "config", StrictYAMLError)
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_duplicates(node, path, "", set())
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        raise StrictYAMLError(f"cannot read config {path}: {_one_line(exc)}") from exc
    except yaml.YAMLError as exc:
        raise StrictYAMLError(f"cannot read config {path}: {' '.join(str(exc).split())}") from exc
    finally:
        loader.dispose()


def _one_line(exc: yaml.MarkedYAMLError) -> str:
    parts = [p for p in (exc.context, exc.problem) if p]
    where = (
        f" at line {exc.problem_mark.line + 1}, column {exc.problem_mark.column + 1}"
        if exc.problem_mark
        else ""
    )
    return f"{'; '.join(parts) or 'invalid YAML'}{where}"


def _child(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_duplicates(node: yaml.Node, path: Path, prefix: str, seen_nodes: set[int]) -> None:
    """Raise on the first key repeated within one mapping, anywhere below ``node``."""
    if id(node) in seen_nodes:  # an alias to a node already checked (and no endless recursion)
        return
    seen_nodes.add(id(node))
    if isinstance(node, yaml.MappingNode):
        first: dict[tuple[str, str], int] = {}
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG:
                continue
            label = str(key_node.value) if isinstance(key_node, yaml.ScalarNode) else key_node.start_mark.name
            line = key_node.start_mark.line + 1
            ident = (key_node.tag, label)
            if ident in first:
                raise StrictYAMLError(
                    f"config {path}: duplicate key '{_child(prefix, label)}' at line {line} "
                    f"(first at line {first[ident]})"
                )
            first[ident] = line
            _check_duplicates(value_node, path, _child(prefix, label), seen_nodes)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            _check_duplicates(item, path, f"{prefix}[{index}]", seen_nodes)
