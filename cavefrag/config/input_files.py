"""Every config key that names an input file, and the check that each exists, is readable and parses."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from cavefrag.core.errors import key_value


def _lab_data(path: Path) -> object:
    from cavefrag.shear_cell.lab import read_lab_data  # pandas and scipy only when a file is named

    return read_lab_data(path)


def _measured_psd(path: Path) -> object:
    from cavefrag.hybrid.measured import read_measured_psd

    return read_measured_psd(path)


def _schedule(path: Path) -> object:
    from cavefrag.cave.schedule_csv import read_schedule_csv

    return read_schedule_csv(path)


INPUT_FILES: dict[tuple[str, ...], Callable[[Path], object]] = {
    ("attrition", "lab_data_csv"): _lab_data,
    ("measured", "drawpoint", "*"): _measured_psd,
    ("measured", "sag_feed_csv"): _measured_psd,
    ("cave", "draw", "schedule_csv"): _schedule,
}
"""Every config key naming an input file (``None`` = none given; ``*`` = every value of a mapping) →
a reader that raises ``ValueError`` on bad content. A new file key must be added here to be checked
at validation."""


def _named_files(node: Any, keys: tuple[str, ...], prefix: str) -> list[tuple[str, Any]]:
    """(dotted key, value) of every file the key pattern names in ``node``."""
    if not keys:
        if isinstance(node, list):  # a list of files (measured.drawpoint campaigns)
            return [(f"{prefix}[{k}]", item) for k, item in enumerate(node)]
        return [] if node is None else [(prefix, node)]
    if not isinstance(node, Mapping):
        return []
    head, rest = keys[0], keys[1:]
    names = list(node) if head == "*" else [head]
    return [
        found
        for name in names
        for found in _named_files(node.get(name), rest, f"{prefix}.{name}" if prefix else str(name))
    ]


def check_input_files(config: Mapping[str, Any]) -> None:
    """Each named input file exists (relative to the working directory), is readable and parses."""
    for pattern, read in INPUT_FILES.items():
        for key, node in _named_files(config, pattern, ""):
            _check_file(key, node, read)


def _check_file(key: str, node: Any, read: Callable[[Path], object]) -> None:
    path = Path(node)
    if not path.exists():
        raise ValueError(
            f"{key_value(key, node)}: no such file (relative to the working directory {Path.cwd()})"
        )
    if not path.is_file() or not os.access(path, os.R_OK):
        raise ValueError(f"{key_value(key, node)}: not a readable file")
    try:
        read(path)
    except ValueError as exc:
        message = str(exc)  # a reader that names the key itself (the schedule) is passed on as it is
        raise ValueError(
            message if message.startswith("config key '") else f"{key_value(key, node)}: {exc}"
        ) from exc
