"""Measured drawpoint PSDs: the ``size_m, passing`` CSV used to back-analyse ξ (paper §4.1).

Format (``workflow/schemas/measured_psd.schema.yaml`` describes one row and lists the table rules):
optional leading ``#`` comment lines, a header naming ``size_m`` (sieve aperture, m, > 0) and
``passing`` (cumulative mass fraction finer, 0–1), then at least 3 rows. Sizes strictly monotone
either way (normalised here to decreasing, like :class:`cavefrag.comminution.psd.SizeGrid`);
passing non-increasing as the size decreases. A comment starting with ``SYNTHETIC`` marks data made
by a program (:func:`cavefrag.hybrid.backanalysis.synthetic_measured`), never to be reported as
measured. Every error is a ``ValueError`` naming the file, the row (and line) and the value.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml
from numpy.typing import ArrayLike, NDArray

from cavefrag.resources import REPO_ROOT, repository_file
from cavefrag.tables import atomic_write_text
from cavefrag.textfiles import read_utf8

MEASURED_SCHEMA_PATH = REPO_ROOT / "workflow" / "schemas" / "measured_psd.schema.yaml"
MIN_ROWS = 3
SYNTHETIC_MARK = "SYNTHETIC"


@cache
def load_measured_schema() -> dict[str, Any]:
    """The JSON Schema of one measured-PSD row, as a dict."""
    return yaml.safe_load(repository_file(MEASURED_SCHEMA_PATH).read_text(encoding="utf-8"))


def is_synthetic(comments: Sequence[str]) -> bool:
    """True if a comment starts with ``SYNTHETIC`` (after leading blanks): not measured data."""
    return any(c.lstrip().startswith(SYNTHETIC_MARK) for c in comments)


@dataclass(frozen=True)
class MeasuredPSD:
    """One measured cumulative passing curve; ``sizes_m`` strictly decreasing (m), ``passing`` 0–1.

    Built directly, the table rules are checked too (rows named in the given order, from 1) and
    increasing sizes are reversed. ``synthetic`` is also set when a comment carries the mark.
    """

    sizes_m: NDArray[np.float64]
    passing: NDArray[np.float64]
    source_path: Path | None = None
    comments: tuple[str, ...] = field(default=())
    synthetic: bool = False

    def __post_init__(self) -> None:
        where = str(self.source_path) if self.source_path is not None else "measured PSD"
        sizes, passing = check_table(self.sizes_m, self.passing, where)
        object.__setattr__(self, "sizes_m", sizes)
        object.__setattr__(self, "passing", passing)
        object.__setattr__(self, "comments", tuple(self.comments))
        object.__setattr__(self, "synthetic", bool(self.synthetic) or is_synthetic(self.comments))

    @property
    def n_points(self) -> int:
        """Number of sieve sizes."""
        return int(self.sizes_m.size)


def _row(i: int, lines: Sequence[int] | None) -> str:
    return f"row {i + 1}" + (f" (line {lines[i]})" if lines is not None else "")


def check_table(
    sizes_m: ArrayLike, passing: ArrayLike, where: str, lines: Sequence[int] | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The table rules; return read-only ``(sizes, passing)`` with sizes decreasing.

    ``lines[i]`` is the file line of row ``i`` (for messages); rows are numbered from 1.
    """
    sizes = np.array(sizes_m, dtype=float)
    cum = np.array(passing, dtype=float)
    if sizes.ndim != 1 or sizes.shape != cum.shape:
        raise ValueError(
            f"{where}: size_m and passing must be 1-D of equal length, got {sizes.shape}, {cum.shape}"
        )
    if sizes.size < MIN_ROWS:
        raise ValueError(f"{where}: {sizes.size} data rows, need at least {MIN_ROWS}")
    sz, cp = sizes.tolist(), cum.tolist()  # Python floats: plain reprs in messages
    for name, values in (("size_m", sz), ("passing", cp)):
        for i, v in enumerate(values):
            if not math.isfinite(v):
                raise ValueError(f"{where}: {_row(i, lines)}: {name} = {v!r} is not a finite number")
    for i in range(len(sz)):
        _check_row({"size_m": sz[i], "passing": cp[i]}, where, _row(i, lines))
    first: dict[float, int] = {}
    for i, v in enumerate(sz):
        if v in first:
            raise ValueError(
                f"{where}: {_row(i, lines)}: duplicate size_m = {v!r} (also {_row(first[v], lines)})"
            )
        first[v] = i
    sign = -1.0 if sz[1] < sz[0] else 1.0
    for i in range(2, len(sz)):
        if sign * (sz[i] - sz[i - 1]) <= 0.0:
            raise ValueError(
                f"{where}: {_row(i, lines)}: size_m = {sz[i]!r} breaks the {_order(sign)} order "
                f"of the sizes (previous row {sz[i - 1]!r}); sizes must be strictly monotone"
            )
    for i in range(1, len(sz)):
        if sign * (cp[i] - cp[i - 1]) < 0.0:
            fine, coarse = (i, i - 1) if sign < 0 else (i - 1, i)
            raise ValueError(
                f"{where}: {_row(i, lines)}: passing = {cp[i]!r}: passing {cp[fine]!r} at size_m = "
                f"{sz[fine]!r} exceeds passing {cp[coarse]!r} at the larger size_m = {sz[coarse]!r}; "
                "cumulative passing must not increase as the size decreases"
            )
    if sign > 0:
        sizes, cum = sizes[::-1].copy(), cum[::-1].copy()
    sizes.setflags(write=False)
    cum.setflags(write=False)
    return sizes, cum


def _order(sign: float) -> str:
    return "decreasing" if sign < 0 else "increasing"


@cache
def _row_validator() -> Any:
    schema = load_measured_schema()
    return jsonschema.validators.validator_for(schema)(schema)


def _check_row(row: dict[str, Any], where: str, label: str) -> None:
    error = jsonschema.exceptions.best_match(_row_validator().iter_errors(row))
    if error is not None:
        column = ".".join(str(p) for p in error.absolute_path) or "<row>"
        value = row.get(column, row)
        raise ValueError(f"{where}: {label}: {column} = {value!r}: {error.message}")


def _split(line: str) -> list[str]:
    return [cell.strip() for cell in next(csv.reader([line]))]


def read_measured_psd(path: str | Path) -> MeasuredPSD:
    """Read and check a measured-PSD CSV (module doc); sizes returned decreasing."""
    path = Path(path)
    text = read_utf8(path, "measured PSD")
    if not text.strip():
        raise ValueError(f"{path}: the file is empty; expected a header 'size_m,passing' and rows")
    comments: list[str] = []
    header: list[str] | None = None
    values: dict[str, list[float]] = {}
    lines: list[int] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            if header is not None:
                raise ValueError(
                    f"{path}: line {number}: comment {line!r} after the header; comments go first"
                )
            comments.append(line.lstrip()[1:].strip())
            continue
        fields = _split(line)
        if header is None:
            header = _check_header(fields, path, number)
            values = {name: [] for name in header}
            continue
        if len(fields) != len(header):
            raise ValueError(
                f"{path}: row {len(lines) + 1} (line {number}): {len(fields)} values {fields}, "
                f"header has {len(header)} columns {header}"
            )
        for name, cell in zip(header, fields, strict=True):
            try:
                values[name].append(float(cell))
            except ValueError:
                raise ValueError(
                    f"{path}: row {len(lines) + 1} (line {number}): {name} = {cell!r} is not a number"
                ) from None
        lines.append(number)
    if header is None:
        raise ValueError(f"{path}: only comment lines; expected a header 'size_m,passing' and rows")
    sizes, passing = check_table(values["size_m"], values["passing"], str(path), lines)
    return MeasuredPSD(sizes, passing, path, tuple(comments))


def _check_header(fields: list[str], path: Path, number: int) -> list[str]:
    schema = load_measured_schema()
    allowed, required = list(schema["properties"]), list(schema["required"])
    missing = [c for c in required if c not in fields]
    unknown = [c for c in fields if c not in allowed]
    repeated = sorted({c for c in fields if fields.count(c) > 1})
    for problem, names in (
        ("missing column(s)", missing),
        ("unknown column(s)", unknown),
        ("repeated column(s)", repeated),
    ):
        if names:
            raise ValueError(
                f"{path}: line {number}: header {fields}: {problem} {names}; expected {required}"
            )
    return fields


def write_measured_psd(
    path: str | Path, sizes_m: ArrayLike, passing: ArrayLike, comments: Sequence[str] = ()
) -> None:
    """Write a measured-PSD CSV atomically (sizes decreasing, shortest round-trip floats).

    The table rules are checked first; each comment must be one line and is written as ``# text``.
    """
    for c in comments:
        if "\n" in c or "\r" in c:
            raise ValueError(f"{path}: comment {c!r} spans several lines; give one string per line")
    table = MeasuredPSD(np.asarray(sizes_m, dtype=float), np.asarray(passing, dtype=float), Path(path))
    out = [f"# {c}".rstrip() for c in comments] + ["size_m,passing"]
    out += [f"{float(s)!r},{float(p)!r}" for s, p in zip(table.sizes_m, table.passing, strict=True)]
    atomic_write_text(path, "\n".join(out) + "\n")


__all__ = [
    "MEASURED_SCHEMA_PATH",
    "MIN_ROWS",
    "SYNTHETIC_MARK",
    "MeasuredPSD",
    "check_table",
    "is_synthetic",
    "load_measured_schema",
    "read_measured_psd",
    "write_measured_psd",
]
