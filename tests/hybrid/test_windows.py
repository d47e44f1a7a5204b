"""Reporting windows, element loadings from histories, window blends and the source of ξ."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from cavefrag.comminution import psd
from cavefrag.comminution.compression import HardinParameters
from cavefrag.hybrid.products import CaveMaterial, cave_products, mass_weighted_mean
from cavefrag.hybrid.windows import (
    element_loading,
    reporting_windows,
    shear_efficiency,
    window_index,
    window_products,
)


def test_windows_run_between_report_months_with_file_name_labels():
    windows = reporting_windows([6, 12, 24])
    assert [w.label for w in windows] == ["00-06mo", "06-12mo", "12-24mo"]
    assert [w.label for w in reporting_windows([1.5, 3])] == ["00-01p5mo", "01p5-03mo"]
    np.testing.assert_array_equal(window_index([0.0, 5.99, 6.0, 23.9, 24.0], windows), [0, 0, 1, 2, -1])


@pytest.mark.parametrize("months", [[6, 6], [12, 6], [0, 6], [-1, 6]])
def test_report_months_must_increase_from_zero(months):
    with pytest.raises(ValueError, match="must be positive and increasing"):
        reporting_windows(months)


def test_element_loading_takes_the_measured_slip_work_per_bulk_volume():
    """σΓ = slip work / ((4/3)πR³(1 + e)), so ξσΓ/ρ_bulk = ξ × slip work per kg (ρ_bulk = ρ/(1 + e));
    an element with slip but Γ = 0 keeps its work (Γ taken as 1)."""
    radius, e, rho = np.array([1.5, 1.0, 1.2]), 0.5, 2700.0
    mass = rho * 4.0 / 3.0 * np.pi * radius**3
    drawn = pd.DataFrame(
        {
            "gamma": [2.0, 0.0, 3.0],
            "slip_work_j": [3.0e7, 1.0e6, 0.0],
            "stress_gamma_pa": [9.9e9, 9.9e9, 9.9e9],  # the continuum estimate is not used
            "radius_m": radius,
            "fall_height_m": [10.0, 0.0, 5.0],
            "max_interval_mean_stress_pa": [4.0e6, 1.0e6, 2.0e6],
        }
    )
    loading = element_loading(drawn, e)
    per_kg = loading.normal_stress_pa * loading.shear_strain / (rho / (1.0 + e))
    np.testing.assert_allclose(per_kg, drawn["slip_work_j"] / mass, rtol=1e-12)
    np.testing.assert_array_equal(loading.shear_strain, [2.0, 1.0, 3.0])
    np.testing.assert_array_equal(loading.void_ratio, [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(loading.octahedral_stress_pa, [4.0e6, 1.0e6, 2.0e6])


@pytest.fixture
def material(ore) -> CaveMaterial:
    hardin = HardinParameters(strength_pa=3.0e7, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
    return CaveMaterial(
        ore, hardin, shear_efficiency_xi=0.05, bulk_density_kg_m3=1755.0, fractal_dimension=2.8
    )


def test_window_blend_equals_the_direct_mass_weighted_mean(grid, primary, material):
    rng = np.random.default_rng(3)
    n = 5000  # more than one chunk
    drawn = pd.DataFrame(
        {
            "gamma": rng.uniform(0.0, 10.0, n),
            "slip_work_j": rng.uniform(0.0, 2e8, n),
            "radius_m": rng.uniform(1.2, 1.8, n),
            "fall_height_m": rng.uniform(0.0, 30.0, n),
            "max_interval_mean_stress_pa": rng.uniform(0.0, 8e6, n),
        }
    )
    masses = rng.uniform(2e4, 6e4, n)
    groups = rng.integers(0, 3, n)
    loading = element_loading(drawn, 0.54)
    blended = window_products(grid, primary, loading, material, masses, groups, 3)
    direct = cave_products(grid, primary, loading, material)
    for g in range(3):
        mine = groups == g
        np.testing.assert_allclose(
            blended["drawpoint"][g], mass_weighted_mean(direct["drawpoint"][mine], masses[mine]), atol=1e-14
        )
        assert blended["mass_kg"][g] == pytest.approx(masses[mine].sum(), rel=1e-14)
        assert abs(blended["drawpoint"][g].sum() - 1.0) < 1e-12
    assert psd.size_at_passing(grid, blended["drawpoint"][0], 0.5) < psd.size_at_passing(grid, primary, 0.5)


def test_shear_efficiency_from_config_or_from_the_shear_cell():
    assert shear_efficiency({"shear_efficiency_xi": 0.05}, None)[0] == 0.05
    lab_material = {"a_pct": 62.0, "b_t_per_kwh": 0.9, "source": "assumed"}
    calibration = {
        "xi_b": 0.33,
        "xi_b_se": 0.002,
        "flag": "ok",
        "sigma_n_pa": 24800.0,
        "lab_material": lab_material,
    }
    xi_b = {"breakage_calibration": calibration, "study_xi": {"xi_b": 0.09}}  # law 3's ξ_B is not the cave's
    xi, record = shear_efficiency({"shear_efficiency_xi": "from_shear_cell"}, xi_b)
    assert xi == 0.33 and record["lab_material"]["source"] == "assumed" and record["xi_se"] == 0.002
    with pytest.raises(ValueError, match=r"needs the shear-cell xi_b\.json"):
        shear_efficiency({"shear_efficiency_xi": "from_shear_cell"}, None)
    calibration["xi_b"] = 1.4
    with pytest.raises(ValueError, match="outside \\(0, 1\\]"):
        shear_efficiency({"shear_efficiency_xi": "from_shear_cell"}, xi_b)
    calibration["flag"] = "unreachable"
    with pytest.raises(ValueError, match="found no ξ"):
        shear_efficiency({"shear_efficiency_xi": "from_shear_cell"}, xi_b)
