"""Zone classification: each branch and the threshold boundaries."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.cave.zones import PLUG, SHEARING, STAGNANT, ZONES, ZoneThresholds, classify_zones

T = ZoneThresholds(shear_rate_per_month=0.02, speed_m_per_month=0.5)


def test_codes_index_zones():
    assert ZONES[PLUG] == "plug" and ZONES[SHEARING] == "shearing" and ZONES[STAGNANT] == "stagnant"


def test_each_branch_and_boundaries():
    rate = np.array([0.03, 0.02, 0.03, 0.0199, 0.0199, 0.0, 0.0199, 0.0])
    speed = np.array([0.0, 0.0, 2.0, 0.5, 0.4999, 0.5, 0.0, 0.0])
    expected = ["shearing", "shearing", "shearing", "plug", "stagnant", "plug", "stagnant", "stagnant"]
    codes = classify_zones(rate, speed, T)
    assert codes.dtype == np.int8
    assert [ZONES[c] for c in codes] == expected


def test_broadcasting_and_shape():
    codes = classify_zones(np.array([[0.0], [1.0]]), np.array([0.0, 1.0]), T)
    np.testing.assert_array_equal(codes, [[STAGNANT, PLUG], [SHEARING, SHEARING]])


def test_from_config():
    t = ZoneThresholds.from_config({"shear_rate_per_month": 0.02, "speed_m_per_month": 0.5})
    assert t == T and isinstance(t.speed_m_per_month, float)
    assert T.as_attrs() == {"zone_shear_rate_per_month": 0.02, "zone_speed_m_per_month": 0.5}
    with pytest.raises(ValueError, match="missing keys \\['speed_m_per_month'\\]"):
        ZoneThresholds.from_config({"shear_rate_per_month": 0.02})
    with pytest.raises(ValueError, match="unknown keys \\['speed'\\]"):
        ZoneThresholds.from_config({"shear_rate_per_month": 0.02, "speed_m_per_month": 0.5, "speed": 1})


def test_bad_values():
    with pytest.raises(ValueError, match="speed_m_per_month"):
        ZoneThresholds(0.02, 0.0)
    with pytest.raises(ValueError, match="shear_rate_per_month"):
        ZoneThresholds(float("nan"), 0.5)
    with pytest.raises(ValueError, match=r"shear_rate_per_month must be finite and ≥ 0, got -1\.0"):
        classify_zones([-1.0], [0.0], T)
    with pytest.raises(ValueError, match="speed_m_per_month"):
        classify_zones([0.0], [np.inf], T)
