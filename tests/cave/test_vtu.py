"""Element VTU for ParaView: exact meshio round trip, and refusal of bad input."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from cavefrag.cave.vtu import RADIUS_NAME, write_elements_vtu


@pytest.fixture
def elements() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(7)
    n = 57
    return {
        "positions": rng.uniform([-20.0, -20.0, 0.0], [20.0, 20.0, 60.0], (n, 3)),
        "radius": rng.uniform(0.2, 1.5, n),
        "strain": rng.exponential(0.3, n),
        "velocity_m_per_month": rng.normal(0.0, 1.0, (n, 3)),
        "zone": rng.integers(0, 3, n).astype(np.int8),
    }


def test_round_trip_is_exact(tmp_path, elements):
    data = {
        "strain": elements["strain"],
        "velocity_m_per_month": elements["velocity_m_per_month"],
        "zone": elements["zone"],
    }
    path = write_elements_vtu(
        tmp_path / "sub" / "sector.vtu", elements["positions"], elements["radius"], data
    )
    assert path == tmp_path / "sub" / "sector.vtu" and path.is_file()
    assert [p.name for p in path.parent.iterdir()] == ["sector.vtu"]  # no temporary file left
    back = meshio.read(path)
    np.testing.assert_array_equal(back.points, elements["positions"])
    assert back.points.dtype == np.float64
    assert [block.type for block in back.cells] == ["vertex"]
    np.testing.assert_array_equal(back.cells[0].data.ravel(), np.arange(57))
    assert set(back.point_data) == {*data, RADIUS_NAME}
    for name, values in {**data, RADIUS_NAME: elements["radius"]}.items():
        assert back.point_data[name].dtype == np.float64, name
        np.testing.assert_array_equal(back.point_data[name], np.asarray(values, dtype=np.float64), name)


def test_overwrite_replaces_file(tmp_path, elements):
    path = tmp_path / "sector.vtu"
    write_elements_vtu(path, elements["positions"], elements["radius"], {"strain": elements["strain"]})
    write_elements_vtu(path, elements["positions"][:3], elements["radius"][:3], {})
    back = meshio.read(path)
    assert back.points.shape == (3, 3) and set(back.point_data) == {RADIUS_NAME}


@pytest.mark.parametrize(
    ("positions", "radius", "data", "match"),
    [
        (np.zeros((4, 2)), np.ones(4), {}, "positions_m must have shape"),
        (np.zeros(12), np.ones(4), {}, "positions_m must have shape"),
        (np.zeros((0, 3)), np.ones(0), {}, "positions_m is empty"),
        (np.zeros((4, 3)), np.ones(3), {}, "radius_m must have shape"),
        (np.zeros((4, 3)), np.array([1.0, 1.0, 0.0, 1.0]), {}, "radius_m must be > 0"),
        (np.zeros((4, 3)), np.array([1.0, np.nan, 1.0, 1.0]), {}, "radius_m contains non-finite"),
        (np.zeros((4, 3)), np.ones(4), {"strain": np.ones(5)}, r"point_data\['strain'\] must have shape"),
        (np.zeros((4, 3)), np.ones(4), {"v": np.ones((4, 2))}, r"point_data\['v'\] must have shape"),
        (np.zeros((4, 3)), np.ones(4), {"s": [1.0, np.inf, 0, 0]}, r"point_data\['s'\] contains non-finite"),
        (np.zeros((4, 3)), np.ones(4), {"s": np.array(list("abcd"))}, r"point_data\['s'\] must be real"),
        (np.zeros((4, 3)), np.ones(4), {"shear strain": np.ones(4)}, "plain identifier"),
        (np.zeros((4, 3)), np.ones(4), {"1st": np.ones(4)}, "plain identifier"),
        (np.zeros((4, 3)), np.ones(4), {"strain/x": np.ones(4)}, "plain identifier"),
        (np.zeros((4, 3)), np.ones(4), {RADIUS_NAME: np.ones(4)}, "reserved"),
    ],
)
def test_bad_input_refused(tmp_path, positions, radius, data, match):
    with pytest.raises(ValueError, match=match):
        write_elements_vtu(tmp_path / "bad.vtu", positions, radius, data)
    assert not any(tmp_path.iterdir())


def test_nan_positions_refused(tmp_path, elements):
    positions = elements["positions"].copy()
    positions[10, 2] = np.nan
    with pytest.raises(ValueError, match="positions_m contains non-finite"):
        write_elements_vtu(tmp_path / "bad.vtu", positions, elements["radius"], {})
    assert not (tmp_path / "bad.vtu").exists()
