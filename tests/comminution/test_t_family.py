"""The t-family table: t_n against t10, and what it refuses (cavefrag.comminution.t_family)."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution.t_family import TFamily
from tests.conftest import example_t_family


def test_t_family_passes_through_table_and_origin(t_family):
    knots = t_family.knots_pct(np.array([0.0, 10.0, 20.0, 50.0]))
    assert np.all(knots[0, 1:] == 0.0)
    assert np.allclose(knots[1], [100.0, 35.0, 21.0, 10.0, 4.8, 2.7, 2.0])
    assert np.allclose(knots[3], [100.0, 94.0, 77.0, 50.0, 26.0, 15.2, 11.0])
    fine = t_family.knots_pct(np.linspace(0.0, 100.0, 401))
    assert np.all(np.diff(fine, axis=0) >= -1e-12)  # monotone in t10
    assert np.all(np.diff(fine, axis=1) <= 1e-12)  # monotone across sizes


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({2: [35.0, 30.0, 76.0, 87.0, 94.0]}, "t2 is not monotone"),
        ({25: [12.0, 9.8, 15.0, 20.5, 26.0]}, "t25 is not monotone"),
        ({4: [5.0, 38.0, 53.0, 66.0, 77.0]}, "not monotone across sizes"),
        ({75: [2.0, 4.0, 6.2, 8.6, 120.0]}, r"must lie in \[0, 100\]"),
    ],
)
def test_t_family_rejects_non_monotone_tables(changes, message):
    table = example_t_family()
    columns = {n: table.tn_pct[n] for n in table.tn_pct} | {n: np.array(v) for n, v in changes.items()}
    with pytest.raises(ValueError, match=message):
        TFamily(table.t10_pct, columns)


def test_t_family_rejects_unsorted_t10():
    table = example_t_family()
    with pytest.raises(ValueError, match="t10 must be strictly increasing"):
        TFamily(table.t10_pct[::-1], dict(table.tn_pct))
