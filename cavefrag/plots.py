"""Every chart of the project; one function per figure. Sizes are plotted in mm (converted here)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from cavefrag.comminution import psd

MM_PER_M = 1000.0


def cave_to_mill_chart(
    stages: Sequence[tuple[str, psd.SizeGrid, np.ndarray]], path: str | Path, title: str = ""
) -> None:
    """Cumulative % passing vs size (mm, log axis), one curve per stage from cave back to SAG feed."""
    fig, ax = plt.subplots(figsize=(8.0, 5.5), constrained_layout=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(stages)))
    for k, ((name, grid, retained), colour) in enumerate(zip(stages, colours, strict=True)):
        label = name.replace("_", " ") + (" = SAG feed" if k == len(stages) - 1 else "")
        ax.semilogx(
            grid.upper_m * MM_PER_M,
            100.0 * psd.passing(retained),
            marker=".",
            ms=3,
            color=colour,
            label=label,
        )
    ax.set_xlabel("size (mm)")
    ax.set_ylabel("cumulative passing (%)")
    ax.set_ylim(0.0, 100.0)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"Cave to mill: {title}" if title else "Cave to mill")
    ax.legend(title="stage", loc="upper left", fontsize="small")
    fig.savefig(path, dpi=150)
    plt.close(fig)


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
