"""The joint back-analysis of ξ on data it did not make the way it assumes: a primary PSD 10 % off,
which moves the least-squares ξ-alone fit out of its own interval, must leave the true ξ inside the
joint posterior's; and the grid pieces against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from cavefrag.comminution import psd
from cavefrag.hybrid.backanalysis import fit_xi, predicted_passing_at, synthetic_measured
from cavefrag.hybrid.measured import MeasuredPSD
from cavefrag.studies.joint_backanalysis import (
    FINE_SCORES,
    TRADE_OFF,
    _refined,
    fit_joint,
    log_quantiles,
)
from cavefrag.studies.joint_predictions import (
    DRAWPOINT,
    MODEL_SCORES,
    Campaign,
    least_squares_predictor,
    nuisance_values,
)
from cavefrag.studies.uncertainty.input_keys import XI_KEY
from cavefrag.studies.uncertainty.sampled_model import SampledModel
from tests.studies.mines import TRUE_XI, WINDOWS

SIEVES_M = np.array([2.0, 1.5, 1.0, 0.75, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001])


def campaigns_from(joint_model: SampledModel, x50_factor: float, seed: int) -> list[Campaign]:
    x50 = joint_model.config["primary_psd"]["x50_m"] * x50_factor
    retained = joint_model.cave_stages({XI_KEY: np.array([TRUE_XI]), "primary_psd.x50_m": np.array([x50])})
    out = []
    for w in range(len(WINDOWS)):
        passing = predicted_passing_at(
            joint_model.grid.upper_m, psd.passing(retained[0, w, DRAWPOINT]), SIEVES_M
        )
        noisy = synthetic_measured(passing, SIEVES_M, 0.01, seed + w, correlation=0.5)
        out.append(Campaign(w, noisy.sizes_m, noisy.passing))
    return out


def test_log_quantiles_of_an_even_mass_are_linear():
    nodes = np.linspace(0.0, 10.0, 11)
    mass = np.full(11, 1.0 / 11.0)
    low, mid, high = log_quantiles(nodes, mass, (0.025, 0.5, 0.975))
    # the end cells are half cells (clipped at the end nodes) holding a full node's mass
    assert mid == pytest.approx(5.0, abs=1e-12)
    assert low == pytest.approx(0.025 * 11 * 0.5, abs=1e-12)
    assert high == pytest.approx(10.0 - 0.025 * 11 * 0.5, abs=1e-12)


def test_the_splines_between_nodes_are_the_model_within_a_fraction_of_the_noise(joint_model, prediction_grid):
    """The final posterior's predictions come from cubic splines of the model nodes: against the
    model itself half-way between nodes (ξ, x50 and strength each between two of theirs)."""
    campaign = Campaign(1, SIEVES_M, np.linspace(1.0, 0.0, SIEVES_M.size))
    at = prediction_grid.at_sieves(campaign)
    mid_xi = 0.5 * (prediction_grid.log_xi[14:24] + prediction_grid.log_xi[15:25])
    mid_scores = 0.5 * (FINE_SCORES[1:] + FINE_SCORES[:-1])[8:20:3]
    spline = _refined(
        _refined(_refined(at, 0, prediction_grid.log_xi, mid_xi), 1, MODEL_SCORES, mid_scores),
        2,
        MODEL_SCORES,
        mid_scores,
    )
    x50, strength = prediction_grid.nuisances
    mesh = np.meshgrid(
        np.exp(mid_xi), nuisance_values(x50, mid_scores), nuisance_values(strength, mid_scores), indexing="ij"
    )
    values = {XI_KEY: mesh[0].ravel(), x50.key: mesh[1].ravel(), strength.key: mesh[2].ravel()}
    direct = psd.passing(joint_model.cave_stages(values)[:, 1, DRAWPOINT])
    direct = predicted_passing_at_rows(joint_model, direct, SIEVES_M).reshape(spline.shape)
    error = np.abs(spline - direct)
    print(f"spline error: max {error.max():.2g}, mean {error.mean():.2g}")
    # measured max 1.9e-3 where Hardin's d_max steps a sieve (a kink the spline rounds), mean 1e-4:
    # against the sieving noise (sd 0.01) both are small
    assert error.max() < 2.5e-3 and error.mean() < 3e-4


def predicted_passing_at_rows(joint_model, cumulative, sizes):
    return np.array([predicted_passing_at(joint_model.grid.upper_m, row, sizes) for row in cumulative])


@pytest.mark.parametrize("x50_factor", [0.9, 1.1], ids=["x50_finer", "x50_coarser"])
def test_a_primary_off_by_ten_percent_stays_inside_the_joint_interval(
    joint_model, prediction_grid, x50_factor
):
    campaigns = campaigns_from(joint_model, x50_factor, seed=4)
    joint = fit_joint(prediction_grid, campaigns)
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
    predict, _ = least_squares_predictor(joint_model, campaigns)
    alone = fit_xi(predict, [MeasuredPSD(c.sizes_m, c.passing) for c in campaigns], joint_model.grid.upper_m)
    assert alone.interval_low is not None and alone.interval_high is not None
    assert not alone.interval_low <= TRUE_XI <= alone.interval_high, alone.message


def test_the_same_sieving_in_mm_and_percent_gives_the_same_joint_fit(joint_model, prediction_grid, tmp_path):
    from cavefrag.hybrid.measured import read_measured_psd

    made = campaigns_from(joint_model, 1.1, seed=4)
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
        fits[unit] = fit_joint(
            prediction_grid, [Campaign(w, m.sizes_m, m.passing) for w, m in enumerate(read)]
        )
    for attribute in ("xi", "interval_low", "interval_high", "rho_mean"):
        assert getattr(fits["mm"], attribute) == pytest.approx(getattr(fits["si"], attribute), rel=1e-12), (
            attribute
        )
