"""The cave fill and top-up layers made in Python: no overlap (periodic images included), exact
counts and size split, fixed IDs that never collide, the same packing for the same seed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cavefrag.cave.deck import (
    box_top_m,
    draw_layer_count,
    fill_count,
    fill_slab,
    layer_check_bottom_m,
    layer_first_id,
    layer_size,
    layer_slab,
    settle_layer_count,
)
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.packing import (
    DRAW_STREAM,
    FILL_STREAM,
    SETTLE_STREAM,
    Packing,
    Slab,
    minimum_gap_m,
    random_packing,
    write_data_file,
)
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import load_config

REPO = Path(__file__).resolve().parents[2]
R_SMALL, R_LARGE = 1.275, 1.725


def slab(periodic: bool = True, z1: float = 40.0) -> Slab:
    return Slab(15.0, 18.0, periodic, R_SMALL, R_LARGE, 10.0, z1)


def brute_force_gap(packing: Packing, box: Slab) -> float:
    """Smallest gap over all pairs and all 9 lateral images (an independent O(N²) check)."""
    x = packing.positions_m
    shifts = [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)] if box.periodic else [(0, 0)]
    best = math.inf
    for sx, sy in shifts:
        moved = x + np.array([sx * box.length_x_m, sy * box.length_y_m, 0.0])
        d = np.linalg.norm(x[:, None, :] - moved[None, :, :], axis=-1)
        gap = d - packing.radii_m[:, None] - packing.radii_m[None, :]
        if (sx, sy) == (0, 0):
            np.fill_diagonal(gap, math.inf)
        best = min(best, gap.min())
    return best


@pytest.mark.parametrize("periodic", [True, False])
def test_random_packing_has_no_overlap_the_exact_count_and_half_of_each_size(periodic):
    box = slab(periodic)
    count = box.capacity()
    packing = random_packing(box, count, 7, 2700.0, 20231, FILL_STREAM, 0)
    assert len(packing) == count
    assert brute_force_gap(packing, box) > 0.0
    assert minimum_gap_m(packing, box) == pytest.approx(brute_force_gap(packing, box), abs=1e-12)
    assert np.sum(packing.radii_m == R_SMALL) == count // 2
    assert np.sum(packing.radii_m == R_LARGE) == count - count // 2
    np.testing.assert_array_equal(packing.ids, np.arange(7, 7 + count))
    assert np.all(np.diff(packing.positions_m[:, 2]) >= 0.0)  # IDs upward
    lo = 0.0 if periodic else R_LARGE
    assert packing.positions_m[:, 0].min() >= lo and packing.positions_m[:, 0].max() <= 15.0 - lo
    assert packing.positions_m[:, 2].min() >= 10.0 and packing.positions_m[:, 2].max() <= 40.0


def test_periodic_images_count_as_neighbours():
    box = slab(True)
    across = Packing(np.array([1, 2]), np.array([R_LARGE, R_LARGE]), 2700.0,
                     np.array([[0.5, 9.0, 20.0], [14.5, 9.0, 20.0]]))  # fmt: skip
    assert minimum_gap_m(across, box) == pytest.approx(1.0 - 2 * R_LARGE)
    assert minimum_gap_m(across, slab(False)) == math.inf  # 14 m apart without the image


def test_the_same_seed_gives_the_same_packing_and_streams_differ():
    box = slab()
    one = random_packing(box, 100, 1, 2700.0, 5, SETTLE_STREAM, 3)
    again = random_packing(box, 100, 1, 2700.0, 5, SETTLE_STREAM, 3)
    np.testing.assert_array_equal(one.positions_m, again.positions_m)
    other = random_packing(box, 100, 1, 2700.0, 5, DRAW_STREAM, 3)
    assert not np.allclose(one.positions_m, other.positions_m)


@pytest.mark.slow
def test_a_count_the_slab_cannot_take_is_refused():
    box = slab(z1=12.0)
    with pytest.raises(ValueError, match=r"only \d+ of 200 large elements \(R = 1.73 m\) fit among 0 others"):
        random_packing(box, 400, 1, 2700.0, 5, FILL_STREAM, 0)


def test_data_file_holds_the_packing_in_full_precision_and_refuses_an_overlap(tmp_path):
    box = slab()
    packing = random_packing(box, 30, 11, 2650.0, 5, FILL_STREAM, 0)
    path = write_data_file(tmp_path / "fill.data", packing, box)
    lines = path.read_text().splitlines()
    assert lines[2] == "30 atoms" and lines[3] == "1 atom types" and lines[5] == "Atoms"
    rows = np.array([line.split() for line in lines[7:]], dtype=float)
    np.testing.assert_array_equal(rows[:, 0], packing.ids)
    np.testing.assert_array_equal(rows[:, 2], 2.0 * packing.radii_m)
    np.testing.assert_array_equal(rows[:, 3], 2650.0)
    np.testing.assert_array_equal(rows[:, 4:], packing.positions_m)  # repr: exact round trip
    clash = Packing(np.array([1, 2]), np.array([1.0, 1.0]), 2650.0, np.array([[5.0, 5, 20], [6.0, 5, 20]]))
    with pytest.raises(ValueError, match="overlaps"):
        write_data_file(tmp_path / "bad.data", clash, box)
    assert not (tmp_path / "bad.data").exists()


@pytest.fixture(scope="module")
def default_setup() -> CaveSetup:
    cfg = load_config(REPO / "config" / "config.yaml")
    return CaveSetup.from_config(settle_params(cfg), draw_params(cfg))


def test_layer_ids_are_blocks_after_the_fill_that_never_collide(default_setup):
    size, first = layer_size(default_setup), fill_count(default_setup) + 1
    starts = [
        layer_first_id(default_setup, SETTLE_STREAM, k) for k in range(settle_layer_count(default_setup))
    ]
    starts += [layer_first_id(default_setup, DRAW_STREAM, k) for k in range(3)]
    assert starts[0] == first
    assert np.all(np.diff(starts) == size)  # settle layers, then the draw's, back to back


def test_a_layer_read_in_when_the_check_zone_is_empty_cannot_touch_the_column(default_setup):
    layer = layer_slab(default_setup)
    top, r = default_setup.geometry.top_m, default_setup.radius_large_m
    assert layer.z0_m - layer_check_bottom_m(default_setup) >= 2.0 * r - 1e-9  # every pair ≥ r1 + r2 apart
    assert layer.z0_m < top < layer.z1_m  # the surface is kept about the column top
    assert box_top_m(default_setup) >= max(layer.z1_m, fill_slab(default_setup).z1_m) + 2.0 * r


def test_enough_draw_layers_for_the_whole_draw(default_setup):
    drawn_mass = default_setup.drawn_kg
    layer_mass = layer_size(default_setup) * default_setup.element_mass_kg(default_setup.element_radius_m)
    assert draw_layer_count(default_setup) >= 1.5 * drawn_mass / layer_mass
