"""Shear-cell speed against accuracy: ω̂, slip work and heterogeneity of every setting against its
knob's reference run; the table (CSV) and the chart."""

from cavefrag.core.logsetup import log_to
from cavefrag.studies.jobs import speed_accuracy_shear

log = log_to(snakemake.log[0])
speed_accuracy_shear(
    snakemake.params.settings,
    snakemake.input.histories,
    snakemake.params.hashes,
    snakemake.input.compact_benchmarks,
    snakemake.input.shear_benchmarks,
    snakemake.params.xi,
    snakemake.params.kn_scale_n_per_m,
    snakemake.params.normalisation,
    snakemake.params.budget,
    snakemake.output,
    log,
)
