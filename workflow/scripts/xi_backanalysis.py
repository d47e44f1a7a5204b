"""Back-analysis of ξ against measured drawpoint PSDs (paper §4.1, Fig. 6): bounded least squares."""

import time

import numpy as np

from cavefrag.cave_plots import xi_backanalysis_chart
from cavefrag.comminution import psd
from cavefrag.hybrid.backanalysis import fit_xi
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.hybrid.prediction import DrawnSector
from cavefrag.hybrid.products import CaveMaterial
from cavefrag.logsetup import log_to
from cavefrag.tables import file_record, read_psd_csv, write_json

log = log_to(snakemake.log[0])
cfg = {"mine": snakemake.params.mine, "ore": snakemake.params.ore, "cave": snakemake.params.cave}
grid, primary = read_psd_csv(snakemake.input.primary)
sector = DrawnSector.from_files(
    snakemake.input.histories, snakemake.input.draw_log, grid, primary, cfg["mine"], cfg["cave"]
)
labels = [w.label for w in sector.windows]
windows = list(snakemake.params.measured_windows)
measured = [read_measured_psd(path) for path in snakemake.input.measured]
rows = [labels.index(label) for label in windows]
calls = 0


def predict(xi: float) -> np.ndarray:
    global calls
    calls += 1
    prediction = sector.predict(CaveMaterial.from_config(cfg, xi=xi))
    return psd.passing(prediction.sector["drawpoint"][rows])


start = time.perf_counter()
fit = fit_xi(predict, measured, grid.upper_m, bounds=tuple(snakemake.params.bounds))
elapsed = time.perf_counter() - start
result = fit.to_json()
synthetic = snakemake.params.synthetic
result.update(
    {
        "windows": windows,
        "measured_files": [file_record(path) for path in snakemake.input.measured],
        "measured_synthetic": [m.synthetic for m in measured],
        "generating_xi": synthetic["xi"] if synthetic and all(m.synthetic for m in measured) else None,
        "predictions": calls,
        "wall_time_s": elapsed,
    }
)
write_json(snakemake.output.fit, result)
xi_backanalysis_chart(result, snakemake.output.chart, generating_xi=result["generating_xi"])
log.info(
    "xi = %s, interval [%s, %s] (%s) after %d predictions in %.1f s",
    fit.xi,
    fit.interval_low,
    fit.interval_high,
    fit.message,
    calls,
    elapsed,
)
