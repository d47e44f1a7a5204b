"""Helpers of the config tests (one place): a base config, setting a dotted key, the error a bad value
gets, and every number key of a schema section."""

from __future__ import annotations

import copy
import itertools
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from cavefrag.config import ConfigError, validate_config
from cavefrag.core.schema import load_schema

REPO = Path(__file__).resolve().parents[1]
BASE = REPO / "config" / "config.yaml"
NAN, INF = float("nan"), float("inf")
DELETE = object()
"""The value of :func:`set_key` that removes the key."""
SCHEMA = load_schema()


def base_config() -> dict:
    """The default mine's file as written (no defaults filled)."""
    return yaml.safe_load(BASE.read_text())


def set_key(cfg: dict, dotted: str, value: Any) -> None:
    """Set ``cfg['a']['b'][2]['c'] = value`` for ``dotted = 'a.b[2].c'`` (``DELETE`` removes it)."""
    parts = [int(p) if p.isdigit() else p for p in re.findall(r"[^.\[\]]+", dotted)]
    node: Any = cfg
    for part, child in itertools.pairwise(parts):
        if isinstance(node, dict) and part not in node:  # a section the file leaves to the defaults
            node[part] = [] if isinstance(child, int) else {}
        node = node[part]
    if isinstance(node, list) and isinstance(parts[-1], int):
        node.extend([1.0] * (parts[-1] + 1 - len(node)))
    if value is DELETE:
        del node[parts[-1]]
    else:
        node[parts[-1]] = value


def rejected(cfg: dict, key: str, value: Any) -> str:
    bad = copy.deepcopy(cfg)
    set_key(bad, key, value)
    with pytest.raises(ConfigError) as info:
        validate_config(bad)
    return str(info.value)


def number_keys(schema: dict, section: str) -> Iterator[str]:
    """Every number key of a schema section, list items as ``[0]``: new keys are covered too."""

    def walk(sub: dict, prefix: str) -> Iterator[str]:
        kind = sub.get("type")
        kinds = kind if isinstance(kind, list) else [kind]
        if "object" in kinds:
            for key, child in sub.get("properties", {}).items():
                yield from walk(child, f"{prefix}.{key}")
        elif "array" in kinds:
            yield from walk(sub.get("items", {}), f"{prefix}[0]")
        elif "number" in kinds:
            yield prefix

    yield from walk(schema["properties"][section], section)
