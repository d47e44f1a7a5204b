"""Shear-cell convergence: what one run gives (ω̂, slip work, heterogeneity) and its errors against
the knob's reference run."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from cavefrag.shear_cell import attrition
from cavefrag.shear_cell.study import StudyRun, fit_table
from cavefrag.studies.settings import Setting
from cavefrag.studies.speed_accuracy import relative_error

SAME_TRAJECTORY_KNOBS = ("sample_every_steps",)
"""Knobs that leave the particles' trajectories unchanged (only how often they are sampled), so the
slip work can be compared particle by particle; other knobs change the dynamics (chaotically), and
only ensemble figures compare."""


def shear_metrics(run: StudyRun, xi: float, kn_scale_n_per_m: float, normalisation: str) -> dict[str, float]:
    """ω̂ at ``xi`` (eq. 4) with the energy scale of K_n = ``kn_scale_n_per_m`` held fixed, so runs at
    other K_n compare like for like; w_Γ (J per particle per unit strain); the coefficient of
    variation of the particles' normalised slip work per strain (the spread that makes ξ = 1 decay
    non-exponential); and the ξ = 1 fit's relative rms against mean slip work (study.fit_table)."""
    scaled = StudyRun(
        run.sigma_n_pa, run.strain, run.slip_work_j, run.radius_m, run.mass_kg, kn_scale_n_per_m
    )
    fits, _ = fit_table(
        {run.sigma_n_pa: scaled}, [("xi", xi, run.sigma_n_pa), ("xi", 1.0, run.sigma_n_pa)], normalisation
    )
    at_xi, at_one = fits.iloc[0], fits.iloc[1]
    scale = attrition.energy_scale(kn_scale_n_per_m, run.radius_m, normalisation)
    per_particle = run.slip_work_j.sum(axis=0) / (run.strain[-1] * scale)
    return {
        "omega_hat": float(at_xi.omega_hat),
        "omega_hat_se": float(at_xi.omega_hat_se),
        "r2": float(at_xi.r2),
        "work_per_strain_j": float(at_xi.work_per_strain_j),
        "heterogeneity_cv": float(np.std(per_particle) / np.mean(per_particle)),
        "nonexponential_xi1": float(at_one.relative_rms_vs_work),
    }


def per_particle_error(totals: pd.Series, reference: pd.Series) -> float:
    """Median over particles of |W_i/W_i,ref − 1| of the total slip work (both indexed by particle id)."""
    common = totals.index.intersection(reference.index)
    ref = reference.loc[common].to_numpy()
    moving = ref > 0.0
    return float(np.median(np.abs(totals.loc[common].to_numpy()[moving] / ref[moving] - 1.0)))


def shear_table(
    settings: Sequence[Setting],
    metrics: Sequence[dict[str, float]],
    totals: Sequence[pd.Series],
    wall_time_s: Sequence[float],
) -> pd.DataFrame:
    """One row per setting: its figures, wall time and errors against its knob's reference run."""
    rows = pd.DataFrame(
        [
            {
                "knob": s.knob,
                "value": s.value,
                "is_default": s.is_default,
                "is_reference": s.is_reference,
                "wall_time_s": float(w),
                **m,
            }
            for s, m, w in zip(settings, metrics, wall_time_s, strict=True)
        ]
    )
    for column in ("omega_hat_error", "slip_work_error", "heterogeneity_error", "per_particle_slip_error"):
        rows[column] = np.nan
    for knob, group in rows.groupby("knob", sort=False):
        ref = group[group["is_reference"]].iloc[0]
        rows.loc[group.index, "omega_hat_error"] = relative_error(group["omega_hat"], ref["omega_hat"])
        rows.loc[group.index, "slip_work_error"] = relative_error(
            group["work_per_strain_j"], ref["work_per_strain_j"]
        )
        rows.loc[group.index, "heterogeneity_error"] = relative_error(
            group["heterogeneity_cv"], ref["heterogeneity_cv"]
        )
        if knob in SAME_TRAJECTORY_KNOBS:
            ref_totals = totals[int(ref.name)]
            for i in group.index:
                rows.loc[i, "per_particle_slip_error"] = per_particle_error(totals[i], ref_totals)
    return rows
