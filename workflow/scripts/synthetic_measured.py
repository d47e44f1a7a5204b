"""A SYNTHETIC measured drawpoint sieving per window: the hybrid prediction at a stated ξ plus noise,
made with the discrepancies the config names (a biased primary, resampled elements, correlated noise)."""

from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.measured import write_measured_psd
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.rule_params import hybrid_config
from cavefrag.hybrid.synthetic import synthetic_sieving

log = log_to(snakemake.log[0])
cfg = hybrid_config(snakemake.params.mine, snakemake.params.ore, snakemake.params.cave)
grid, primary = read_psd_csv(snakemake.input.primary)
sector = DrawnSector.from_files(
    snakemake.input.histories, snakemake.input.draw_log, grid, primary, cfg["mine"], cfg["cave"]
)
for window, measured in synthetic_sieving(
    sector, cfg, snakemake.params.primary_psd, snakemake.params.synthetic
):
    write_measured_psd(snakemake.output[window], measured.sizes_m, measured.passing, measured.comments)
    log.info("synthetic sieving %s: %s", window, measured.comments[0])
