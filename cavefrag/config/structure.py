"""Checks of a config's shape before the schema runs: nesting depth and NaN/±inf anywhere."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from typing import Any

from cavefrag.core.errors import key_value

MAX_NESTING = 24
"""Deepest nesting of sections and lists in a config. The schema validator recurses into every level
(a 150-level oversize circuit ended in a RecursionError); a circuit device is 3 levels deep and
each oversize circuit inside it adds 2, so this allows 10 nested oversize circuits."""


def leaves(node: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """``(dotted key, value)`` of every scalar below ``node``; list items as ``key[i]``."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            yield from leaves(value, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(node, list | tuple):
        for index, value in enumerate(node):
            yield from leaves(value, f"{prefix}[{index}]")
    else:
        yield prefix, node


def check_nesting(config: Mapping[str, Any]) -> None:
    """ValueError naming the first key nested deeper than :data:`MAX_NESTING` (walked without
    recursion, before the schema validator recurses)."""
    stack: list[tuple[str, Any, int]] = [("", config, 0)]
    while stack:
        key, node, depth = stack.pop()
        if isinstance(node, Mapping):
            children = [(f"{key}.{k}" if key else str(k), v) for k, v in node.items()]
        elif isinstance(node, list | tuple):
            children = [(f"{key}[{i}]", v) for i, v in enumerate(node)]
        else:
            continue
        if depth >= MAX_NESTING:
            raise ValueError(
                f"config key '{key}': nested more than {MAX_NESTING} sections and lists deep (at most "
                f"{(MAX_NESTING - 4) // 2} oversize circuits inside one another)"
            )
        stack.extend((child, value, depth + 1) for child, value in reversed(children))


def first_non_finite(config: Mapping[str, Any]) -> tuple[str, float] | None:
    """The first NaN or ±inf number in ``config`` (JSON Schema bounds compare false with NaN)."""
    for key, value in leaves(config):
        if isinstance(value, float) and not math.isfinite(value):
            return key, value
    return None


def non_finite_message(key: str, value: float) -> str:
    return f"{key_value(key, value)}: must be a finite number"
