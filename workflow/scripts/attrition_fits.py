"""Attrition fits of both shear-cell studies, ω̂ and ξ_B (paper §3.3)."""

from cavefrag.core.logsetup import log_to
from cavefrag.shear_cell.jobs import attrition_fits

log = log_to(snakemake.log[0])
attrition_fits(
    snakemake.input.histories,
    snakemake.input.lab,
    snakemake.params.studies,
    snakemake.params.normalisation,
    snakemake.params.lab_material,
    snakemake.params.ore,
    snakemake.params.config_hash,
    snakemake.output,
    log,
)
