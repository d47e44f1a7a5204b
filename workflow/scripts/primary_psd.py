"""Primary PSD on the configured sieve series."""

from cavefrag.comminution.psd import grid_from_config, primary_from_config
from cavefrag.comminution.psd_table import write_psd_csv
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
grid = grid_from_config(snakemake.params.size_classes)
primary = primary_from_config(snakemake.params.primary_psd, grid)
log.info("primary PSD: %s on %d size classes", snakemake.params.primary_psd["model"], grid.n)
write_psd_csv(snakemake.output.psd, grid, primary)
