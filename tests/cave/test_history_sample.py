"""The input frame of the element histories and its checks: each bad field is refused naming the sample
and the field; a good sample comes back as int64 IDs and float arrays."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cavefrag.cave.history_sample import Sample, checked_sample


def good(n: int = 4) -> Sample:
    ids = np.array([5, 2, 9, 7][:n], dtype=np.int32)
    positions = np.arange(3 * n, dtype=float).reshape(n, 3)
    return Sample(1.0, ids, positions, np.full(n, 0.5), np.full(n, 2.0), np.zeros((n, 6)))


def test_a_good_sample_comes_back_typed() -> None:
    sample = good()
    data = checked_sample(sample, "sample 0")
    assert data["ids"].dtype == np.int64 and data["ids"].tolist() == [5, 2, 9, 7]
    assert data.keys() == {"ids", "positions_m", "radius_m", "mass_kg", "stress_volume_pa_m3"}
    for name in ("positions_m", "radius_m", "mass_kg", "stress_volume_pa_m3"):
        assert data[name].dtype == np.float64
        np.testing.assert_array_equal(data[name], getattr(sample, name))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"ids": np.ones(4)}, "ids must be a 1-D integer array, got float64 of shape (4,)"),
        ({"ids": np.eye(2, dtype=np.int64)}, "ids must be a 1-D integer array, got int64 of shape (2, 2)"),
        ({"ids": np.array([3, 8, 3, 8])}, "duplicate ids [3, 8]"),
        ({"positions_m": np.zeros((4, 2))}, "positions_m must have shape (4, 3), got (4, 2)"),
        ({"stress_volume_pa_m3": np.zeros((3, 6))}, "stress_volume_pa_m3 must have shape (4, 6), got (3, 6)"),
        ({"mass_kg": np.array([1.0, np.inf, 1.0, 1.0])}, "mass_kg has non-finite values"),
        ({"radius_m": np.array([0.5, 0.0, 0.5, 0.5])}, "radius_m must be > 0, got min 0.0"),
        ({"mass_kg": np.array([1.0, 1.0, -2.0, 1.0])}, "mass_kg must be > 0, got min -2.0"),
    ],
)
def test_a_bad_field_is_refused_naming_the_sample(changes: dict, message: str) -> None:
    with pytest.raises(ValueError) as info:
        checked_sample(dataclasses.replace(good(), **changes), "sample 3 (month 1)")
    assert str(info.value) == f"sample 3 (month 1): {message}"
