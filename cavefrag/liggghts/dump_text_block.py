"""The numeric block of a LIGGGHTS text dump frame as a float64 array (pandas C parser), and what
is wrong with a block that does not parse (the first row with a wrong field count, its file line)."""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.liggghts.dump_frame import FrameError
from cavefrag.liggghts.dump_text_header import TextHeader

# LIGGGHTS prints NaN as "nan" or "-nan"; pandas must not treat anything else (e.g. empty fields) as NaN
_NAN_TOKENS = ["nan", "-nan", "NaN", "-NaN"]


def _table_to_array(table: pd.DataFrame, n_columns: int) -> NDArray[np.float64]:
    """The first ``n_columns`` columns of ``table`` as an ``(n_rows, n_columns)`` float64 array.

    Filled column by column (contiguous copies); the result is Fortran-ordered, so columns are contiguous.
    """
    out = np.empty((n_columns, len(table)))
    for i in range(n_columns):
        out[i] = table[i].to_numpy(dtype=np.float64)
    return out.T


def _parse_single_spaced(block: bytes, n_columns: int) -> NDArray[np.float64]:
    """Fast path: rows of values separated by single spaces, optionally ending in a space (as LIGGGHTS).

    Only the optional trailing field may be empty; an empty field elsewhere (short row, double space,
    leading space), a row with an extra value or a non-numeric field raises ValueError.
    """
    na_values = {i: _NAN_TOKENS for i in range(n_columns)} | {n_columns: [""]}
    table = pd.read_csv(
        io.BytesIO(block),
        sep=" ",
        header=None,
        names=list(range(n_columns + 1)),
        dtype=np.float64,
        engine="c",
        keep_default_na=False,
        na_values=na_values,
    )
    if not table[n_columns].isna().all():
        raise ValueError(f"a row has more than {n_columns} fields")
    return _table_to_array(table, n_columns)


def _parse_whitespace(block: bytes, n_columns: int) -> NDArray[np.float64]:
    """General path: rows of ``n_columns`` values separated by any whitespace (e.g. padded formats)."""
    table = pd.read_csv(
        io.BytesIO(block),
        sep=r"\s+",
        header=None,
        names=list(range(n_columns)),
        dtype=np.float64,
        engine="c",
        keep_default_na=False,
        na_values=_NAN_TOKENS,
    )
    return _table_to_array(table, n_columns)


def parse_numbers(block: bytes, n_columns: int) -> NDArray[np.float64]:
    """Parse rows of ``n_columns`` numbers with the pandas C parser (single-space fast path first).

    Raises ValueError on a row with too many or too few fields and on non-numeric fields; blank lines
    are skipped (the caller compares the row count with the header).
    """
    if not block or block.isspace():
        return np.empty((0, n_columns))
    try:
        return _parse_single_spaced(block, n_columns)
    except ValueError:  # includes pandas' ParserError
        return _parse_whitespace(block, n_columns)


def _fields_per_line(block: bytes) -> NDArray[np.int64]:
    """Number of whitespace-separated fields on each newline-terminated line of ``block`` (vectorised)."""
    chars = np.frombuffer(block, dtype=np.uint8)
    space = np.isin(chars, np.frombuffer(b" \t\r\n\v\f", dtype=np.uint8))
    newline = chars == ord("\n")
    field_start = ~space & np.concatenate(([True], space[:-1]))
    line_of_char = np.cumsum(newline) - newline
    return np.bincount(line_of_char[field_start], minlength=int(newline.sum()))


def _row_problem(block: bytes, n_columns: int, first_line: int) -> str:
    """Describe the first row of ``block`` whose field count is not ``n_columns`` ('' if none).

    ``first_line`` is the (1-based) line number of the block's first row in the file.
    """
    counts = _fields_per_line(block)
    bad = np.flatnonzero(counts != n_columns)
    if bad.size == 0:
        return ""
    row = int(bad[0])
    return f"row {row} (line {first_line + row} of the file) has {counts[row]} fields, expected {n_columns}"


def parse_frame(buf: bytes, header: TextHeader, lines_before: int = 0) -> NDArray[np.float64]:
    """Parse one frame's numeric block, as a FrameError on any problem.

    ``lines_before``: lines of the file before ``buf`` (for the line numbers in error messages)."""
    block = buf[header.start : header.stop]
    try:
        data = parse_numbers(block, len(header.columns))
    except ValueError as exc:
        first_line = lines_before + buf.count(b"\n", 0, header.start) + 1
        problem = _row_problem(block, len(header.columns), first_line)
        raise FrameError(
            problem or f"bad data rows from line {first_line} of the file: {str(exc).strip()}"
        ) from None
    if data.shape[0] != header.n_rows:
        raise FrameError(f"header says {header.n_rows} rows, parsed {data.shape[0]}")
    return data
