"""Writing the project's files atomically (JSON, YAML, CSV tables), reading a JSON input and naming an
input file in an output."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

PACKAGE_DIR = Path(__file__).resolve().parents[1]
"""The ``cavefrag`` package folder (named ``package:cavefrag/…`` by :func:`file_record`)."""


def write_json(path: str | Path, data: Mapping[str, Any]) -> None:
    """Write ``data`` as indented JSON (atomically)."""
    atomic_write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def read_json(path: str | Path | None) -> Any:
    """The parsed JSON file at ``path``; None without a path (an optional input a rule does not have)."""
    return json.loads(Path(path).read_text()) if path else None


def write_yaml(path: str | Path, data: Mapping[str, Any]) -> None:
    """Write a mapping as block-style YAML (key order kept), atomically."""
    atomic_write_text(path, yaml.safe_dump(dict(data), sort_keys=False, allow_unicode=True))


def write_dataframe_csv(path: str | Path, frame: pd.DataFrame, float_format: str | None = "%.17g") -> None:
    """Write a table as CSV (atomically), floats with full precision; ``float_format=None`` writes
    each float as the shortest text that reads back the same (for figures already rounded: 0.42, not
    0.41999999999999998)."""
    atomic_write_text(path, frame.to_csv(index=False, float_format=float_format))


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` via a temp file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def file_record(path: str | Path) -> dict[str, str]:
    """How an output names an input file: shareable, never an absolute machine path.

    ``path`` relative to the working directory (or ``package:cavefrag/<…>`` for a file shipped in
    the package, wherever it is installed) and the SHA-256 of its bytes, so a reader can tell
    whether their copy is the same file.
    """
    resolved = Path(path).resolve()
    if resolved.is_relative_to(PACKAGE_DIR):
        name = f"package:cavefrag/{resolved.relative_to(PACKAGE_DIR).as_posix()}"
    else:
        name = Path(os.path.relpath(resolved, Path.cwd())).as_posix()
    return {"path": name, "sha256": hashlib.sha256(resolved.read_bytes()).hexdigest()}
