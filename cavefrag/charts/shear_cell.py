"""Charts of the shear cell: attrition against shear strain with the exponential fit, and the stress study."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def attrition_vs_strain_chart(
    curves, lab: tuple[np.ndarray, np.ndarray], summary: dict, path: str | Path
) -> None:
    """Paper Fig. 4: ⟨M⟩ vs Γ for each ξ (solid) with its eq. (4) fit (dashed) and the lab curve (black)."""
    fig, ax = plt.subplots(figsize=(7.5, 5.0), constrained_layout=True)
    for xi, group in curves.groupby("xi"):
        (line,) = ax.plot(group.strain, group.mean_m, lw=2, label=f"DEM, ξ = {xi:g}")
        ax.plot(group.strain, group.fit, ls="--", color=line.get_color(), lw=1)
    strain_max = float(curves.strain.max())
    lab_strain, lab_fraction = lab
    inside = lab_strain <= strain_max * 1.05
    alpha = summary["lab"]["alpha_b_per_strain"]
    ax.plot(lab_strain[inside], lab_fraction[inside], "ko", ms=5, label="laboratory (reconstructed)")
    grid = np.linspace(0.0, strain_max, 50)
    ax.plot(grid, np.exp(-alpha * grid), "k-", lw=1, label=f"lab fit, α_B = {alpha:.3g}")
    ax.set_xlabel("shear strain Γ (-)")
    ax.set_ylabel("attritable mass fraction ⟨M⟩ (-)")
    ax.set_title(
        f"Shear cell, σ_N = {summary['study_xi']['sigma_n_pa'] / 1e3:.1f} kPa ({summary['normalisation']})"
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.savefig(path, dpi=150)
    plt.close(fig)


def stress_study_chart(summary: dict, path: str | Path) -> None:
    """Study 2: ω̂ and ξ_B against the normal stress σ_N (kPa), with standard errors."""
    rows = summary["study_stress"]["per_sigma"]
    sigma_kpa = np.array([r["sigma_n_pa"] for r in rows]) / 1e3
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.0, 4.2), constrained_layout=True)
    ax1.errorbar(
        sigma_kpa, [r["omega_hat"] for r in rows], yerr=[r["omega_hat_se"] for r in rows], marker="o"
    )
    ax1.set_xlabel("normal stress σ_N (kPa)")
    ax1.set_ylabel("ω̂ (per unit strain)")
    ax1.set_title("mean slip work per particle ω̂")
    ax2.errorbar(
        sigma_kpa, [r["xi_b"] for r in rows], yerr=[r["xi_b_se"] for r in rows], marker="s", color="C3"
    )
    ax2.set_xlabel("normal stress σ_N (kPa)")
    ax2.set_ylabel("ξ_B = α_B / ω̂ (-)")
    ax2.set_title(f"back-calculated efficiency (lab α_B at {summary['lab']['sigma_n_pa'] / 1e3:.1f} kPa)")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    fig.savefig(path, dpi=150)
    plt.close(fig)
