"""The chart of ``bench_cave_kinematics.py``: Δz(r) at several heights with the fitted profiles for one case
(left), σ² against z with the linear fits of every case (right)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from cave_kinematics_fits import LOW_TOP_M, MIN_BIN_COUNT, Case, gaussian, profile_models

SHOW_HEIGHTS_M = (14.0, 22.0, 30.0, 42.0, 58.0)
"""Heights (bin centres) drawn in the left panel."""


def plot(
    cases: dict[str, Case],
    tables: dict[str, pd.DataFrame],
    binned: dict[str, dict],
    fits: dict[str, dict],
    show: str,
    out: Path,
) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(14, 6))
    case, table, data = cases[show], tables[show], binned[show]
    picks = [
        k for k, z in enumerate(table["z_m"]) if z in SHOW_HEIGHTS_M and np.isfinite(table["sigma2_m2"][k])
    ]
    for colour, k in zip(plt.cm.viridis(np.linspace(0.0, 0.85, len(picks))), picks, strict=True):
        row = table.iloc[k]
        count, disp, se, r = data["count"][k], data["displacement_m"][k], data["se_m"][k], data["r_mean"][k]
        ok = count >= MIN_BIN_COUNT
        left.errorbar(
            r[ok],
            disp[ok],
            yerr=se[ok],
            fmt="o",
            ms=3,
            color=colour,
            capsize=2,
            label=f"z = {row.z_m:.0f} m: σ = {row.sigma_m:.1f} m (walled {row.walled_sigma_m:.1f} m)",
        )
        rr = np.linspace(0.0, 0.5 * case.side_m, 100)
        left.plot(rr, gaussian(rr, row.A_m, row.sigma2_m2), color=colour, lw=1.3)
        walled = profile_models(case, data, k)["walled_means"](row.walled_A_m, row.walled_sigma2_m2)
        left.plot(r[ok], walled[ok], color=colour, lw=0.9, ls="--")
    left.axvline(0.5 * case.side_m, color="grey", ls=":", lw=1)
    left.text(
        0.5 * case.side_m, left.get_ylim()[1] * 0.95, " nearest wall", color="grey", fontsize=8, va="top"
    )
    lo, hi = data["months"]
    left.set(
        xlabel="distance from the drawpoint axis r (m)",
        ylabel="downward displacement Δz (m)",
        title=f"{case.label}: Δz over months {lo:.2f}–{hi:.2f}\n"
        "solid: free Gaussian (r ≤ L/2); dashed: walled kinematic model",
    )
    left.legend(fontsize=7.5)
    for colour, (name, tab) in zip(plt.cm.tab10.colors, tables.items(), strict=False):
        c, f = cases[name], fits[name]
        d = 2.0 * c.radius_m
        good = tab[tab["sigma2_m2"].notna()]
        used = good[good["used_in_fit"]]
        right.errorbar(
            used["z_m"], used["sigma2_m2"], yerr=used["sigma2_se_m2"], fmt="o", ms=4, color=colour, capsize=2
        )
        walled = tab[tab["walled_sigma2_m2"].notna()]
        right.plot(walled["z_m"], walled["walled_sigma2_m2"], "x", color=colour, ms=5, alpha=0.8)
        low, whole, free = f["low"], f["walled"], f["free"]
        if np.isfinite(low["B_m"]):
            zz = np.linspace(low["z0_m"], LOW_TOP_M, 20)
            free_text = f"{free['B_m']:.1f}" if np.isfinite(free["B_m"]) else "–"
            right.plot(
                zz,
                2.0 * low["B_m"] * (zz - low["z0_m"]),
                color=colour,
                lw=1.4,
                label=f"{c.label}: B = {low['B_m']:.1f} m = {low['B_m'] / d:.2f} d "
                f"(free {free_text}, whole column {whole['B_m']:.1f} m)",
            )
        if np.isfinite(whole["B_m"]):
            zz = np.linspace(LOW_TOP_M, tab.loc[tab["used_in_walled_fit"], "z_m"].max(), 20)
            right.plot(zz, 2.0 * whole["B_m"] * (zz - whole["z0_m"]), color=colour, lw=0.9, ls="--")
    right.set(
        xlabel="height above the opening z (m)",
        ylabel="σ² (m²)",
        ylim=(0, None),
        xlim=(0, None),
        title="σ² of the free Gaussian (●, clear of the walls) and walled model (×)\n"
        "lines: σ² = 2B(z − z0), walled; solid z ≤ 30 m, dashed whole column",
    )
    right.legend(fontsize=7, title="B of the walled model, z ≤ 30 m", title_fontsize=7.5)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)
