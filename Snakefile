# cavefrag: cave back to mill.
#   snakemake --cores N                                   the default mine (config/config.yaml, set
#                                                         by profiles/default)
#   snakemake --cores N --configfile config/mines/<m>.yaml   another mine, on its own
#   snakemake --cores N --configfile config/config.yaml config/ci.yaml   an explicit overlay
# There is no `configfile:` directive: a mine file is never merged silently with another one.
from snakemake.utils import min_version

min_version("8.0")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/paths.smk"
include: "workflow/rules/comminution.smk"
include: "workflow/rules/cave.smk"
include: "workflow/rules/shear_cell.smk"
include: "workflow/rules/reports.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/uncertainty.smk"


rule all:
    default_target: True
    input:
        all_outputs(),
