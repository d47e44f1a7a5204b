"""The two shear-cell studies of the paper (§3.3): fits per (ξ, σ_N), ω̂ and ξ_B, curves for the charts."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cavefrag.liggghts.history import read_history
from cavefrag.shear_cell import attrition, lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial, calibrate_xi

PAPER = {"omega_hat": 0.03245, "omega_hat_se": 0.00027, "xi_b_study_xi": 0.0465, "xi_b_study_stress": 0.0393}
"""The paper's figures (§3.3) to compare with."""


@dataclass(frozen=True)
class StudyRun:
    """What the attrition fits need of one shear run (from its HDF5 history)."""

    sigma_n_pa: float
    strain: np.ndarray  # (S,)
    slip_work_j: np.ndarray  # (S, P)
    radius_m: np.ndarray  # (P,)
    mass_kg: np.ndarray  # (P,)
    kn_n_per_m: float
    particle_id: np.ndarray | None = None  # (P,), where known

    @classmethod
    def read(cls, path: str | Path, expected_hash: str | None = None) -> StudyRun:
        """The run of a shear run's HDF5 history (``history.h5``; σ_N target and K_n from its
        attributes), its config hash checked against ``expected_hash`` if given."""
        arrays, attrs = read_history(path, expected_hash=expected_hash)
        return cls(
            float(attrs["sigma_n_target_pa"]),
            arrays["strain"],
            arrays["slip_work_j"],
            arrays["radius_m"],
            arrays["mass_kg"],
            float(attrs["kn_n_per_m"]),
            arrays["particle_id"],
        )


def fit_table(
    runs: Mapping[float, StudyRun], plan: Sequence[tuple[str, float, float]], normalisation: str
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Fit law (3) + eq. (4) for every (study, ξ, σ_N) of ``plan``; return (fits, curves).

    fits: one row per fit (study, xi, sigma_n_pa, rate, rate_se, omega_hat, omega_hat_se, r2,
    rms_residual, decay_at_end, relative_rms, r2_vs_work, relative_rms_vs_work, fit_flag,
    work_per_strain_j, rate_per_joule, normalisation). ``r2``/``relative_rms`` judge eq. (4) against Γ;
    the ``_vs_work`` pair judges the same exponential against the mean normalised slip work, where only
    the non-exponential part (particles attrited unevenly, the paper's ξ = 1 effect) remains.
    ``fit_flag`` (:data:`cavefrag.shear_cell.attrition.FIT_FLAGS`) says whether ω̂ of the row can be
    used: ``ok``, ``not_exponential`` (biased low) or ``no_decay`` (⟨M⟩ hardly moved: round-off).
    curves: ⟨M⟩(Γ) and the fitted curve per fit, for the charts.
    """
    rows, curves = [], []
    for study, xi, sigma in plan:
        run = runs[sigma]
        fit = attrition.fit_attrition(
            run.strain, run.slip_work_j, run.radius_m, run.kn_n_per_m, xi, normalisation
        )
        scale = attrition.energy_scale(run.kn_n_per_m, run.radius_m, normalisation)
        mean_m = attrition.ensemble_mean(attrition.attritable_mass(run.slip_work_j, xi, scale))
        strain = np.concatenate([[0.0], run.strain])
        rows.append(
            {
                "study": study,
                "xi": xi,
                "sigma_n_pa": sigma,
                "rate": fit.rate,
                "rate_se": fit.fit.rate_se,
                "omega_hat": fit.omega_hat,
                "omega_hat_se": fit.omega_hat_se,
                "r2": fit.r2,
                "rms_residual": fit.rms_residual,
                "decay_at_end": fit.decay_at_end,
                "relative_rms": fit.relative_rms,
                "r2_vs_work": fit.fit_vs_work.r2,
                "relative_rms_vs_work": fit.relative_rms_vs_work,
                "fit_flag": fit.flag,
                "work_per_strain_j": fit.work_per_strain_j,
                "rate_per_joule": fit.rate_per_joule,
                "normalisation": normalisation,
            }
        )
        model = fit.fit.amplitude * np.exp(-fit.rate * strain)
        curves.append(
            pd.DataFrame(
                {
                    "study": study,
                    "xi": xi,
                    "sigma_n_pa": sigma,
                    "strain": strain,
                    "mean_m": mean_m,
                    "fit": model,
                }
            )
        )
    return pd.DataFrame(rows), pd.concat(curves, ignore_index=True)


def xi_b_summary(
    fits: pd.DataFrame,
    runs: Mapping[float, StudyRun],
    lab_strain: np.ndarray,
    lab_fraction: np.ndarray,
    lab_sigma_pa: float,
    material: LabMaterial,
) -> dict:
    """ξ_B for the cave, and ω̂ and ξ_B = α_B/ω̂ of law (3) for both studies with the paper's values.

    ``breakage_calibration`` is the ξ_B the cave uses (:func:`cave_xi_b`): the efficiency at which the
    DEM's specific slip work, broken by the lab material's eq. (2) (``material``), decays the fraction
    kept on the largest sieve at the laboratory's α_B (:mod:`cavefrag.shear_cell.breakage_calibration`),
    from the run at the laboratory stress; each study-2 row has the same figure at its σ_N
    (``xi_b_breakage``). The law-(3) figures (``study_xi``, ``study_stress``) are the comparison with
    the paper: their ξ_B is a number of K_n R², not of the rock.

    Study 1: ω̂ is the mean over its fits with ξ < 1 (the paper's "first three simulations") that are
    flagged ``ok`` (ValueError if none is); the ξ = 1 fit is reported for its quality, and every fit's
    ``fit_flag`` is listed. Study 2: ξ_B at each σ_N uses the one laboratory curve
    (measured at ``lab_sigma_pa``), so only the value at the lab's stress is a like-for-like
    back-calculation; the others show how ω̂ grows with σ_N.
    """
    lab_fit = lab.lab_decay_rate(lab_strain, lab_fraction)
    alpha, alpha_se = lab_fit.rate, lab_fit.rate_se
    study1 = fits[fits.study == "xi"]
    below_1 = study1[study1.xi < 1.0]
    small = below_1[below_1.fit_flag == attrition.FIT_OK]
    if len(below_1) and not len(small):
        flags = ", ".join(f"ξ = {x:g}: {f}" for x, f in zip(below_1.xi, below_1.fit_flag, strict=True))
        raise ValueError(f"shear_cell.study_xi: no fit with ξ < 1 is flagged 'ok' ({flags}); ω̂ needs one")
    omega = float(small.omega_hat.mean())
    omega_se = float(np.sqrt(np.sum(small.omega_hat_se**2)) / len(small)) if len(small) else float("nan")
    spread = float((small.omega_hat.max() - small.omega_hat.min()) / omega) if len(small) else float("nan")
    xi_b1, xi_b1_se = lab.xi_b(alpha, omega, alpha_se, omega_se)
    stress_rows = []
    for _, row in fits[fits.study == "stress"].sort_values("sigma_n_pa").iterrows():
        value, se = lab.xi_b(alpha, row.omega_hat, alpha_se, row.omega_hat_se)
        run = runs[row.sigma_n_pa]
        stress_rows.append(
            {
                "sigma_n_pa": float(row.sigma_n_pa),
                "omega_hat": float(row.omega_hat),
                "omega_hat_se": float(row.omega_hat_se),
                "fit_flag": str(row.fit_flag),
                "xi_b": value,
                "xi_b_se": se,
                "lab_attrition_per_joule": attrition.attrition_per_joule(alpha, row.work_per_strain_j),
                "lab_attrition_per_j_per_kg": attrition.attrition_per_specific_work(
                    alpha, row.work_per_strain_j, float(run.mass_kg.mean())
                ),
            }
        )
    calibrations = {
        sigma: calibrate_xi(run.strain, run.slip_work_j, run.mass_kg, lab_fit, material)
        for sigma, run in runs.items()
    }
    for row in stress_rows:
        row["xi_b_breakage"] = calibrations[row["sigma_n_pa"]].xi_b
    at_lab = min(stress_rows, key=lambda r: abs(r["sigma_n_pa"] - lab_sigma_pa)) if stress_rows else None
    lab_run = runs[min(runs, key=lambda s: abs(s - lab_sigma_pa))]
    calibration = calibrations[lab_run.sigma_n_pa]
    worst = study1[study1.xi >= 1.0]
    return {
        "breakage_calibration": {
            **calibration.record(),
            "sigma_n_pa": lab_run.sigma_n_pa,
            "kn_n_per_m": lab_run.kn_n_per_m,
            "lab_material": material.record(),
            "measure": (
                "xi x specific slip work (J/kg) -> one JK event (eq. 2, t-family, low-energy appearance) "
                "-> mass fraction kept on the largest sieve; its decay rate per unit strain = alpha_B"
            ),
        },
        "normalisation": str(fits.normalisation.iloc[0]),
        "lab": {"alpha_b_per_strain": alpha, "alpha_b_se": alpha_se, "sigma_n_pa": lab_sigma_pa},
        "study_xi": {
            "sigma_n_pa": float(study1.sigma_n_pa.iloc[0]) if len(study1) else float("nan"),
            "omega_hat": omega,
            "omega_hat_se": omega_se,
            "omega_hat_relative_spread_small_xi": spread,
            "xi_b": xi_b1,
            "xi_b_se": xi_b1_se,
            "omega_hat_from_xi": [float(v) for v in small.xi],
            "fit_flag": {f"{x:g}": str(f) for x, f in zip(study1.xi, study1.fit_flag, strict=True)},
            "r2_small_xi": [float(v) for v in small.r2],
            "r2_xi_ge_1": [float(v) for v in worst.r2],
            "relative_rms_small_xi": [float(v) for v in small.relative_rms],
            "relative_rms_xi_ge_1": [float(v) for v in worst.relative_rms],
            "r2_vs_work_small_xi": [float(v) for v in small.r2_vs_work],
            "r2_vs_work_xi_ge_1": [float(v) for v in worst.r2_vs_work],
            "relative_rms_vs_work_small_xi": [float(v) for v in small.relative_rms_vs_work],
            "relative_rms_vs_work_xi_ge_1": [float(v) for v in worst.relative_rms_vs_work],
        },
        "study_stress": {
            "per_sigma": stress_rows,
            "xi_b_at_lab_stress": at_lab["xi_b"] if at_lab else float("nan"),
        },
        "paper": PAPER,
        "meaning": (
            "breakage_calibration.xi_b is the cave's xi: the fraction of the DEM's frictional slip work "
            "(J/kg) that, fed to the lab material's t10 breakage, reproduces the laboratory decay. "
            "study_xi/study_stress xi_b are law (3)'s (paper comparison): the fraction of slip work under "
            "this normalisation and K_n, proportional to K_n. lab_attrition_per_joule (1/J per particle) "
            "and per J/kg do not depend on K_n or the normalisation."
        ),
    }


def cave_xi_b(summary: Mapping[str, Any]) -> tuple[float, float]:
    """The ξ_B the cave uses and its standard error, from ``xi_b.json`` (:func:`xi_b_summary`)."""
    calibration = summary["breakage_calibration"]
    if calibration["flag"] != "ok":
        raise ValueError(
            "the shear cell's breakage calibration found no ξ that decays the lab fraction at α_B "
            f"(flag {calibration['flag']!r}); give cave.shear_efficiency_xi as a number"
        )
    return float(calibration["xi_b"]), float(calibration["xi_b_se"])


def shear_stresses_pa(shear: Mapping[str, Any]) -> list[float]:
    """Every σ_N the two studies of the ``shear_cell`` section need (one DEM run each), ascending."""
    return sorted({float(shear["study_xi"]["sigma_n_pa"]), *map(float, shear["study_stress"]["sigma_n_pa"])})
