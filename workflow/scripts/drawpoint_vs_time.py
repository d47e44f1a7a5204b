"""Fig.-6-like chart: primary PSD, each window's drawpoint PSD, measured sieving and the ξ = 1 curves."""

from cavefrag.charts.psd import Bands, drawpoint_vs_time_chart
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.logsetup import log_to
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.studies.uncertainty.study import band_label, read_bands

log = log_to(snakemake.log[0])
grid, primary = read_psd_csv(snakemake.input.primary)
labels = snakemake.params.windows
windows = [
    (f"drawpoint {label}", psd.passing(read_psd_csv(path)[1]))
    for label, path in zip(labels, snakemake.input.drawpoint, strict=True)
]
contrast = [
    (f"ξ = 1, {label}", psd.passing(read_psd_csv(path)[1]))
    for label, path in zip(labels, snakemake.input.xi1, strict=True)
]
measured = []
for label, path in zip(snakemake.params.measured_windows, snakemake.input.measured, strict=True):
    data = read_measured_psd(path)
    measured.append((f"{'synthetic ' if data.synthetic else ''}measured {label}", data.sizes_m, data.passing))
bands = primary_band = None
if snakemake.input.get("bands"):
    sampled = read_bands(snakemake.input.bands, grid.upper_m)
    bands = Bands(
        [sampled[label, "drawpoint"] for label in labels], band_label(snakemake.params.band_samples)
    )
    primary_band = sampled[labels[0], "primary"]
drawpoint_vs_time_chart(
    grid.upper_m,
    psd.passing(primary),
    windows,
    snakemake.output.chart,
    measured=measured,
    contrast=contrast,
    bands=bands,
    primary_band=primary_band,
    title=f"{snakemake.params.description}: drawpoint PSD vs draw time",
)
log.info("charted %d windows, %d measured sets", len(windows), len(measured))
