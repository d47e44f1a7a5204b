# Local profile, picked up automatically by `snakemake` run from the repository root.
# `configfile` is the default mine; any --configfile on the command line replaces it (no merging).
configfile: [config/config.yaml]
cores: all
printshellcmds: true
keep-going: false
rerun-incomplete: true
latency-wait: 5
