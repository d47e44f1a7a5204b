"""Measured drawpoint PSDs: the sieving CSV used to back-analyse ξ (paper §4.1).

Format (``workflow/schemas/measured_psd.schema.yaml`` describes one row and lists the table rules):
optional leading ``#`` comment lines, a header naming one size column — ``size_m`` (sieve aperture,
m) or ``size_mm`` (mm) — and one passing column — ``passing`` (cumulative mass fraction finer, 0–1)
or ``passing_pct`` (%) —, then at least 3 rows. The column names declare the units (the schema's
``x-file-columns``); the values are converted to SI (m, fraction) on reading, and a size above 20 m or
a passing above 1 is refused with the hint of the other unit. Sizes strictly monotone either way
(normalised here to decreasing, like :class:`cavefrag.comminution.psd.SizeGrid`); passing
non-increasing as the size decreases. A comment starting with ``SYNTHETIC`` marks data made by a
program (:func:`cavefrag.hybrid.backanalysis.synthetic_measured`), never to be reported as measured.
Every error is a ``ValueError`` naming the file, the row (and line), the column and the value as
written.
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

from cavefrag.core.files import atomic_write_text
from cavefrag.core.resources import REPO_ROOT, repository_file
from cavefrag.core.textfiles import read_utf8

MEASURED_SCHEMA_PATH = REPO_ROOT / "workflow" / "schemas" / "measured_psd.schema.yaml"
MIN_ROWS = 3
SYNTHETIC_MARK = "SYNTHETIC"


@cache
def load_measured_schema() -> dict[str, Any]:
    """The JSON Schema of one measured-PSD row, as a dict."""
    return yaml.safe_load(repository_file(MEASURED_SCHEMA_PATH).read_text(encoding="utf-8"))


@dataclass(frozen=True)
class FileColumn:
    """A column name a measured file may use: the SI quantity it gives and its unit (SI = value /
    ``per_si``)."""

    name: str
    quantity: str
    per_si: float
    unit: str


@cache
def file_columns() -> dict[str, FileColumn]:
    """The column names a file may use (the schema's ``x-file-columns``), by name."""
    return {
        name: FileColumn(name, spec["quantity"], float(spec["per_si"]), spec["unit"])
        for name, spec in load_measured_schema()["x-file-columns"].items()
    }


def si_columns() -> tuple[FileColumn, FileColumn]:
    """The SI size and passing columns (what :func:`write_measured_psd` writes; the table checks'
    default)."""
    known = file_columns()
    return known["size_m"], known["passing"]


UNIT_HINTS = {"size_m": "sizes in millimetres? name the column size_mm",
              "passing": "passing in percent? name the column passing_pct"}  # fmt: skip
"""What to say when an SI column's value is beyond its range (a file in other units)."""
SI_TEXT = {"size_m": "m", "passing": "as a fraction"}
"""How a converted value is shown beside the value as written."""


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
    sizes_m: ArrayLike,
    passing: ArrayLike,
    where: str,
    lines: Sequence[int] | None = None,
    columns: tuple[FileColumn, FileColumn] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The table rules on SI values (m, fraction); return read-only ``(sizes, passing)`` with sizes
    decreasing.

    ``lines[i]`` is the file line of row ``i`` (for messages); rows are numbered from 1. ``columns``
    are the file's size and passing columns: messages name them, with the values as written.
    """
    sizes = np.array(sizes_m, dtype=float)
    cum = np.array(passing, dtype=float)
    columns = columns or si_columns()
    size_col, pass_col = columns
    if sizes.ndim != 1 or sizes.shape != cum.shape:
        raise ValueError(
            f"{where}: {size_col.name} and {pass_col.name} must be 1-D of equal length, got "
            f"{sizes.shape}, {cum.shape}"
        )
    if sizes.size < MIN_ROWS:
        raise ValueError(f"{where}: {sizes.size} data rows, need at least {MIN_ROWS}")
    sz, cp = sizes.tolist(), cum.tolist()  # Python floats: plain reprs in messages
    for column, values in ((size_col, sz), (pass_col, cp)):
        for i, v in enumerate(values):
            if not math.isfinite(v):
                raise ValueError(f"{where}: {_row(i, lines)}: {column.name} = {v!r} is not a finite number")
    for i in range(len(sz)):
        _check_row({"size_m": sz[i], "passing": cp[i]}, where, _row(i, lines), columns)

    def size(i: int) -> str:
        return f"{size_col.name} = {_as_written(sz[i], size_col)!r}"

    first: dict[float, int] = {}
    for i, v in enumerate(sz):
        if v in first:
            raise ValueError(f"{where}: {_row(i, lines)}: duplicate {size(i)} (also {_row(first[v], lines)})")
        first[v] = i
    sign = -1.0 if sz[1] < sz[0] else 1.0
    for i in range(2, len(sz)):
        if sign * (sz[i] - sz[i - 1]) <= 0.0:
            raise ValueError(
                f"{where}: {_row(i, lines)}: {size(i)} breaks the {_order(sign)} order of the sizes "
                f"(previous row {_as_written(sz[i - 1], size_col)!r}); sizes must be strictly monotone"
            )
    for i in range(1, len(sz)):
        if sign * (cp[i] - cp[i - 1]) < 0.0:
            fine, coarse = (i, i - 1) if sign < 0 else (i - 1, i)
            pc = pass_col.name
            raise ValueError(
                f"{where}: {_row(i, lines)}: {pc} = {_as_written(cp[i], pass_col)!r}: {pc} "
                f"{_as_written(cp[fine], pass_col)!r} at {size(fine)} exceeds {pc} "
                f"{_as_written(cp[coarse], pass_col)!r} at the larger {size(coarse)}; "
                "cumulative passing must not increase as the size decreases"
            )
    if sign > 0:
        sizes, cum = sizes[::-1].copy(), cum[::-1].copy()
    sizes.setflags(write=False)
    cum.setflags(write=False)
    return sizes, cum


def _as_written(si_value: float, column: FileColumn) -> float:
    """An SI value in the file's unit (for messages; the round trip of ``value / per_si``)."""
    return si_value * column.per_si


def _order(sign: float) -> str:
    return "decreasing" if sign < 0 else "increasing"


@cache
def _row_validator() -> Any:
    schema = load_measured_schema()
    return jsonschema.validators.validator_for(schema)(schema)


def _check_row(row: dict[str, Any], where: str, label: str, columns: tuple[FileColumn, FileColumn]) -> None:
    error = jsonschema.exceptions.best_match(_row_validator().iter_errors(row))
    if error is not None:
        quantity = ".".join(str(p) for p in error.absolute_path) or "<row>"
        column = next((c for c in columns if c.quantity == quantity), None)
        if column is None:
            raise ValueError(f"{where}: {label}: {quantity} = {row!r}: {error.message}")
        value = row[quantity]
        written = f"{column.name} = {_as_written(value, column)!r}"
        if column.per_si != 1.0:
            written += f" ({value!r} {SI_TEXT[quantity]})"
        hint = f" ({UNIT_HINTS[quantity]})" if column.per_si == 1.0 and error.validator == "maximum" else ""
        raise ValueError(f"{where}: {label}: {written}: {error.message}{hint}")


def _split(line: str) -> list[str]:
    return [cell.strip() for cell in next(csv.reader([line]))]


def read_measured_psd(path: str | Path) -> MeasuredPSD:
    """Read and check a measured-PSD CSV (module doc); sizes returned decreasing."""
    path = Path(path)
    text = read_utf8(path, "measured PSD")
    if not text.strip():
        raise ValueError(f"{path}: the file is empty; expected a header {_EXPECTED} and rows")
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
        raise ValueError(f"{path}: only comment lines; expected a header {_EXPECTED} and rows")
    known = file_columns()
    size_col, pass_col = (
        next(known[c] for c in header if known[c].quantity == q) for q in ("size_m", "passing")
    )
    sizes, passing = (np.asarray(values[c.name], dtype=float) / c.per_si for c in (size_col, pass_col))
    sizes, passing = check_table(sizes, passing, str(path), lines, (size_col, pass_col))
    return MeasuredPSD(sizes, passing, path, tuple(comments))


_EXPECTED = "naming a size column (size_m or size_mm) and a passing column (passing or passing_pct)"


def _check_header(fields: list[str], path: Path, number: int) -> list[str]:
    known = file_columns()
    by_quantity = {
        q: [c for c in fields if c in known and known[c].quantity == q] for q in ("size_m", "passing")
    }
    missing = [q for q, named in by_quantity.items() if not named]
    unknown = [c for c in fields if c not in known]
    repeated = sorted({c for c in fields if fields.count(c) > 1})
    mixed = [f"{' and '.join(named)}" for named in by_quantity.values() if len(set(named)) > 1]
    for problem, names in (
        ("missing column(s)", missing),
        ("unknown column(s)", unknown),
        ("repeated column(s)", repeated),
        ("one quantity in two units", mixed),
    ):
        if names:
            raise ValueError(
                f"{path}: line {number}: header {fields}: {problem} {names}; expected a header {_EXPECTED}"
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
    "FileColumn",
    "MeasuredPSD",
    "check_table",
    "file_columns",
    "is_synthetic",
    "load_measured_schema",
    "read_measured_psd",
    "write_measured_psd",
]
