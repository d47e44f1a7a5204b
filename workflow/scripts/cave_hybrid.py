"""Hybrid cave stages from the DEM: every drawn element's product, blended per window and drawpoint."""

import json
from pathlib import Path

import pandas as pd

from cavefrag.comminution.energy import kwh_per_t_from_j_per_kg
from cavefrag.comminution.psd_table import read_psd_csv, write_psd_csv
from cavefrag.core.files import write_dataframe_csv, write_json
from cavefrag.core.logsetup import log_to
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.precision import BATCHES, batch_windows
from cavefrag.hybrid.prediction import DrawnSector, drawn_mass_check
from cavefrag.hybrid.products import CaveMaterial, specific_energies
from cavefrag.hybrid.rule_params import hybrid_config
from cavefrag.hybrid.windows import element_loading, shear_efficiency

log = log_to(snakemake.log[0])
cfg = hybrid_config(snakemake.params.mine, snakemake.params.ore, snakemake.params.cave)
grid, primary = read_psd_csv(snakemake.input.primary)
xi_b = json.loads(Path(snakemake.input.xi_b).read_text()) if snakemake.input.get("xi_b") else None
xi, xi_record = shear_efficiency(cfg["cave"], xi_b)
sector = DrawnSector.from_files(
    snakemake.input.histories, snakemake.input.draw_log, grid, primary, cfg["mine"], cfg["cave"]
)
bins = cfg["cave"]["energy_bins"]
material = CaveMaterial.from_config(cfg, xi=xi)
prediction = sector.predict(material, energy_bins=bins)
batches = sector.with_windows(batch_windows(sector.windows)).predict(material, energy_bins=bins)
contrast = sector.predict(CaveMaterial.from_config(cfg, xi=1.0), energy_bins=bins)
labels = [w.label for w in sector.windows]
for k, label in enumerate(labels):
    for stage in CAVE_STAGES:
        write_psd_csv(snakemake.output[f"{stage}_{label}"], grid, prediction.sector[stage][k])
    write_psd_csv(snakemake.output[f"xi1_{label}"], grid, contrast.sector["drawpoint"][k])
rows = []
for k, label in enumerate(labels):
    for dp in range(sector.n_drawpoints):
        psd = prediction.drawpoints["drawpoint"][k, dp]
        rows.append(
            pd.DataFrame(
                {
                    "window": label,
                    "drawpoint": dp,
                    "mass_kg": prediction.drawpoint_mass_kg[k, dp],
                    "size_m": grid.upper_m,
                    "retained": psd,
                }
            )
        )
write_dataframe_csv(snakemake.output.drawpoints, pd.concat(rows, ignore_index=True))
batch_rows = [  # the realisation error's batches: BATCHES stretches of draw time per window
    pd.DataFrame(
        {
            "window": sector.windows[j // BATCHES].label,
            "batch": window.label,
            "stage": stage,
            "mass_kg": batches.window_mass_kg[j],
            "size_m": grid.upper_m,
            "retained": batches.sector[stage][j],
        }
    )
    for j, window in enumerate(batches.windows)
    for stage in CAVE_STAGES
]
write_dataframe_csv(snakemake.output.batches, pd.concat(batch_rows, ignore_index=True))

drawn = sector.drawn.copy()
impact, shear = specific_energies(element_loading(drawn, sector.void_ratio), material)
drawn["impact_energy_j_per_kg"], drawn["shear_energy_j_per_kg"] = impact, shear
write_dataframe_csv(snakemake.output.elements, drawn)
total_log_kg = float(pd.read_csv(snakemake.input.draw_log)["mass_kg"].sum())
summary = {
    "source": "cave-sector DEM element histories",
    "xi": xi_record,
    "windows": labels,
    "window_mass_kg": prediction.window_mass_kg.tolist(),
    "mass_check": drawn_mass_check(drawn, total_log_kg, sector.warm_up["drawn_kg"]),
    "warm_up": sector.warm_up,
    "impact_specific_energy_kwh_per_t_mean": float(kwh_per_t_from_j_per_kg(impact.mean())),
    "shear_specific_energy_kwh_per_t_mean": float(kwh_per_t_from_j_per_kg(shear.mean())),
    "per_window": {
        label: {
            "elements": int((drawn["window"] == k).sum()),
            "complete_history_mass_fraction": float(
                drawn.loc[(drawn["window"] == k) & drawn["complete_history"], "mass_kg"].sum()
                / drawn.loc[drawn["window"] == k, "mass_kg"].sum()
            ),
            "mean_gamma": float(drawn.loc[drawn["window"] == k, "gamma"].mean()),
            "mean_max_octahedral_stress_pa": float(
                drawn.loc[drawn["window"] == k, "max_mean_stress_pa"].mean()
            ),
            "mean_hardin_stress_pa": float(
                drawn.loc[drawn["window"] == k, "max_interval_mean_stress_pa"].mean()
            ),
            "mean_fall_height_m": float(drawn.loc[drawn["window"] == k, "fall_height_m"].mean()),
        }
        for k, label in enumerate(labels)
    },
}
write_json(snakemake.output.energies, summary)
log.info("hybrid cave stages: %s", summary)
