"""Does ξ_B depend on the DEM contact stiffness K_n? (issue 16: "one ξ, calibrated the way it is used")

    .venv/bin/python benchmarks/bench_xi_b_stiffness.py [--config config/config.yaml] [--kn 750 1500 3000]

Runs the mine's shear cell (compaction + shear at the laboratory stress, real LIGGGHTS) at each K_n and
back-calculates ξ_B two ways from the same slip work:

* through the cave's measure (``attrition.lab_material``, :mod:`cavefrag.shear_cell.breakage_calibration`):
  ξ × specific slip work (J/kg) → one JK event → fraction kept on the largest sieve, decaying at α_B;
* through law (3) (paper comparison): ξ_B = α_B/ω̂ with E = K_n R² of the run's own K_n.

Writes benchmarks/results/xi_b_stiffness.md / .csv and docs/figures/xi_b_stiffness.png. Not a test: each
run takes about a minute on 2 cores.
"""

from __future__ import annotations

import argparse
import copy
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from cavefrag.config import load_config
from cavefrag.shear_cell import attrition, lab
from cavefrag.shear_cell.breakage_calibration import LabMaterial, calibrate_xi
from cavefrag.shear_cell.runs import check_shear_run, read_shear_run, run_compaction, run_shear
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results"
FIGURE = REPO / "docs" / "figures" / "xi_b_stiffness.png"
LAW3_XI = 0.1  # ξ at which ω̂ of law (3) is fitted (the stress study's)


def run_at(cfg: dict, kn: float, workdir: Path) -> dict:
    cfg = copy.deepcopy(cfg)
    cfg["shear_cell"]["kn_n_per_m"] = kn
    setup = ShearCellSetup.from_config(dem_params(cfg))
    sigma = float(cfg["shear_cell"]["study_xi"]["sigma_n_pa"])
    workdir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    compact = run_compaction(setup, sigma, workdir, workdir / "compact.log")
    run_shear(setup, sigma, compact["gap_m"], workdir, workdir / "shear.log")
    history = read_shear_run(setup, workdir, compact["restart_step"])
    balance = check_shear_run(history, setup)
    seconds = time.perf_counter() - start
    lab_path = cfg["attrition"]["lab_data_csv"] or lab.reference_lab_data_path()
    lab_fit = lab.lab_decay_rate(*lab.read_lab_data(lab_path))
    material = LabMaterial.from_config(cfg["attrition"]["lab_material"], cfg["ore"])
    calibration = calibrate_xi(history.strain, history.slip_work_j, history.mass_kg, lab_fit, material)
    law3 = attrition.fit_attrition(
        history.strain, history.slip_work_j, history.radius_m, kn, LAW3_XI, cfg["attrition"]["normalisation"]
    )
    return {
        "kn_n_per_m": kn,
        "xi_b_breakage": calibration.xi_b,
        "xi_b_breakage_se": calibration.xi_b_se,
        "specific_slip_work_per_strain_j_per_kg": calibration.specific_work_per_strain_j_per_kg,
        "xi_b_law3": lab.xi_b(lab_fit.rate, law3.omega_hat)[0],
        "omega_hat_law3": law3.omega_hat,
        "energy_unaccounted_fraction": balance["unaccounted_j"] / balance["plate_shear_work_j"],
        "wall_s": seconds,
    }


def write_markdown(table: pd.DataFrame, reference_kn: float, path: Path, cfg_path: str) -> None:
    ref = table.set_index("kn_n_per_m").loc[reference_kn]
    lines = [
        f"# ξ_B against the contact stiffness K_n (`{cfg_path}`, σ_N at the laboratory stress)",
        "",
        "`.venv/bin/python benchmarks/bench_xi_b_stiffness.py`; one shear run per K_n. ξ_B (breakage) is",
        "the cave's: ξ × specific slip work → JK t10 → fraction kept on the largest sieve, decaying at α_B.",
        "ξ_B (law 3) is α_B/ω̂ with E = K_n R² (paper comparison).",
        "",
        "| K_n (N/m) | slip work per strain (J/kg) | ξ_B (breakage) | vs default | ξ_B (law 3) "
        "| vs default | energy unaccounted | wall (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for _, row in table.iterrows():
        lines.append(
            f"| {row.kn_n_per_m:g} | {row.specific_slip_work_per_strain_j_per_kg:.3f} | "
            f"{row.xi_b_breakage:.4f} ± {row.xi_b_breakage_se:.4f} | "
            f"{100 * (row.xi_b_breakage / ref.xi_b_breakage - 1):+.1f} % | {row.xi_b_law3:.4f} | "
            f"{100 * (row.xi_b_law3 / ref.xi_b_law3 - 1):+.0f} % | "
            f"{100 * row.energy_unaccounted_fraction:+.2f} % | {row.wall_s:.0f} |"
        )
    spread = (table.xi_b_breakage.max() - table.xi_b_breakage.min()) / ref.xi_b_breakage
    law3 = table.xi_b_law3.max() / table.xi_b_law3.min()
    lines += [
        "",
        f"Spread of ξ_B (breakage) over these K_n: (max − min)/default = {100 * spread:.1f} %; "
        f"law 3's ξ_B changes {law3:.2f}× over the same range.",
    ]
    path.write_text("\n".join(lines) + "\n")


def chart(table: pd.DataFrame, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.errorbar(
        table.kn_n_per_m, table.xi_b_breakage, yerr=table.xi_b_breakage_se, marker="o",
        label="ξ_B through the breakage model (cave's measure)",
    )  # fmt: skip
    ax.plot(table.kn_n_per_m, table.xi_b_law3, marker="s", label="ξ_B of law (3), E = K_n R² (paper's)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("normal contact stiffness K_n (N/m)")
    ax.set_ylabel("back-calculated ξ_B (-)")
    ax.set_title("Shear-cell ξ_B against contact stiffness", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--kn", type=float, nargs="+", default=[750.0, 1500.0, 3000.0])
    args = parser.parse_args()
    cfg = load_config(args.config)
    reference = float(cfg["shear_cell"]["kn_n_per_m"])
    if reference not in args.kn:
        raise SystemExit(f"--kn must include the config's K_n = {reference:g} N/m (the reference)")
    rows = []
    for kn in args.kn:
        row = run_at(cfg, kn, REPO / "results" / "benchmarks" / "xi_b_stiffness" / f"kn_{kn:g}")
        print({k: round(v, 6) for k, v in row.items()}, flush=True)
        rows.append(row)
    table = pd.DataFrame(rows)
    RESULTS.mkdir(parents=True, exist_ok=True)
    table.to_csv(RESULTS / "xi_b_stiffness.csv", index=False)
    write_markdown(table, reference, RESULTS / "xi_b_stiffness.md", args.config)
    chart(table, FIGURE)
    print((RESULTS / "xi_b_stiffness.md").read_text())


if __name__ == "__main__":
    main()
