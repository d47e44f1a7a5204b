"""The validated config every rule of this run saw (the given file(s) plus schema defaults)."""

from cavefrag.core.files import write_yaml
from cavefrag.core.logsetup import log_to

log = log_to(snakemake.log[0])
write_yaml(snakemake.output.config, snakemake.params.config)
log.info("config of mine %r written", snakemake.params.config["mine"]["name"])
