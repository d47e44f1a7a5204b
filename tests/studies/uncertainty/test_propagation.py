"""Propagation of sampled inputs, DEM histories fixed: a point distribution reproduces the
deterministic chain, ξ orders the bands, the bins stay close to per-element products, and the Sobol
indices match closed forms."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet, run_flowsheet
from cavefrag.comminution.compression import void_ratio_from_porosity
from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.products import CaveMaterial, ElementLoading
from cavefrag.hybrid.windows import window_products
from cavefrag.studies.uncertainty.element_pairs import DrawnElements
from cavefrag.studies.uncertainty.inputs import resolve_inputs
from cavefrag.studies.uncertainty.propagation import propagate
from cavefrag.studies.uncertainty.sampled_model import SampledModel
from cavefrag.studies.uncertainty.sampling import correlation_matrix, sample_inputs
from cavefrag.studies.uncertainty.study import band_table, output_values, sobol_indices
from tests.studies.mines import REPO, WINDOWS, broad_elements, default_mine

D_MAX_STEP = 1e-4
"""Largest fall of a passing fraction when ξ grows: Hardin's rotation about the product's d_max (a
sieve, :func:`cavefrag.comminution.compression.largest_size_m`) steps when d_max moves down one
(measured 4.6e-5 at ξ ≈ 0.188, exact per-element products)."""


@pytest.fixture(scope="module")
def mine() -> dict:
    return default_mine()


@pytest.fixture(scope="module")
def elements(mine) -> DrawnElements:
    """300 drawn elements with a broad loading, the config's air gap, in two windows."""
    return broad_elements(mine["cave"]["air_gap_m"], 300, seed=7)


def configured(mine: dict, inputs: dict, **section) -> dict:
    cfg = copy.deepcopy(mine)
    cfg["uncertainty"] = {"inputs": inputs, **section}
    return validate_config(cfg)


def run(cfg: dict, elements: DrawnElements, bins: int | None, samples: int = 16):
    grid = psd.grid_from_config(cfg["size_classes"])
    items = resolve_inputs(cfg, load_schema())
    drawn = sample_inputs(items, correlation_matrix(cfg, items), samples, cfg["uncertainty"]["seed"])
    model = SampledModel.build(grid, cfg, cfg["cave"]["shear_efficiency_xi"], elements, bins)
    return grid, model, drawn, propagate(model, drawn, cfg["cave"]["oversize_m"])


def deterministic_chain(cfg: dict, grid, elements: DrawnElements) -> np.ndarray:
    """The workflow's own functions: window_products (exact) and run_flowsheet per window."""
    material = CaveMaterial.from_config(cfg)
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    windows = window_products(
        grid, primary, elements.loading, material, elements.masses_kg, elements.window, len(WINDOWS)
    )
    devices = build_flowsheet(cfg["circuit"]["devices"], OreBreakage.from_config(cfg["ore"]))
    out = []
    for w in range(len(WINDOWS)):
        chain = [primary, *(windows[stage][w] for stage in CAVE_STAGES)]
        products = [product for _, product in run_flowsheet(grid, windows["drawpoint"][w], devices)]
        out.append(chain + products + [products[-1]])
    return np.array(out)


POINTS = {
    "cave.shear_efficiency_xi": {"distribution": "normal", "sd": 0.0},
    "ore.a_times_b": {"distribution": "normal", "sd": 0.0},
    "ore.b_t_per_kwh": {"distribution": "normal", "relative_sd": 0.0},
    "ore.t_family.scale": {"distribution": "uniform", "low": 1.0, "high": 1.0},
    "ore.hardin.strength_pa": {"distribution": "lognormal", "log_sd": 0.0},
    "ore.hardin.n_b": {"distribution": "triangular", "low": 1.0, "high": 1.0},
    "primary_psd.x50_m": {"distribution": "normal", "sd": 0.0},
    "primary_psd.n": {"distribution": "uniform", "low": 1.1, "high": 1.1},
    "cave.air_gap_m": {"distribution": "uniform", "low": 20.0, "high": 20.0},
    "mine.bulk_porosity": {"distribution": "uniform", "low": 0.35, "high": 0.35},
    "circuit.grizzly.d50c_m": {"distribution": "uniform", "low": 1.0, "high": 1.0},
    "circuit.rock_breaker.t10_pct": {"distribution": "uniform", "low": 5.0, "high": 5.0},
    "circuit.gyratory.k1_m": {"distribution": "uniform", "low": 0.15, "high": 0.15},
    "circuit.gyratory.k2_m": {"distribution": "uniform", "low": 0.35, "high": 0.35},
}


def test_points_collapse_the_bands_onto_the_deterministic_chain(mine, elements):
    cfg = configured(mine, POINTS, element_bins=None)
    grid, _, _, result = run(cfg, elements, bins=None)
    expected = psd.passing(deterministic_chain(cfg, grid, elements))
    assert result.stage_names[1:4] == CAVE_STAGES
    # every sampled curve, and so P5, P50 and P95, is the deterministic one to round-off
    assert np.abs(result.band_passing - expected).max() < 1e-12
    table = band_table(grid, result)
    for column in ("passing_p5", "passing_p50", "passing_p95"):
        got = table[column].to_numpy().reshape(expected.shape)
        assert np.abs(got - expected).max() < 1e-12


def test_points_with_bins_collapse_to_within_the_binning_error(mine, elements):
    cfg = configured(mine, POINTS, element_bins=16)
    grid, _, _, result = run(cfg, elements, bins=16)
    expected = psd.passing(deterministic_chain(cfg, grid, elements))
    gap = np.abs(result.band_passing - expected).max()
    assert 1e-9 < gap < 5e-3  # bins are an approximation, and a close one
    assert np.ptp(result.band_passing, axis=0).max() < 1e-12  # still one curve for every sample


def test_only_xi_uncertain_orders_the_band_and_owns_the_variance(mine, elements):
    xi = {"cave.shear_efficiency_xi": {"distribution": "uniform", "low": 0.02, "high": 0.2}}
    _, _, drawn, result = run(configured(mine, xi), elements, bins=32, samples=1024)
    xi = drawn.values[drawn.band_rows, 0]
    order = np.argsort(xi)
    for stage, slack in (("cave_shear", 1e-12), ("drawpoint", D_MAX_STEP), ("sag_feed", D_MAX_STEP)):
        curves = result.band_passing[order][:, -1, result.stage_names.index(stage)]
        # finer for larger ξ: the passing at every sieve never falls as ξ grows (after compression,
        # by at most the step of Hardin's rotation when its d_max moves down a sieve)
        assert np.diff(curves, axis=0).min() >= -slack, stage
        assert curves[-1, 10] > curves[0, 10] + 1e-3  # and ξ matters
    p80 = result.statistics[drawn.band_rows][order][:, -1, result.stage_names.index("drawpoint"), 1]
    assert np.all(np.diff(p80) <= 1e-12 * p80[:-1])  # the 12-month P80 falls with ξ
    outputs = (("drawpoint", "p80_m"), ("drawpoint", "percent_below_1mm"), ("sag_feed", "p80_m"))
    for stage, statistic in outputs:
        indices = sobol_indices(drawn, output_values(result, stage, statistic), 0.95, seed=1)
        assert indices["S1"][0] >= 0.99 and indices["ST"][0] >= 0.99, (stage, statistic, indices)


def test_bins_stay_close_to_per_element_products_on_sampled_inputs(mine, elements):
    shipped = yaml.safe_load((REPO / "config" / "config.yaml").read_text())["uncertainty"]["inputs"]
    inputs = {key: spec for key, spec in shipped.items() if key != "cave.shear_efficiency_xi"}
    inputs["cave.shear_efficiency_xi"] = {"distribution": "uniform", "low": 0.03, "high": 0.08}
    cfg = configured(mine, inputs)
    _, _, _, exact = run(cfg, elements, bins=None, samples=8)
    _, _, _, binned = run(cfg, elements, bins=32, samples=8)
    gap = np.abs(binned.band_passing - exact.band_passing).max()
    assert gap < 2e-3  # 0.2 percentage points of passing at any sieve, stage and sample
    assert np.ptp(exact.band_passing, axis=0).max() > 0.01  # the samples do differ


def test_sobol_indices_of_an_additive_model_match_the_closed_form(mine):
    # y = 3 A + b·100 + 0·n_b with uniform inputs: S_i = c_i² var_i / Σ c_j² var_j, no interactions
    inputs = {
        "ore.a_pct": {"distribution": "uniform", "low": 50.0, "high": 70.0},
        "ore.b_t_per_kwh": {"distribution": "uniform", "low": 0.5, "high": 1.5},
        "ore.hardin.n_b": {"distribution": "uniform", "low": 0.8, "high": 1.2},
    }
    cfg = configured(mine, inputs)
    items = resolve_inputs(cfg, load_schema())
    drawn = sample_inputs(items, correlation_matrix(cfg, items), 4096, seed=2)
    a, b, _ = drawn.values.T
    variances = np.array([9.0 * 20.0**2 / 12.0, 1e4 * 1.0 / 12.0, 0.0])
    expected = variances / variances.sum()
    indices = sobol_indices(drawn, 3.0 * a + 100.0 * b, 0.95, seed=1)
    np.testing.assert_allclose(indices["S1"], expected, atol=0.02)
    np.testing.assert_allclose(indices["ST"], expected, atol=0.02)
    assert indices["S1_conf"][0] < 0.05


def test_the_nominal_quick_look_path_collapses_onto_its_chain(mine):
    from cavefrag.hybrid.products import cave_products, nominal_loading

    cfg = configured(mine, POINTS, element_bins=None)
    elements = DrawnElements.nominal(nominal_loading(cfg["cave"]), WINDOWS)
    grid, _, _, result = run(cfg, elements, bins=None, samples=8)
    primary = psd.primary_from_config(cfg["primary_psd"], grid)
    products = cave_products(grid, primary, nominal_loading(cfg["cave"]), CaveMaterial.from_config(cfg))
    devices = build_flowsheet(cfg["circuit"]["devices"], OreBreakage.from_config(cfg["ore"]))
    circuit = [product for _, product in run_flowsheet(grid, products["drawpoint"][0], devices)]
    chain = psd.passing(np.array([primary, *(products[s][0] for s in CAVE_STAGES), *circuit, circuit[-1]]))
    for w in range(len(WINDOWS)):  # the same nominal path in every window
        assert np.abs(result.band_passing[:, w] - chain).max() < 1e-12


def test_elements_with_their_own_fall_heights_collapse_onto_the_chain(mine):
    """An air-gap table gives every element its own fall height: one impact product per pair."""
    rng = np.random.default_rng(11)
    spread = ElementLoading.random_spread(200, rng)  # fall heights U(0, 40) m
    loading = ElementLoading(
        fall_height_m=spread.fall_height_m,
        normal_stress_pa=spread.normal_stress_pa,
        shear_strain=spread.shear_strain,
        octahedral_stress_pa=spread.octahedral_stress_pa,
        void_ratio=np.full(200, void_ratio_from_porosity(0.35)),
    )
    elements = DrawnElements(loading, rng.uniform(5e3, 2e4, 200), rng.integers(0, 2, 200), WINDOWS)
    points = {key: spec for key, spec in POINTS.items() if key != "cave.air_gap_m"}
    cfg = configured(mine, points, element_bins=None)
    grid, _, _, result = run(cfg, elements, bins=None, samples=8)
    assert np.abs(result.band_passing - psd.passing(deterministic_chain(cfg, grid, elements))).max() < 1e-12
    _, _, _, binned = run(cfg, elements, bins=16, samples=8)
    assert np.abs(binned.band_passing - result.band_passing).max() < 5e-3
