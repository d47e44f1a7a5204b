"""The per-element work table of a draw: written and read back to the last bit, its faults named."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.cave.history_file import WORK_FIELDS
from cavefrag.cave.work_table import WORK_COLUMNS, WORK_TABLE, read_work_table, write_work_table


def test_written_table_reads_back_exactly(tmp_path):
    rng = np.random.default_rng(0)
    table = pd.DataFrame({"id": np.array([4, 9, 17], dtype=np.int64),
                          **{name: rng.uniform(0.0, 1e6, 3) for name in WORK_FIELDS}})  # fmt: skip
    path = tmp_path / "draw" / WORK_TABLE
    write_work_table(path, table)
    read = read_work_table(path)
    assert tuple(read.columns) == WORK_COLUMNS and read["id"].dtype == np.int64
    pd.testing.assert_frame_equal(read, table, check_exact=True)


def test_a_missing_table_or_column_is_named(tmp_path):
    with pytest.raises(ValueError, match="is missing: the draw writes it"):
        read_work_table(tmp_path / WORK_TABLE)
    path = tmp_path / "work.csv"
    pd.DataFrame({"id": [1], "slip_work_j": [2.0]}).to_csv(path, index=False)
    with pytest.raises(ValueError, match=r"missing columns \['damping_work_j', 'rolling_work_j'\]"):
        read_work_table(path)
