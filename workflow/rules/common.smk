# Config validation and the names and paths every rule shares.
from cavefrag.config import validate_workflow_config
from cavefrag.config_checks import PRIMARY_STAGE
from cavefrag.hybrid.products import CAVE_STAGES

# The given --configfile(s) re-read strictly (UTF-8, no duplicate keys), validated with the same
# one-line messages as cavefrag.config.load_config (overlay `base:` chains and --config overrides
# applied the same way), schema defaults filled into `config` in place.
validate_workflow_config(config, workflow.configfiles, workflow.config_settings.config)

MINE = config["mine"]["name"]
RESULTS = f"results/{MINE}"  # a mine's outputs; the name comes from its own config file
LOGS = f"logs/{MINE}"
SHEAR_RESULTS = f"{RESULTS}/shear_cell"  # this mine's studies; the DEM runs are shared by hash
CIRCUIT_STAGES = [device["name"] for device in config["circuit"]["devices"]]
STAGES = [PRIMARY_STAGE, *CAVE_STAGES, *CIRCUIT_STAGES]


def psd_csv(stage):
    return f"{RESULTS}/psd/{stage}.csv"


def without(section, *keys):
    """A config section minus keys the rule does not use (so editing them re-runs nothing)."""
    return {k: v for k, v in config[section].items() if k not in keys}


def all_outputs():
    return [
        *[psd_csv(stage) for stage in STAGES],
        psd_csv("sag_feed"),
        f"{RESULTS}/charts/cave_to_mill.png",
        f"{RESULTS}/summary.json",
        f"{RESULTS}/config_used.yaml",
        *SHEAR_OUTPUTS,
    ]


SHEAR_OUTPUTS = [
    f"{SHEAR_RESULTS}/attrition_fits.csv",
    f"{SHEAR_RESULTS}/xi_b.json",
    f"{SHEAR_RESULTS}/attrition_vs_strain.png",
    f"{SHEAR_RESULTS}/stress_study.png",
]
