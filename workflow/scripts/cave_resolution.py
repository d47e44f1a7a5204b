"""What the cave DEM resolves of the mine's layout (IMZ width against the field rule, stagnant zones),
the `resolution` block of summary.json, and the IMZ-width chart."""

from cavefrag.cave.draw_jobs import resolution_job
from cavefrag.charts.imz import imz_width_chart
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
calibration, block = resolution_job(
    snakemake.input.calibration,
    snakemake.input.histories,
    snakemake.input.primary,
    snakemake.input.drawn,
    snakemake.params.settle,
    snakemake.params.hardin,
    snakemake.params.bulk_porosity,
    snakemake.output.resolution,
    log,
)
imz_width_chart(calibration, block, snakemake.output.chart)
