"""Laboratory side of the shear-cell study (paper §3.3): α_B and ξ_B = α_B/ω̂.

α_B is the exponential decay rate of the laboratory fraction retained on the largest sieve against shear
strain (Bridgwater et al. 2003, extrudate 'C'); the shipped CSV is RECONSTRUCTED from the paper's fit.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from cavefrag.core import checks
from cavefrag.shear_cell.exponential_fit import ExponentialFit, fit_exponential

LAB_STRAIN_COLUMN = "shear_strain"
LAB_FRACTION_COLUMN = "fraction_retained_largest_sieve"
REFERENCE_LAB_DATA = "bridgwater_extrudate_c_reconstructed.csv"


def reference_lab_data_path() -> Path:
    """Path of the shipped Bridgwater et al. (2003) extrudate 'C' CSV — RECONSTRUCTED from the paper's fit
    (α_B = 0.04650 × 0.03245 per unit strain, σ_N = 24.8 kPa, 2800 μm sieve), not measured data."""
    return Path(str(resources.files("cavefrag") / "data" / REFERENCE_LAB_DATA))


def read_lab_data(path: str | Path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Read laboratory shear-cell data: (shear strain Γ, fraction retained on the largest sieve).

    CSV with ``#`` comment lines and columns ``shear_strain`` and ``fraction_retained_largest_sieve``
    (other columns are ignored). Strain must be finite and ≥ 0, fractions in (0, 1]. The fraction retained
    on the largest sieve is the laboratory equivalent of ⟨M⟩ (paper §3.3).
    """
    path = Path(path)
    try:
        frame = pd.read_csv(path, comment="#", skipinitialspace=True)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ValueError(f"cannot read laboratory data file {str(path)!r}: {exc}") from exc
    frame.columns = [str(c).strip() for c in frame.columns]
    missing = [c for c in (LAB_STRAIN_COLUMN, LAB_FRACTION_COLUMN) if c not in frame.columns]
    if missing:
        raise ValueError(
            f"laboratory data file {str(path)!r} lacks column(s) {missing}; found {list(frame.columns)}"
        )
    if len(frame) == 0:
        raise ValueError(f"laboratory data file {str(path)!r} has no data rows")
    try:
        strain = frame[LAB_STRAIN_COLUMN].to_numpy(dtype=float)
        fraction = frame[LAB_FRACTION_COLUMN].to_numpy(dtype=float)
    except ValueError as exc:
        raise ValueError(f"laboratory data file {str(path)!r} has non-numeric values: {exc}") from exc
    bad_strain = ~np.isfinite(strain) | (strain < 0.0)
    if np.any(bad_strain):
        raise ValueError(
            f"laboratory data file {str(path)!r}: {LAB_STRAIN_COLUMN} must be finite and ≥ 0, "
            f"got {float(strain[bad_strain][0])!r}"
        )
    bad_fraction = ~np.isfinite(fraction) | (fraction <= 0.0) | (fraction > 1.0)
    if np.any(bad_fraction):
        raise ValueError(
            f"laboratory data file {str(path)!r}: {LAB_FRACTION_COLUMN} must lie in (0, 1], "
            f"got {float(fraction[bad_fraction][0])!r}"
        )
    return strain, fraction


def lab_decay_rate(strain: ArrayLike, fraction: ArrayLike) -> ExponentialFit:
    """Exponential fit of the laboratory fraction retained vs Γ (paper §3.3); α_B = ``.rate``."""
    return fit_exponential(strain, fraction)


def xi_b(
    alpha_b: float, omega_hat: float, alpha_b_se: float = 0.0, omega_hat_se: float = 0.0
) -> tuple[float, float]:
    """Back-calculated efficiency ξ_B = α_B/ω̂ (paper §3.3) and its first-order standard error.

    se = ξ_B √((σ_α/α_B)² + (σ_ω/ω̂)²). (The paper quotes ξ_B ≈ 0.04650 ± 0.00027, reusing ω̂'s absolute
    error; first-order propagation of ω̂ = 0.03245 ± 0.00027 alone gives ± 0.00039.)

    ξ_B may exceed 1 for stiff contacts (small ω̂ under the chosen E_i); it is never clipped. ξ_B > 1 means
    that the laboratory attrition per unit strain would need more than all of the DEM's slip work under that
    normalisation — a statement about K_n and E_i as much as about the material.
    """
    alpha = checks.non_negative("alpha_b", alpha_b)
    omega = checks.positive("omega_hat", omega_hat)
    alpha_se = checks.non_negative("alpha_b_se", alpha_b_se)
    omega_se = checks.non_negative("omega_hat_se", omega_hat_se)
    value = alpha / omega
    # ∂ξ_B/∂α_B = 1/ω̂, ∂ξ_B/∂ω̂ = −α_B/ω̂² (also valid for α_B = 0)
    return value, math.hypot(alpha_se / omega, alpha * omega_se / omega**2)
