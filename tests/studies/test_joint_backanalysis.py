"""The joint back-analysis of ξ on data it did not make the way it assumes: a primary PSD 10 % off,
which moves the least-squares ξ-alone fit out of its own interval, must leave the true ξ inside the
joint posterior's; and the grid pieces against closed forms."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from cavefrag.comminution import psd
from cavefrag.comminution.compression import void_ratio_from_porosity
from cavefrag.config import validate_config
from cavefrag.core.schema import load_schema
from cavefrag.hybrid.backanalysis import fit_xi, predicted_passing_at, synthetic_measured
from cavefrag.hybrid.measured import MeasuredPSD
from cavefrag.hybrid.products import ElementLoading
from cavefrag.studies.joint_backanalysis import (
    DRAWPOINT,
    FINE_SCORES,
    MODEL_SCORES,
    TRADE_OFF,
    Campaign,
    PredictionGrid,
    _refined,
    fit_joint,
    least_squares_predictor,
    log_quantiles,
    nuisance_values,
    trapezoid_log_weights,
)
from cavefrag.studies.propagation import DrawnElements, SampledModel
from cavefrag.studies.uncertain_inputs import XI_KEY, resolve_inputs

REPO = Path(__file__).resolve().parents[2]
WINDOWS = ("00-06mo", "06-12mo")
SIEVES_M = np.array([2.0, 1.5, 1.0, 0.75, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001])
TRUE_XI = 0.05


@pytest.fixture(scope="module")
def cfg() -> dict:
    mine = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    return validate_config(copy.deepcopy(mine))


@pytest.fixture(scope="module")
def model(cfg) -> SampledModel:
    """400 elements loaded hard enough in shear that ξ shows in the drawpoint PSD."""
    rng = np.random.default_rng(2)
    spread = ElementLoading.random_spread(400, rng)
    loading = ElementLoading(
        fall_height_m=np.full(400, cfg["cave"]["air_gap_m"]),
        normal_stress_pa=spread.normal_stress_pa * 20.0,
        shear_strain=spread.shear_strain,
        octahedral_stress_pa=spread.octahedral_stress_pa,
        void_ratio=np.full(400, void_ratio_from_porosity(0.35)),
    )
    elements = DrawnElements(loading, rng.uniform(5e3, 2e4, 400), rng.integers(0, 2, 400), WINDOWS)
    grid = psd.grid_from_config(cfg["size_classes"])
    return SampledModel.build(grid, cfg, TRUE_XI, elements, element_bins=32)


@pytest.fixture(scope="module")
def priors(cfg) -> dict:
    return {item.key: item for item in resolve_inputs(cfg, load_schema())}


def campaigns_from(model: SampledModel, x50_factor: float, seed: int) -> list[Campaign]:
    x50 = model.config["primary_psd"]["x50_m"] * x50_factor
    retained = model.cave_stages({XI_KEY: np.array([TRUE_XI]), "primary_psd.x50_m": np.array([x50])})
    out = []
    for w in range(len(WINDOWS)):
        passing = predicted_passing_at(model.grid.upper_m, psd.passing(retained[0, w, DRAWPOINT]), SIEVES_M)
        noisy = synthetic_measured(passing, SIEVES_M, 0.01, seed + w, correlation=0.5)
        out.append(Campaign(w, noisy.sizes_m, noisy.passing))
    return out


def test_cave_stages_are_the_first_stages_of_the_full_run(model):
    values = {XI_KEY: np.array([0.02, 0.1]), "primary_psd.x50_m": np.array([0.5, 0.7])}
    assert np.array_equal(model.cave_stages(values), model.run(values)[:, :, : DRAWPOINT + 1])


def test_nuisance_nodes_are_prior_quantiles_with_normal_weights(priors):
    values = nuisance_values(priors["primary_psd.x50_m"], MODEL_SCORES)
    # lognormal(median 0.6, log_sd 0.15): node z is 0.6·exp(0.15 z)
    assert np.allclose(values, 0.6 * np.exp(0.15 * MODEL_SCORES), rtol=1e-9)
    weights = np.exp(trapezoid_log_weights(MODEL_SCORES.size, np.exp(-0.5 * MODEL_SCORES**2)))
    assert weights.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.argmax(weights) == MODEL_SCORES.size // 2


def test_log_quantiles_of_an_even_mass_are_linear():
    nodes = np.linspace(0.0, 10.0, 11)
    mass = np.full(11, 1.0 / 11.0)
    low, mid, high = log_quantiles(nodes, mass, (0.025, 0.5, 0.975))
    # the end cells are half cells (clipped at the end nodes) holding a full node's mass
    assert mid == pytest.approx(5.0, abs=1e-12)
    assert low == pytest.approx(0.025 * 11 * 0.5, abs=1e-12)
    assert high == pytest.approx(10.0 - 0.025 * 11 * 0.5, abs=1e-12)


@pytest.fixture(scope="module")
def grid(model, priors) -> PredictionGrid:
    return PredictionGrid.build(
        model, (1e-4, 1.0), [priors["primary_psd.x50_m"], priors["ore.hardin.strength_pa"]]
    )


def test_the_prediction_grid_is_the_model_at_every_node(model, grid):
    xi, x50, strength = grid.log_xi[20], grid.nuisances[0], grid.nuisances[1]
    values = {XI_KEY: np.exp([xi]), x50.key: nuisance_values(x50, MODEL_SCORES[[3]]),
              strength.key: nuisance_values(strength, MODEL_SCORES[[11]])}  # fmt: skip
    one = psd.passing(model.cave_stages(values)[0, :, DRAWPOINT])
    assert np.allclose(grid.passing[20, 3, 11], one, atol=1e-14)


def test_the_splines_between_nodes_are_the_model_within_a_fraction_of_the_noise(model, grid):
    """The final posterior's predictions come from cubic splines of the model nodes: against the
    model itself half-way between nodes (ξ, x50 and strength each between two of theirs)."""
    campaign = Campaign(1, SIEVES_M, np.linspace(1.0, 0.0, SIEVES_M.size))
    at = grid.at_sieves(campaign)
    mid_xi = 0.5 * (grid.log_xi[14:24] + grid.log_xi[15:25])
    mid_scores = 0.5 * (FINE_SCORES[1:] + FINE_SCORES[:-1])[8:20:3]
    spline = _refined(
        _refined(_refined(at, 0, grid.log_xi, mid_xi), 1, MODEL_SCORES, mid_scores),
        2,
        MODEL_SCORES,
        mid_scores,
    )
    x50, strength = grid.nuisances
    mesh = np.meshgrid(
        np.exp(mid_xi), nuisance_values(x50, mid_scores), nuisance_values(strength, mid_scores), indexing="ij"
    )
    values = {XI_KEY: mesh[0].ravel(), x50.key: mesh[1].ravel(), strength.key: mesh[2].ravel()}
    direct = psd.passing(model.cave_stages(values)[:, 1, DRAWPOINT])
    direct = predicted_passing_at_rows(model, direct, SIEVES_M).reshape(spline.shape)
    error = np.abs(spline - direct)
    print(f"spline error: max {error.max():.2g}, mean {error.mean():.2g}")
    # measured max 1.9e-3 where Hardin's d_max steps a sieve (a kink the spline rounds), mean 1e-4:
    # against the sieving noise (sd 0.01) both are small
    assert error.max() < 2.5e-3 and error.mean() < 3e-4


def predicted_passing_at_rows(model, cumulative, sizes):
    return np.array([predicted_passing_at(model.grid.upper_m, row, sizes) for row in cumulative])


@pytest.mark.parametrize("x50_factor", [0.9, 1.1], ids=["x50_finer", "x50_coarser"])
def test_a_primary_off_by_ten_percent_stays_inside_the_joint_interval(model, grid, x50_factor):
    campaigns = campaigns_from(model, x50_factor, seed=4)
    joint = fit_joint(grid, campaigns)
    assert joint.interval_low is not None and joint.interval_high is not None
    assert joint.interval_low <= TRUE_XI <= joint.interval_high, joint.message
    # the true x50 lies in its own interval, and the trade-off with ξ is measured and said
    x50 = joint.nuisances["primary_psd.x50_m"]
    assert x50["low"] <= 0.6 * x50_factor <= x50["high"], x50
    r = joint.correlations["primary_psd.x50_m"]
    assert 0.0 < r < 1.0  # a coarser primary needs more shear to give the same drawpoint PSD
    assert (r >= TRADE_OFF) == ("trade off" in joint.message), joint.message
    assert joint.residual_sd == pytest.approx(0.01, rel=0.3)  # the noise the campaigns were made with
    # the least-squares fit of ξ alone on the same data misses the truth with a narrow interval
    predict, _ = least_squares_predictor(model, campaigns)
    alone = fit_xi(predict, [MeasuredPSD(c.sizes_m, c.passing) for c in campaigns], model.grid.upper_m)
    assert alone.interval_low is not None and alone.interval_high is not None
    assert not alone.interval_low <= TRUE_XI <= alone.interval_high, alone.message


def test_the_same_sieving_in_mm_and_percent_gives_the_same_joint_fit(model, grid, tmp_path):
    from cavefrag.hybrid.measured import read_measured_psd

    made = campaigns_from(model, 1.1, seed=4)
    files = {}
    for w, c in enumerate(made):
        si, mm = tmp_path / f"si_{w}.csv", tmp_path / f"mm_{w}.csv"
        si.write_text(
            "size_m,passing\n"
            + "".join(f"{float(s)!r},{float(p)!r}\n" for s, p in zip(c.sizes_m, c.passing, strict=True))
        )
        mm.write_text(
            "size_mm,passing_pct\n"
            + "".join(
                f"{float(s) * 1e3!r},{float(p) * 1e2!r}\n" for s, p in zip(c.sizes_m, c.passing, strict=True)
            )
        )
        files.setdefault("si", []).append(si)
        files.setdefault("mm", []).append(mm)
    fits = {}
    for unit, paths in files.items():
        read = [read_measured_psd(path) for path in paths]
        fits[unit] = fit_joint(grid, [Campaign(w, m.sizes_m, m.passing) for w, m in enumerate(read)])
    for attribute in ("xi", "interval_low", "interval_high", "rho_mean"):
        assert getattr(fits["mm"], attribute) == pytest.approx(getattr(fits["si"], attribute), rel=1e-12), (
            attribute
        )
