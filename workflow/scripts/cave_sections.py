"""Vertical sections of the sector (accumulated shear strain, max octahedral stress) and VTU files."""

import numpy as np

from cavefrag.cave.history_file import iter_samples, read_element_table
from cavefrag.cave.sections import floor_section, section_rows
from cavefrag.cave.vtu import write_elements_vtu
from cavefrag.cave.zones import ZONES
from cavefrag.charts.sections import sector_section_chart
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
table = read_element_table(snakemake.input.histories)
last = zoned = None
for month, sample in iter_samples(snakemake.input.histories):
    last = (month, sample)
    if np.mean(sample["zone"] >= 0) > 0.5:  # a sample that closes a strain interval: its zones
        zoned = (month, sample)
if zoned is None:
    raise ValueError(f"{snakemake.input.histories}: no sample closes a strain interval (no flow zones)")
month, sample = last
index = {int(i): k for k, i in enumerate(table["id"])}
rows = np.array([index[int(i)] for i in sample["id"]])
positions = np.column_stack([sample["x_m"], sample["y_m"], sample["z_m"]])
values = {
    "shear_strain": table["gamma"][rows],
    "stress_gamma_pa": table["stress_gamma_pa"][rows],
    "max_octahedral_stress_pa": table["max_mean_stress_pa"][rows],
    "mean_stress_pa": sample["mean_stress_pa"],
    "entry_month": table["entry_month"][rows],
    "months_shearing": table["months_shearing"][rows],
    "months_stagnant": table["months_stagnant"][rows],
}
radius = table["radius_m"][rows]
write_elements_vtu(snakemake.output.vtu, positions, radius, values)
geometry = snakemake.params.geometry
slab = section_rows(positions, geometry)
outline = floor_section(geometry)
title = f"{snakemake.params.description}: section through the drawpoints after {month:.3g} months"
sector_section_chart(
    positions[slab, 0],
    positions[slab, 2],
    radius[slab],
    values["shear_strain"][slab],
    snakemake.output.strain,
    label="accumulated shear strain Γ",
    unit="-",
    log=True,
    outline=outline,
    title=title,
)
sector_section_chart(
    positions[slab, 0],
    positions[slab, 2],
    radius[slab],
    values["max_octahedral_stress_pa"][slab] / 1e6,
    snakemake.output.stress,
    label="max octahedral stress σ_oct",
    unit="MPa",
    outline=outline,
    title=title,
)
zone_month, zone_sample = zoned
zone_positions = np.column_stack([zone_sample["x_m"], zone_sample["y_m"], zone_sample["z_m"]])
zone_slab = section_rows(zone_positions, geometry) & (zone_sample["zone"] >= 0)
zone_radius = table["radius_m"][np.array([index[int(i)] for i in zone_sample["id"]])]
codes = zone_sample["zone"][zone_slab]
shares = ", ".join(f"{name} {np.mean(codes == k):.0%}" for k, name in enumerate(ZONES))
sector_section_chart(
    zone_positions[zone_slab, 0],
    zone_positions[zone_slab, 2],
    zone_radius[zone_slab],
    codes.astype(float),
    snakemake.output.zones,
    label="flow zone over the last strain interval",
    unit="",
    outline=outline,
    title=f"{snakemake.params.description}: flow zones up to month {zone_month:.3g} ({shares})",
    categories=ZONES,
)
log.info("flow zones in the section up to month %.3g: %s", zone_month, shares)
log.info("sections of %d elements at month %.3g; VTU of %d elements", int(slab.sum()), month, len(rows))
