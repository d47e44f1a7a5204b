"""The histories file: units on every dataset, the file attributes, the element table and the lazy
sample reader (config hash checked), and the histories key naming every element field."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

from cavefrag.cave.history_file import ELEMENT_FIELDS, iter_samples, read_element_table
from cavefrag.cave.keys import HISTORY_FIELDS
from cavefrag.liggghts.history import FORMAT_VERSION, read_history, units_of
from tests.cave.sheared_samples import D_GAMMA, PHI, PRESSURES, accumulate, shuffled_samples


def test_file_units_attrs_and_lazy_samples(tmp_path):
    path = tmp_path / "sub" / "h.h5"
    samples = shuffled_samples()
    table = accumulate(path, samples)
    units = units_of(path)
    assert all(units.values()), [k for k, v in units.items() if not v]
    assert units["elements/gamma"] == "1" and units["elements/stress_gamma_pa"] == "Pa"
    assert units["elements/entry_month"] == "month" and units["elements/mass_kg"] == "kg"
    assert units["samples/000001/x_m"] == "m" and units["samples/000002/mean_stress_pa"] == "Pa"
    _, attrs = read_history(path, expected_hash="abc")
    assert attrs["format_version"] == FORMAT_VERSION and attrs["run"] == "test" and attrs["n_samples"] == 3
    assert attrs["solid_fraction"] == PHI and attrs["n_neighbours"] == 12
    assert attrs["zone_shear_rate_per_month"] == 0.01 and "mean stress" in attrs["stress_measure"]
    assert "tr(J^(-2/3) F^T F) - 3" in attrs["strain_measure"]
    assert not (tmp_path / "sub" / ".h.h5.tmp").exists()
    read = read_element_table(path, expected_hash="abc")
    assert read.keys() == table.keys()
    for key in table:
        np.testing.assert_array_equal(read[key], table[key])
    with pytest.raises(ValueError, match="config hash"):
        read_element_table(path, expected_hash="other")
    gen = iter_samples(path)
    assert inspect.isgenerator(gen)
    month, first = next(gen)
    assert month == 0.0
    np.testing.assert_array_equal(first["id"], samples[0].ids)
    np.testing.assert_array_equal(first["z_m"], samples[0].positions_m[:, 2])
    assert np.all(first["shear_strain_increment"] == 0.0) and not first["matched"].any()
    rest = list(gen)
    assert [m for m, _ in rest] == [1.5, 3.0]
    np.testing.assert_allclose(rest[0][1]["shear_strain_increment"], D_GAMMA, rtol=1e-9)
    assert rest[0][1]["valid"].all() and rest[1][1]["matched"].all()
    np.testing.assert_allclose(rest[1][1]["mean_stress_pa"], PRESSURES[2], rtol=1e-12)


def test_the_histories_key_names_every_element_field():
    """A new or renamed field must change the histories key (cached files lacking it are not reused)."""
    assert " ".join(ELEMENT_FIELDS) == HISTORY_FIELDS
