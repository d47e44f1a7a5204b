"""Attrition law (3), ensemble fit (4) and the back-calculation ξ_B = α_B/ω̂ (paper §3, docs/design.md §6)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cavefrag.shear_cell import attrition, exponential_fit, lab
from tests.shear_cell.slip_runs import E_R2, KN, R_M, heterogeneous_run, uniform_run
from tests.stability_cases import NO_DECAY

ALPHA_B_PAPER = 0.04650 * 0.03245  # per unit strain, reconstructed from the paper's §3.3 figures


# ---------------------------------------------------------------------------------------------- (a)


@pytest.mark.parametrize("xi", [0.001, 0.01, 0.1, 1.0])
def test_uniform_slip_work_gives_exact_exponential(xi):
    # Every particle receives w per interval ΔΓ: Σ W = k w at Γ_k = k ΔΓ, so by eq. (3)
    # M = exp(−ξ k w/E) = exp(−(ξ w/(E ΔΓ)) Γ): eq. (4) with A = 1 and ω̂ = w/(E ΔΓ) for every ξ.
    w, dgamma = 1.0e-5, 0.5
    strain, work = uniform_run(w_j=w, dgamma=dgamma)
    result = attrition.fit_attrition(strain, work, R_M, KN, xi)
    expected_rate = xi * w / (E_R2 * dgamma)
    assert result.fit.rate == pytest.approx(expected_rate, rel=1e-10)
    assert result.omega_hat == pytest.approx(w / (E_R2 * dgamma), rel=1e-10)
    assert result.fit.amplitude == pytest.approx(1.0, abs=1e-12)
    assert result.fit.r2 == pytest.approx(1.0, abs=1e-12)
    assert result.fit.rms_residual < 1e-12
    assert result.fit.n_points == strain.size + 1  # includes M = 1 at Γ = 0
    assert result.normalisation == "kn_r2"
    assert result.xi == xi
    # normalisation-free: w_Γ = w/ΔΓ and DEM-side k/w_Γ = ξ/E for one radius and uniform work
    assert result.work_per_strain_j == pytest.approx(w / dgamma, rel=1e-12)
    assert result.rate_per_joule == pytest.approx(xi / E_R2, rel=1e-10)


def test_attritable_mass_matches_law_3_step_by_step():
    rng = np.random.default_rng(3)
    work = rng.exponential(1.0e-4, (30, 5))
    scale = attrition.energy_scale(KN, rng.uniform(1e-3, 2e-3, 5))
    mass = attrition.attritable_mass(work, 0.3, scale)
    assert mass.shape == (31, 5)
    expected = np.ones(5)
    assert np.array_equal(mass[0], expected)
    for k in range(30):  # eq. (3): M_i ← M_i exp(−ξ W_ic/E_i)
        expected = expected * np.exp(-0.3 * work[k] / scale)
        assert np.allclose(mass[k + 1], expected, rtol=1e-12, atol=0.0)


def test_very_slow_decay_is_fitted_accurately():
    # k Γ_max ~ 1e-5: ⟨M⟩ ≈ 1 − 1e-5; a badly scaled fit stops on A before k converges
    strain, work = uniform_run(n_samples=200, w_j=2.8e-8, dgamma=1.0)
    xi = 1.0e-2
    expected_rate = xi * 2.8e-8 / E_R2
    assert 5e-6 < expected_rate * strain[-1] < 2e-5
    result = attrition.fit_attrition(strain, work, R_M, KN, xi)
    assert result.fit.rate == pytest.approx(expected_rate, rel=1e-6)
    gamma = np.linspace(0.0, 150.0, 41)
    for amplitude, rate in [(1.0, 7.0e-8), (0.98, 5.0e-8), (1.0, 2.0e-9)]:
        fit = exponential_fit.fit_exponential(gamma, amplitude * np.exp(-rate * gamma))
        assert fit.rate == pytest.approx(rate, rel=1e-6)
        assert fit.amplitude == pytest.approx(amplitude, rel=1e-12)


@pytest.mark.parametrize(("amplitude", "rate"), [(1.0, 0.2), (0.9, 0.1), (1.0, 1.0e-3)])
def test_strong_and_moderate_decays_are_fitted_exactly(amplitude, rate):
    gamma = np.linspace(0.0, 100.0, 51)  # k Γ_max up to 20: ⟨M⟩ down to 2e-9
    fit = exponential_fit.fit_exponential(gamma, amplitude * np.exp(-rate * gamma))
    assert fit.rate == pytest.approx(rate, rel=1e-8)
    assert fit.amplitude == pytest.approx(amplitude, rel=1e-8)
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)


def test_fit_standard_errors_reflect_noise():
    rng = np.random.default_rng(11)
    gamma = np.linspace(0.0, 100.0, 201)
    rate, noise = 0.01, 1e-3
    y = np.exp(-rate * gamma) + noise * rng.standard_normal(gamma.size)
    fit = exponential_fit.fit_exponential(gamma, y)
    assert abs(fit.rate - rate) < 4 * fit.rate_se
    assert 0.0 < fit.rate_se < 1e-4
    assert fit.rms_residual == pytest.approx(noise, rel=0.2)
    assert 0.99 < fit.r2 < 1.0


# ---------------------------------------------------------------------------------------------- (b)


def test_heterogeneous_slip_work_omega_hat_independent_of_small_xi_and_xi_1_fits_worse():
    strain, work = heterogeneous_run()
    fits = {xi: attrition.fit_attrition(strain, work, R_M, KN, xi) for xi in (0.001, 0.01, 0.1, 1.0)}
    omega = {xi: f.omega_hat for xi, f in fits.items()}
    assert fits[1.0].fit.rate * strain[-1] > 2.0  # the ξ = 1 decay is strong
    for xi in (0.01, 0.1):
        assert omega[xi] == pytest.approx(omega[0.001], rel=0.01)
    # small-ξ limit: ω̂ → ⟨Σ W_p/E⟩ per unit strain = w_Γ/E for one radius
    assert omega[0.001] == pytest.approx(fits[0.001].work_per_strain_j / E_R2, rel=0.01)
    # Jensen: the ensemble of exponentials decays slower than exp(−ξ⟨ω⟩Γ) and is not an exponential
    assert omega[1.0] < 0.98 * omega[0.001]
    misfit = {xi: 1.0 - f.fit.r2 for xi, f in fits.items()}
    assert misfit[1.0] > 20.0 * misfit[0.01]
    assert fits[1.0].fit.rms_residual > fits[0.01].fit.rms_residual

    def relative_rms(fit):
        mean_mass = attrition.ensemble_mean(
            attrition.attritable_mass(work, fit.xi, attrition.energy_scale(KN, R_M))
        )
        return fit.fit.rms_residual / np.ptp(mean_mass)

    assert relative_rms(fits[1.0]) > 3.0 * relative_rms(fits[0.01])


# ---------------------------------------------------------------------------------------------- (c)


@pytest.mark.parametrize("xi", [0.01, 1.0, 30.0])
def test_mean_mass_in_unit_interval_and_non_increasing(xi):
    strain, work = heterogeneous_run(seed=5, n_samples=80, n_particles=50)
    work[::7] = 0.0  # quiet intervals
    mass = attrition.attritable_mass(work, xi, attrition.energy_scale(KN, R_M))
    mean_mass = attrition.ensemble_mean(mass)
    assert mean_mass.shape == (strain.size + 1,)
    assert mean_mass[0] == 1.0
    assert np.all(mean_mass > 0.0) and np.all(mean_mass <= 1.0)
    assert np.all(np.diff(mean_mass) <= 0.0)
    assert np.all(np.diff(mass, axis=0) <= 0.0)
    assert np.array_equal(mean_mass[8], mean_mass[7])  # no work in interval 8 (row 7 of work)


def test_ensemble_mean_weights():
    mass = np.array([[1.0, 1.0], [0.5, 0.9]])
    assert np.allclose(attrition.ensemble_mean(mass), [1.0, 0.7])
    assert np.allclose(attrition.ensemble_mean(mass, weights=[3.0, 1.0]), [1.0, 0.6])


# ---------------------------------------------------------------------------------------------- (d)


def test_literal_kn_r_normalisation_changes_rate_by_factor_r():
    assert attrition.NORMALISATIONS == ("kn_r2", "kn_r")
    assert attrition.energy_scale(KN, R_M) == pytest.approx(KN * R_M**2)
    assert attrition.energy_scale(KN, R_M, "kn_r") == pytest.approx(KN * R_M)
    strain, work = uniform_run(w_j=2.0e-6)
    r2 = attrition.fit_attrition(strain, work, R_M, KN, 0.05, normalisation="kn_r2")
    r1 = attrition.fit_attrition(strain, work, R_M, KN, 0.05, normalisation="kn_r")
    assert r1.normalisation == "kn_r"
    assert r1.fit.rate / r2.fit.rate == pytest.approx(R_M, rel=1e-9)
    assert r1.omega_hat / r2.omega_hat == pytest.approx(R_M, rel=1e-9)
    assert r1.work_per_strain_j == r2.work_per_strain_j


# ---------------------------------------------------------------------------------------------- (e)


def test_reference_lab_csv_gives_paper_alpha_b_and_xi_b():
    path = lab.reference_lab_data_path()
    text = path.read_text()
    assert "RECONSTRUCTED" in text and "not public" in text
    strain, fraction = lab.read_lab_data(path)
    assert np.allclose(strain, np.arange(0.0, 201.0, 10.0))
    assert fraction[0] == 1.0 and np.all(np.diff(fraction) < 0.0)
    fit = lab.lab_decay_rate(strain, fraction)
    assert fit.rate == pytest.approx(ALPHA_B_PAPER, rel=1e-4)
    assert fit.rate == pytest.approx(1.509e-3, rel=1e-3)
    assert fit.amplitude == pytest.approx(1.0, abs=1e-5)
    assert fit.n_points == 21
    value, se = lab.xi_b(fit.rate, 0.03245, omega_hat_se=0.00027)
    assert value == pytest.approx(0.04650, rel=1e-4)
    assert se == pytest.approx(0.04650 * 0.00027 / 0.03245, rel=1e-4)  # ≈ 3.87e-4


def test_xi_b_error_propagation_and_no_clipping():
    alpha, alpha_se, omega, omega_se = 1.5e-3, 3.0e-5, 0.03, 6.0e-4
    value, se = lab.xi_b(alpha, omega, alpha_se, omega_se)
    assert value == pytest.approx(0.05)
    assert se == pytest.approx(0.05 * math.hypot(0.02, 0.02), rel=1e-12)
    # first-order check against a finite-difference gradient
    eps = 1e-9
    d_alpha = (lab.xi_b(alpha + eps, omega)[0] - value) / eps
    d_omega = (lab.xi_b(alpha, omega + eps * 1e-2)[0] - value) / (eps * 1e-2)
    assert se == pytest.approx(math.hypot(d_alpha * alpha_se, d_omega * omega_se), rel=1e-5)
    assert lab.xi_b(alpha, omega) == (pytest.approx(0.05), 0.0)
    # stiff contacts: tiny ω̂ gives ξ_B > 1, returned as is
    big, big_se = lab.xi_b(1.509e-3, 1.0e-4, omega_hat_se=1.0e-6)
    assert big == pytest.approx(15.09)
    assert big_se == pytest.approx(0.1509)


def test_xi_b_above_one_from_a_stiff_dem_run():
    strain, work = uniform_run(w_j=1.0e-7, dgamma=1.0)
    stiff = attrition.fit_attrition(strain, work, R_M, 1.0e6, 0.1)
    value, _ = lab.xi_b(ALPHA_B_PAPER, stiff.omega_hat, omega_hat_se=stiff.omega_hat_se)
    assert value > 1.0
    assert value == pytest.approx(ALPHA_B_PAPER * 1.0e6 * R_M**2 / 1.0e-7, rel=1e-9)


# ---------------------------------------------------------------------------------------------- (f)


def test_normalisation_free_rate_is_independent_of_kn():
    strain, work = heterogeneous_run(seed=9, n_samples=120, n_particles=200)
    soft = attrition.fit_attrition(strain, work, R_M, KN, 0.01)
    stiff = attrition.fit_attrition(strain, work, R_M, 10.0 * KN, 0.01)
    # ω̂ depends on K_n (×10, up to the small-ξ Jensen term) ...
    assert soft.omega_hat / stiff.omega_hat == pytest.approx(10.0, rel=2e-3)
    # ... exactly so when ξ/E is matched: only ξ/E_i enters law (3)
    stiff_matched = attrition.fit_attrition(strain, work, R_M, 10.0 * KN, 0.1)
    assert stiff_matched.fit.rate == pytest.approx(soft.fit.rate, rel=1e-9)
    assert soft.omega_hat / stiff_matched.omega_hat == pytest.approx(10.0, rel=1e-9)
    # ... so ξ_B depends on K_n while the attrition per joule of slip work does not
    xi_soft, _ = lab.xi_b(ALPHA_B_PAPER, soft.omega_hat)
    xi_stiff, _ = lab.xi_b(ALPHA_B_PAPER, stiff.omega_hat)
    assert xi_stiff / xi_soft == pytest.approx(10.0, rel=2e-3)
    assert soft.work_per_strain_j == stiff.work_per_strain_j
    per_joule_soft = attrition.attrition_per_joule(ALPHA_B_PAPER, soft.work_per_strain_j)
    per_joule_stiff = attrition.attrition_per_joule(ALPHA_B_PAPER, stiff.work_per_strain_j)
    assert per_joule_soft == per_joule_stiff
    assert per_joule_soft == pytest.approx(ALPHA_B_PAPER / soft.work_per_strain_j)
    # consistency: ξ_B × (DEM attrition per joule per unit ξ) = lab attrition per joule
    assert xi_soft * soft.rate_per_joule / soft.xi == pytest.approx(per_joule_soft, rel=1e-12)
    mass_kg = 2650.0 * 4.0 / 3.0 * math.pi * R_M**3
    assert attrition.attrition_per_specific_work(
        ALPHA_B_PAPER, soft.work_per_strain_j, mass_kg
    ) == pytest.approx(per_joule_soft * mass_kg)


def test_slip_work_per_strain_is_slope_through_origin():
    strain = np.array([1.0, 2.0, 4.0])
    work = np.array([[1.0, 3.0], [2.0, 2.0], [4.0, 4.0]])  # particle-mean cumulative 2, 4, 8
    assert attrition.slip_work_per_strain(strain, work) == pytest.approx(2.0)
    # relative to a non-zero initial strain
    assert attrition.slip_work_per_strain(strain + 5.0, work, initial_strain=5.0) == pytest.approx(2.0)


# ---------------------------------------------------------------------------------------------- (g)


def test_input_errors_name_the_offending_value(tmp_path):
    strain, work = uniform_run()
    bad = work.copy()
    bad[3, 2] = -1.0e-9
    with pytest.raises(ValueError, match=r"slip_work_j must be ≥ 0 J, got min -1e-09"):
        attrition.fit_attrition(strain, bad, R_M, KN, 0.1)
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="slip_work_j must be finite"):
        attrition.attritable_mass(bad, 0.1, E_R2)
    for xi in (0.0, -0.1):
        with pytest.raises(ValueError, match=rf"xi must be finite and > 0, got {xi!r}"):
            attrition.fit_attrition(strain, work, R_M, KN, xi)
    with pytest.raises(ValueError, match=r"normalisation must be one of \('kn_r2', 'kn_r'\), got 'hertz'"):
        attrition.fit_attrition(strain, work, R_M, KN, 0.1, normalisation="hertz")
    with pytest.raises(ValueError, match="kn_n_per_m must be finite and > 0, got -5"):
        attrition.energy_scale(-5.0, R_M)
    with pytest.raises(ValueError, match="radius_m must be finite and > 0"):
        attrition.energy_scale(KN, [1e-3, 0.0])
    with pytest.raises(ValueError, match=r"strain must be 1-D .*S = 100.*got shape \(99,\)"):
        attrition.fit_attrition(strain[:-1], work, R_M, KN, 0.1)
    with pytest.raises(ValueError, match=r"strain must be 1-D .*S = 100"):
        attrition.slip_work_per_strain(strain[:-1], work)
    with pytest.raises(ValueError, match="strain must increase strictly"):
        attrition.fit_attrition(strain[::-1], work, R_M, KN, 0.1)
    with pytest.raises(ValueError, match=r"slip_work_j must be 2-D"):
        attrition.attritable_mass(work[:, 0], 0.1, E_R2)
    with pytest.raises(ValueError, match=r"energy_scale must be a scalar or have one value per particle"):
        attrition.attritable_mass(work, 0.1, np.ones(3))
    with pytest.raises(ValueError, match="at least 3 points"):
        exponential_fit.fit_exponential([0.0, 1.0], [1.0, 0.5])
    with pytest.raises(ValueError, match=r"omega_hat must be finite and > 0, got 0\.0"):
        lab.xi_b(1e-3, 0.0)
    with pytest.raises(ValueError, match="work_per_strain_j must be finite and > 0"):
        attrition.attrition_per_joule(1e-3, 0.0)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("strain,fraction\n0,1.0\n10,0.9\n", r"lacks column\(s\) \['shear_strain', 'fraction_retained"),
        ("shear_strain,fraction_retained_largest_sieve\n0,1.0\n10,1.2\n", r"must lie in \(0, 1\], got 1\.2"),
        ("shear_strain,fraction_retained_largest_sieve\n0,1.0\n10,0.0\n", r"must lie in \(0, 1\], got 0\.0"),
        (
            "shear_strain,fraction_retained_largest_sieve\n-1,1.0\n10,0.9\n",
            r"must be finite and ≥ 0, got -1\.0",
        ),
        ("shear_strain,fraction_retained_largest_sieve\n0,1.0\n10,abc\n", "non-numeric"),
        ("# only a comment\nshear_strain,fraction_retained_largest_sieve\n", "no data rows"),
    ],
)
def test_bad_lab_csv_is_rejected_naming_the_file(tmp_path, body, message):
    path = tmp_path / "lab_bad.csv"
    path.write_text(body)
    with pytest.raises(ValueError, match=message) as info:
        lab.read_lab_data(path)
    assert "lab_bad.csv" in str(info.value)


def test_lab_csv_comments_and_missing_file(tmp_path):
    path = tmp_path / "lab.csv"
    path.write_text(
        "# comment\nshear_strain, fraction_retained_largest_sieve, note\n# mid comment\n0,1.0,a\n50,0.8,b\n"
    )
    strain, fraction = lab.read_lab_data(path)
    assert np.array_equal(strain, [0.0, 50.0]) and np.array_equal(fraction, [1.0, 0.8])
    with pytest.raises(ValueError, match=r"missing\.csv"):
        lab.read_lab_data(tmp_path / "missing.csv")


def test_results_are_frozen():
    strain, work = uniform_run()
    result = attrition.fit_attrition(strain, work, R_M, KN, 0.1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.xi = 0.2  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.fit.rate = 0.0  # type: ignore[misc]


# ---------------------------------------------------------------------------------------------- (h)
# the stability cases (docs/design.md §10): a decay that is not exponential, or none, is flagged


def test_a_non_exponential_decay_is_flagged_and_an_exact_one_is_not():
    """Unequal slip work (Jensen) at ξ = 1 bends ⟨M⟩(W) away from an exponential; uniform work at the
    same ξ and a stronger decay is exactly exponential, so the flag is about the shape, not ξ."""
    strain, work = heterogeneous_run(n_samples=100, n_particles=300)
    bent = attrition.fit_attrition(strain, work, R_M, KN, 1.0)
    small = attrition.fit_attrition(strain, work, R_M, KN, 0.001)
    assert bent.relative_rms_vs_work > attrition.NOT_EXPONENTIAL_RELATIVE_RMS > small.relative_rms_vs_work
    assert bent.flag == "not_exponential" and small.flag == "ok"
    assert bent.omega_hat < 0.98 * small.omega_hat  # what the flag warns of: ω̂ biased low
    exact_strain, exact_work = uniform_run(w_j=2.0e-4)
    exact = attrition.fit_attrition(exact_strain, exact_work, R_M, KN, 1.0)
    assert exact.decay_at_end > bent.decay_at_end and exact.flag == "ok"


@pytest.mark.parametrize(("xi", "w_j"), [(1e-13, 1e-5), (0.1, 0.0)], ids=NO_DECAY.ids())
def test_a_decay_lost_in_round_off_or_absent_is_flagged_no_decay(xi, w_j):
    strain, work = uniform_run(w_j=w_j)
    fit = attrition.fit_attrition(strain, work, R_M, KN, xi)
    assert fit.decay_at_end < attrition.NO_DECAY_MIN
    assert fit.flag == "no_decay"
    if w_j > 0.0:  # the reported rate is off the exact ξ w/(E ΔΓ) by far more than any other fit
        assert abs(fit.rate / (xi * w_j / (E_R2 * 0.5)) - 1.0) > 1e-5
    above = attrition.fit_attrition(strain, np.full_like(work, 1e-5), R_M, KN, 1e-6)
    assert above.decay_at_end > attrition.NO_DECAY_MIN and above.flag == "ok"  # small but resolved
