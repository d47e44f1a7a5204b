"""The hybrid cave stages as workflow jobs: read a rule's inputs, predict every reporting window's cave
stages, write the rule's outputs and its log lines (``workflow/scripts/cave_hybrid.py`` and
``cave_nominal.py`` call these, design.md §9).

Plain arguments: paths, the config sections of :func:`cavefrag.hybrid.rule_params.hybrid_config`, a
logger; a rule's named outputs are any mapping of name → path (Snakemake's ``snakemake.output`` is one).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.comminution.compression import predicted_relative_breakage, relative_breakage
from cavefrag.comminution.energy import kwh_per_t_from_j_per_kg
from cavefrag.comminution.psd import SizeGrid
from cavefrag.comminution.psd_table import read_psd_csv, write_psd_csv
from cavefrag.core.files import read_json, write_dataframe_csv, write_json
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.precision import BATCHES, batch_windows
from cavefrag.hybrid.prediction import DrawnSector, SectorPrediction, drawn_mass_check
from cavefrag.hybrid.products import CaveMaterial, cave_products, nominal_loading, specific_energies
from cavefrag.hybrid.windows import element_loading, shear_efficiency

Outputs = Mapping[str, str | Path]
"""A rule's named outputs: name → path."""


def write_window_psds(
    outputs: Outputs,
    grid: SizeGrid,
    labels: Sequence[str],
    stages: Mapping[str, NDArray[np.float64]],
    xi1_drawpoint: NDArray[np.float64],
) -> None:
    """Each window's cave-stage PSDs (outputs ``<stage>_<window>``) and its drawpoint PSD at ξ = 1
    (``xi1_<window>``, the contrast); row k of every array is window ``labels[k]``."""
    for k, label in enumerate(labels):
        for stage in CAVE_STAGES:
            write_psd_csv(outputs[f"{stage}_{label}"], grid, stages[stage][k])
        write_psd_csv(outputs[f"xi1_{label}"], grid, xi1_drawpoint[k])


def drawpoint_table(
    grid: SizeGrid, prediction: SectorPrediction, labels: Sequence[str], n_drawpoints: int
) -> pd.DataFrame:
    """``cave/drawpoint_psds.csv``: every window's drawpoint PSD per drawpoint, with its mass."""
    rows = []
    for k, label in enumerate(labels):
        for dp in range(n_drawpoints):
            rows.append(
                pd.DataFrame(
                    {
                        "window": label,
                        "drawpoint": dp,
                        "mass_kg": prediction.drawpoint_mass_kg[k, dp],
                        "size_m": grid.upper_m,
                        "retained": prediction.drawpoints["drawpoint"][k, dp],
                    }
                )
            )
    return pd.concat(rows, ignore_index=True)


def batch_table(grid: SizeGrid, batches: SectorPrediction, windows: Sequence[str]) -> pd.DataFrame:
    """``cave/batch_drawpoint_psds.csv``: the cave-stage PSDs of the realisation error's batches,
    :data:`~cavefrag.hybrid.precision.BATCHES` stretches of draw time per window of ``windows``."""
    return pd.concat(
        [
            pd.DataFrame(
                {
                    "window": windows[j // BATCHES],
                    "batch": window.label,
                    "stage": stage,
                    "mass_kg": batches.window_mass_kg[j],
                    "size_m": grid.upper_m,
                    "retained": batches.sector[stage][j],
                }
            )
            for j, window in enumerate(batches.windows)
            for stage in CAVE_STAGES
        ],
        ignore_index=True,
    )


def window_loadings(drawn: pd.DataFrame, labels: Sequence[str]) -> dict[str, dict[str, float]]:
    """Per window: its drawn elements, the mass fraction with a complete DEM history, and the mean
    shear strain Γ, largest octahedral stress, Hardin stress and fall height of its elements."""
    out = {}
    for k, label in enumerate(labels):
        here = drawn["window"] == k
        out[label] = {
            "elements": int(here.sum()),
            "complete_history_mass_fraction": float(
                drawn.loc[here & drawn["complete_history"], "mass_kg"].sum()
                / drawn.loc[here, "mass_kg"].sum()
            ),
            "mean_gamma": float(drawn.loc[here, "gamma"].mean()),
            "mean_max_octahedral_stress_pa": float(drawn.loc[here, "max_mean_stress_pa"].mean()),
            "mean_hardin_stress_pa": float(drawn.loc[here, "max_interval_mean_stress_pa"].mean()),
            "mean_fall_height_m": float(drawn.loc[here, "fall_height_m"].mean()),
        }
    return out


def cave_hybrid(
    cfg: Mapping[str, Any],
    primary_csv: str | Path,
    histories: str | Path,
    draw_log: str | Path,
    xi_b_json: str | Path | None,
    outputs: Outputs,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``cave_hybrid``: every drawn element's product from its DEM history, blended per window
    and drawpoint, ξ from the config or the shear cell's ``xi_b_json``.

    Writes the window PSDs (:func:`write_window_psds`), ``drawpoints`` (:func:`drawpoint_table`),
    ``batches`` (:func:`batch_table`), ``elements`` (the drawn elements with their specific energies)
    and ``energies`` (the summary, returned)."""
    grid, primary = read_psd_csv(primary_csv)
    xi, xi_record = shear_efficiency(cfg["cave"], read_json(xi_b_json))
    sector = DrawnSector.from_files(histories, draw_log, grid, primary, cfg["mine"], cfg["cave"])
    bins = cfg["cave"]["energy_bins"]
    material = CaveMaterial.from_config(cfg, xi=xi)
    prediction = sector.predict(material, energy_bins=bins)
    batches = sector.with_windows(batch_windows(sector.windows)).predict(material, energy_bins=bins)
    contrast = sector.predict(CaveMaterial.from_config(cfg, xi=1.0), energy_bins=bins)
    labels = [w.label for w in sector.windows]
    write_window_psds(outputs, grid, labels, prediction.sector, contrast.sector["drawpoint"])
    write_dataframe_csv(outputs["drawpoints"], drawpoint_table(grid, prediction, labels, sector.n_drawpoints))
    write_dataframe_csv(outputs["batches"], batch_table(grid, batches, labels))

    drawn = sector.drawn.copy()
    impact, shear = specific_energies(element_loading(drawn, sector.void_ratio), material)
    drawn["impact_energy_j_per_kg"], drawn["shear_energy_j_per_kg"] = impact, shear
    write_dataframe_csv(outputs["elements"], drawn)
    total_log_kg = float(pd.read_csv(draw_log)["mass_kg"].sum())
    summary = {
        "source": "cave-sector DEM element histories",
        "xi": xi_record,
        "windows": labels,
        "window_mass_kg": prediction.window_mass_kg.tolist(),
        "mass_check": drawn_mass_check(
            drawn, total_log_kg, sector.warm_up["drawn_kg"], sector.overshoot["drawn_kg"]
        ),
        "warm_up": sector.warm_up,
        "overshoot": sector.overshoot,
        "impact_specific_energy_kwh_per_t_mean": float(kwh_per_t_from_j_per_kg(impact.mean())),
        "shear_specific_energy_kwh_per_t_mean": float(kwh_per_t_from_j_per_kg(shear.mean())),
        "per_window": window_loadings(drawn, labels),
    }
    write_json(outputs["energies"], summary)
    log.info("hybrid cave stages: %s", summary)
    return summary


def cave_nominal(
    cfg: Mapping[str, Any],
    primary_csv: str | Path,
    windows: Sequence[str],
    outputs: Outputs,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``cave_nominal`` (``cave.loading: nominal``): one nominal path for all ore (not the
    hybrid method), the same PSDs for every window of ``windows``; writes them
    (:func:`write_window_psds`) and ``energies`` (the summary, returned). Warns when Hardin's
    predicted relative breakage is beyond what the fractal limit allows."""
    grid, primary = read_psd_csv(primary_csv)
    material = CaveMaterial.from_config(cfg)
    loading = nominal_loading(cfg["cave"])
    log.warning("cave.loading = nominal: one quick-look path for all ore, not DEM element histories")
    products = cave_products(grid, primary, loading, material)
    contrast = cave_products(grid, primary, loading, CaveMaterial.from_config(cfg, xi=1.0))
    every = [0] * len(windows)  # the one nominal element in every window
    write_window_psds(
        outputs,
        grid,
        windows,
        {stage: products[stage][every] for stage in CAVE_STAGES},
        contrast["drawpoint"][every],
    )

    impact_j_kg, shear_j_kg = (float(e[0]) for e in specific_energies(loading, material))
    predicted_br = float(
        predicted_relative_breakage(loading.octahedral_stress_pa, loading.void_ratio, material.hardin)[0]
    )
    achieved_br = float(relative_breakage(grid, products["cave_shear"][0], products["drawpoint"][0]))
    if achieved_br < predicted_br - 1e-9:
        log.warning(
            "Hardin B_r %.4f predicted but the fractal limit (D = %.2f) allows only %.4f",
            predicted_br,
            material.fractal_dimension,
            achieved_br,
        )
    summary = {
        "source": "nominal quick look (config cave.nominal), the same for every window",
        "impact_specific_energy_j_per_kg": impact_j_kg,
        "impact_specific_energy_kwh_per_t": float(kwh_per_t_from_j_per_kg(impact_j_kg)),
        "shear_specific_energy_j_per_kg": shear_j_kg,
        "shear_specific_energy_kwh_per_t": float(kwh_per_t_from_j_per_kg(shear_j_kg)),
        "bulk_density_kg_m3": material.bulk_density_kg_m3,
        "octahedral_stress_pa": float(loading.octahedral_stress_pa[0]),
        "hardin_predicted_relative_breakage": predicted_br,
        "hardin_achieved_relative_breakage": achieved_br,
        "fractal_dimension": material.fractal_dimension,
    }
    write_json(outputs["energies"], summary)
    log.info("impact %.1f J/kg, shear %.1f J/kg", impact_j_kg, shear_j_kg)
    return summary


__all__ = [
    "batch_table",
    "cave_hybrid",
    "cave_nominal",
    "drawpoint_table",
    "window_loadings",
    "write_window_psds",
]
