"""The chosen settings of every study: per knob, the default's error and cost and the cheapest
setting within budget."""

import pandas as pd

from cavefrag.core.files import write_dataframe_csv
from cavefrag.core.logsetup import log_to
from cavefrag.studies.speed_accuracy import defaults_table

log = log_to(snakemake.log[0])
tables = {path.rsplit("/", 1)[-1].removesuffix(".csv"): pd.read_csv(path) for path in snakemake.input.tables}
defaults = defaults_table(tables, snakemake.params.labels)
log.info("defaults:\n%s", defaults.to_string())
write_dataframe_csv(snakemake.output.defaults, defaults)
