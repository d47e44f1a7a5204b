"""A SYNTHETIC measured drawpoint sieving per window: the hybrid prediction at a stated ξ plus noise."""

from cavefrag.comminution import psd
from cavefrag.hybrid.backanalysis import synthetic_measured
from cavefrag.hybrid.measured import write_measured_psd
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.logsetup import log_to
from cavefrag.tables import read_psd_csv

log = log_to(snakemake.log[0])
cfg = {"mine": snakemake.params.mine, "ore": snakemake.params.ore, "cave": snakemake.params.cave}
spec = snakemake.params.synthetic
grid, primary = read_psd_csv(snakemake.input.primary)
sector = DrawnSector.from_files(
    snakemake.input.histories, snakemake.input.draw_log, grid, primary, cfg["mine"], cfg["cave"]
)
prediction = sector.predict(CaveMaterial.from_config(cfg, xi=spec["xi"]))
for k, window in enumerate(sector.windows):
    passing = psd.passing_at(grid, prediction.sector["drawpoint"][k], spec["sieves_m"])
    measured = synthetic_measured(
        passing,
        spec["sieves_m"],
        spec["noise_sd"],
        spec["seed"] + k,
        note=f"hybrid prediction of window {window.label} of mine {cfg['mine']['name']} at xi = {spec['xi']}",
    )
    write_measured_psd(snakemake.output[window.label], measured.sizes_m, measured.passing, measured.comments)
    log.info("synthetic sieving %s: xi = %g, noise sd %g", window.label, spec["xi"], spec["noise_sd"])
