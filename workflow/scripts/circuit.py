"""Handling circuit from the drawpoint to the SAG feed; one PSD per device."""

from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.circuit import build_flowsheet, run_flowsheet
from cavefrag.comminution.psd_table import read_psd_csv, write_psd_csv
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
grid, drawpoint = read_psd_csv(snakemake.input.drawpoint)
devices = build_flowsheet(snakemake.params.devices, OreBreakage.from_config(snakemake.params.ore))
products = run_flowsheet(grid, drawpoint, devices)
for (name, product), path in zip(products, snakemake.output.stages, strict=True):
    log.info("%s -> %s", name, path)
    write_psd_csv(path, grid, product)
write_psd_csv(snakemake.output.sag_feed, grid, products[-1][1])
