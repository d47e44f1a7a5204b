"""The overlap maxima of the draw (cavefrag.cave.overlaps) against a brute-force loop."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.cave.overlaps import OverlapMaximum, pair_overlap_ratio, wall_overlap_ratio


def test_pair_ratio_divides_by_the_smaller_radius_and_ignores_gaps() -> None:
    rng = np.random.default_rng(3)
    delta = rng.uniform(-0.2, 0.3, 50)
    ri, rj = rng.uniform(0.8, 1.8, 50), rng.uniform(0.8, 1.8, 50)
    brute = max(max(d, 0.0) / min(a, b) for d, a, b in zip(delta, ri, rj, strict=True))
    assert pair_overlap_ratio(delta, ri, rj) == pytest.approx(brute, rel=1e-15)
    assert pair_overlap_ratio(np.array([-0.1]), np.array([1.0]), np.array([1.0])) == 0.0
    assert pair_overlap_ratio(np.zeros(0), np.zeros(0), np.zeros(0)) == 0.0


def test_wall_ratio_and_the_running_maximum_keep_the_step_of_the_deepest_wall_contact() -> None:
    assert wall_overlap_ratio(np.array([0.1, 0.6]), np.array([1.0, 1.2])) == pytest.approx(0.5)
    assert wall_overlap_ratio(np.zeros(0), np.zeros(0)) == 0.0
    worst = OverlapMaximum()
    worst.add(100, 0.2, 0.1)
    worst.add(200, 0.1, 0.3)
    worst.add(300, 0.4, 0.2)
    assert worst.summary() == {
        "max_pair_overlap_ratio": 0.4,
        "max_wall_overlap_ratio": 0.3,
        "max_wall_overlap_step": 200,
    }
