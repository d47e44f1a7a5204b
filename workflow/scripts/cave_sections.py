"""Vertical sections of the sector (accumulated shear strain, max octahedral stress) and VTU files."""

from cavefrag.cave.draw_jobs import sections_job
from cavefrag.charts.sections import section_charts
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
last, zoned = sections_job(snakemake.input.histories, snakemake.output.vtu)
section_charts(
    last,
    zoned,
    snakemake.params.geometry,
    snakemake.params.description,
    strain=snakemake.output.strain,
    stress=snakemake.output.stress,
    zones=snakemake.output.zones,
    log=log,
)
