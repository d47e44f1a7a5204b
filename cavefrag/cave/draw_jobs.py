"""What each cave rule that reads a finished draw does, given its inputs, params and outputs: the element
histories and draw log (``cave_histories``), the resolution block (``cave_resolution``) and the sections'
samples and VTU (``cave_sections``), with their log lines and the files each writes. The charts of these
rules are drawn by :mod:`cavefrag.charts` from what these functions return; the DEM runs are in
:mod:`cavefrag.cave.jobs`.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pandas as pd
from numpy.typing import NDArray

from cavefrag.cave.draw_log import DrawLog, write_draw_log
from cavefrag.cave.elements import build_histories, inertial_numbers
from cavefrag.cave.energy_check import shear_work_against_gravity
from cavefrag.cave.history_file import iter_samples, read_element_table
from cavefrag.cave.resolution import compression_by_zone, resolution_block, stagnant_share
from cavefrag.cave.setup import CaveSetup
from cavefrag.cave.vtu import write_elements_vtu
from cavefrag.cave.zones import ZONES, ZoneThresholds
from cavefrag.comminution import psd
from cavefrag.comminution.compression import HardinParameters, void_ratio_from_porosity
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.files import write_json

# -- cave_histories ----------------------------------------------------------------------------------


def histories_summary(
    setup: CaveSetup,
    draw: Mapping[str, Any],
    draw_log: DrawLog,
    table: Mapping[str, NDArray],
    steps: list[int],
    inertial: Mapping[str, float],
    solid_fraction: float,
) -> dict[str, Any]:
    """``histories.json``: frames, elements sampled and drawn (each drawn once, every one sampled), the
    mass drawn by the log and by LIGGGHTS (``draw`` = ``draw.json``), the shearing elements' inertial
    numbers, the timestep against the critical ones, the draw's speed and the energy bound
    (:func:`cavefrag.cave.energy_check.shear_work_against_gravity` over the drawn elements)."""
    ids = set(table["id"].tolist())
    drawn_ids = draw_log.table["id"].tolist()
    return {
        "frames": len(steps),
        "elements_sampled": len(ids),
        "elements_drawn": len(drawn_ids),
        "drawn_ids_unique": len(set(drawn_ids)) == len(drawn_ids),
        "drawn_ids_in_histories": all(i in ids for i in drawn_ids),
        "drawn_kg": draw_log.total_kg,
        "drawn_kg_liggghts": draw["drawn_kg_liggghts"],
        "inertial_number_shearing": dict(inertial),
        "timestep_s": setup.timestep_s,
        "timestep_fraction_of_critical": {k: setup.timestep_s / v for k, v in setup.time_limits_s().items()},
        "atom_steps_per_s": draw["atom_steps_per_s"],
        "draw_wall_time_s": draw["wall_time_s"],
        "energy_bound": shear_work_against_gravity(table, solid_fraction, np.isin(table["id"], drawn_ids)),
    }


def histories_job(
    settle: Mapping[str, Any],
    draw: Mapping[str, Any],
    zones: Mapping[str, Any],
    config_hash: str,
    draw_summary: str | Path,
    histories: str | Path,
    draw_log: str | Path,
    summary: str | Path,
    log: logging.Logger,
) -> dict[str, Any]:
    """Rule ``cave_histories``: stream the frames of the draw beside ``draw_summary`` (``draw.json``) into
    ``histories`` (HDF5), write the draw log (CSV) and :func:`histories_summary` to ``summary``.

    ``zones`` is the rule's zones params: the thresholds, ``strain_neighbours`` and
    ``strain_interval_months``."""
    setup = CaveSetup.from_config(settle, draw)
    thresholds = ZoneThresholds(zones["shear_rate_per_month"], zones["speed_m_per_month"])
    draw_record = json.loads(Path(draw_summary).read_text())
    log_table, table, steps = build_histories(
        setup,
        Path(draw_summary).parent,
        histories,
        thresholds,
        zones["strain_neighbours"],
        config_hash,
        strain_interval_months=zones["strain_interval_months"],
    )
    write_draw_log(draw_log, log_table)
    inertial = inertial_numbers(histories, steps, setup, thresholds)
    with h5py.File(histories, "r") as h5:
        solid_fraction = float(h5.attrs["solid_fraction"])
    record = histories_summary(setup, draw_record, log_table, table, steps, inertial, solid_fraction)
    log.info("histories: %s", record)
    write_json(summary, record)
    return record


# -- cave_resolution ---------------------------------------------------------------------------------


def zone_months(source: Mapping[str, Any]) -> dict[str, NDArray]:
    """``months_<zone>`` of every flow zone of an element table or drawn-element frame, as arrays."""
    return {f"months_{z}": np.asarray(source[f"months_{z}"]) for z in ZONES}


def compression_block(
    sources: Mapping[str, Mapping[str, Any]], bulk_porosity: float, hardin: Mapping[str, Any]
) -> dict[str, dict[str, Any]]:
    """:func:`cavefrag.cave.resolution.compression_by_zone` of each source (name → element table or
    drawn-element frame: ``mass_kg``, ``months_<zone>``, ``max_interval_mean_stress_pa``, negative
    stresses read as 0), at the bulk void ratio and ``hardin`` (the ore's Hardin params)."""
    void_ratio = void_ratio_from_porosity(bulk_porosity)
    parameters = HardinParameters.from_config(hardin)
    return {
        name: compression_by_zone(
            np.asarray(source["mass_kg"]),
            zone_months(source),
            np.maximum(np.asarray(source["max_interval_mean_stress_pa"]), 0.0),
            void_ratio,
            parameters,
        )
        for name, source in sources.items()
    }


def log_resolution(log: logging.Logger, block: Mapping[str, Any]) -> None:
    """The resolution block's compression, IMZ widths, stagnant share and spacings; its warnings."""
    log.info("compression by zone (drawn; every element of the sector): %s", block["compression"])
    for row in block["imz_width"]:
        log.info(
            "IMZ width %g m above the apex: DEM %g m, rule %g m (element d) and %g m (mine d50): "
            "ratio %g and %g",
            row["height_above_apex_m"],
            row["dem_m"],
            row["rule_element_m"],
            row["rule_d50_m"],
            row["ratio_to_rule_element"],
            row["ratio_to_rule_d50"],
        )
    log.info(
        "stagnant share %.3f (stagnant zones: %s); resolvable spacing %g m, layout %g m",
        block["stagnant_share"],
        block["stagnant_zones"],
        block["resolvable_spacing_m"],
        block["spacing_m"],
    )
    for warning in block["warnings"]:
        log.warning("resolution: %s", warning)


def resolution_job(
    calibration: str | Path,
    histories: str | Path,
    primary: str | Path,
    drawn: str | Path,
    settle: Mapping[str, Any],
    hardin: Mapping[str, Any],
    bulk_porosity: float,
    resolution: str | Path,
    log: logging.Logger,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Rule ``cave_resolution``: the resolution block (:func:`cavefrag.cave.resolution.resolution_block`)
    of the isolated-draw ``calibration`` for this mine's layout, primary PSD and draw (``histories``),
    with the :func:`compression_block` of the ``drawn`` elements (CSV) and of every element of the
    sector; logs it and writes it to ``resolution``. Returns (calibration, block) for the IMZ chart."""
    measured = json.loads(Path(calibration).read_text())
    setup = CaveSetup.from_config(settle)
    g = setup.geometry
    elements = read_element_table(histories)
    grid, primary_psd = read_psd_csv(primary)
    block = resolution_block(
        measured,
        spacing_m=min(g.spacing_x_m, g.spacing_y_m),
        boundary=setup.boundary,
        element_radius_m=setup.element_radius_m,
        dem_opening_m=g.opening_m,
        mine_opening_m=setup.mine_opening_m,
        primary_d50_m=psd.summary_statistics(grid, primary_psd)["p50_m"],
        stagnant=stagnant_share(elements["mass_kg"], zone_months(elements)),
    )
    # the drawn product, and every element that was in the sector (drawn or not)
    block["compression"] = compression_block(
        {"drawn": pd.read_csv(drawn), "sector": elements}, bulk_porosity, hardin
    )
    log_resolution(log, block)
    write_json(resolution, block)
    return measured, block


# -- cave_sections -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Snapshot:
    """The elements of one sample of the histories: its month, their centres (n, 3) and radii (m), and
    values per element (name → (n,) array)."""

    month: float
    positions_m: NDArray[np.float64]
    radius_m: NDArray[np.float64]
    values: Mapping[str, NDArray]


def is_zoned(sample: Mapping[str, NDArray]) -> bool:
    """Whether a sample closes a strain interval: most of its elements have a flow zone (code ≥ 0)."""
    return bool(np.mean(sample["zone"] >= 0) > 0.5)


def section_snapshots(histories: str | Path) -> tuple[Snapshot, Snapshot]:
    """The last sample of ``histories`` with each element's accumulated values (Γ, ∫p dΓ, max σ_oct,
    entry and zone months) and its mean stress, and the last sample that closes a strain interval with
    its flow-zone codes (``zone``, −1 where none). ValueError when no sample closes one."""
    table = read_element_table(histories)
    last = zoned = None
    for month, sample in iter_samples(histories):
        last = (month, sample)
        if is_zoned(sample):
            zoned = (month, sample)
    if zoned is None:
        raise ValueError(f"{histories}: no sample closes a strain interval (no flow zones)")
    assert last is not None
    index = {int(i): k for k, i in enumerate(table["id"])}

    def rows_of(sample: Mapping[str, NDArray]) -> NDArray[np.intp]:
        return np.array([index[int(i)] for i in sample["id"]])

    def centres(sample: Mapping[str, NDArray]) -> NDArray[np.float64]:
        return np.column_stack([sample["x_m"], sample["y_m"], sample["z_m"]])

    (month, sample), (zone_month, zone_sample) = last, zoned
    rows = rows_of(sample)
    accumulated = {
        "shear_strain": table["gamma"][rows],
        "stress_gamma_pa": table["stress_gamma_pa"][rows],
        "max_octahedral_stress_pa": table["max_mean_stress_pa"][rows],
        "mean_stress_pa": sample["mean_stress_pa"],
        "entry_month": table["entry_month"][rows],
        "months_shearing": table["months_shearing"][rows],
        "months_stagnant": table["months_stagnant"][rows],
    }
    zone_radius = table["radius_m"][rows_of(zone_sample)]
    return (
        Snapshot(month, centres(sample), table["radius_m"][rows], accumulated),
        Snapshot(zone_month, centres(zone_sample), zone_radius, {"zone": zone_sample["zone"]}),
    )


def sections_job(histories: str | Path, vtu: str | Path) -> tuple[Snapshot, Snapshot]:
    """Rule ``cave_sections``, its data: :func:`section_snapshots` of ``histories``, the last one written
    as the ``vtu`` file of the elements with their values; returns both for the section charts
    (:func:`cavefrag.charts.sections.section_charts`)."""
    last, zoned = section_snapshots(histories)
    write_elements_vtu(vtu, last.positions_m, last.radius_m, dict(last.values))
    return last, zoned
