"""Vertical sections of the sector (accumulated shear strain, max octahedral stress) and VTU files."""

import numpy as np

from cavefrag.cave.histories import iter_samples, read_element_table
from cavefrag.cave.sections import floor_section, section_rows
from cavefrag.cave.vtu import write_elements_vtu
from cavefrag.cave_plots import sector_section_chart
from cavefrag.logsetup import log_to

log = log_to(snakemake.log[0])
table = read_element_table(snakemake.input.histories)
last = None
for month, sample in iter_samples(snakemake.input.histories):
    last = (month, sample)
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
log.info("sections of %d elements at month %.3g; VTU of %d elements", int(slab.sum()), month, len(rows))
