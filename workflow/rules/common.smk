# Config validation, the settings every rule shares, the DEM runs keyed by hash and each rule's params
# (the paths: workflow/rules/paths.smk).
from cavefrag.cave.isolated_draw import isolated_draw_params
from cavefrag.cave.keys import CaveDemKeys, deck_fingerprint
from cavefrag.cave.setup import CaveSetup
from cavefrag.config import validate_workflow_config
from cavefrag.core.hashing import config_hash
from cavefrag.core.stages import CAVE_STAGES, PRIMARY_STAGE, SAG_FEED_STAGE
from cavefrag.hybrid.checks import fit_with_keys, measured_campaigns
from cavefrag.hybrid.rule_params import hybrid_params
from cavefrag.hybrid.windows import reporting_windows
from cavefrag.shear_cell.runs import expected_read_memory_mb
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params
from cavefrag.studies.rule_params import backanalysis_params, model_params
from cavefrag.studies.settings import study_settings
from cavefrag.studies.uncertainty.inputs import active_inputs

# The given --configfile(s) re-read strictly (UTF-8, no duplicate keys), validated with the same
# one-line messages as cavefrag.config.load_config (overlay `base:` chains and --config overrides
# applied the same way), schema defaults filled into `config` in place.
validate_workflow_config(config, workflow.configfiles, workflow.config_settings.config)

MINE = config["mine"]["name"]
CIRCUIT_STAGES = [device["name"] for device in config["circuit"]["devices"]]
WINDOWS = [w.label for w in reporting_windows(config["mine"]["report_months"])]
DEM_CAVE = config["cave"]["loading"] == "dem"
MEASURED = config["measured"]
SYNTHETIC = MEASURED.get("synthetic") if not MEASURED["drawpoint"] else None
CAMPAIGNS = measured_campaigns(MEASURED)  # (window, file) of each sieving
MEASURED_WINDOWS = [c[0] for c in CAMPAIGNS] or (WINDOWS if SYNTHETIC else [])


wildcard_constraints:
    window=r"[0-9]{2}(p[0-9])?-[0-9]{2}(p[0-9])?mo",
    shear_hash="[0-9a-f]+",
    settle_hash="[0-9a-f]+",
    draw_hash="[0-9a-f]+",
    histories_hash="[0-9a-f]+",


def without(section, *keys):
    """A config section minus keys the rule does not use (so editing them re-runs nothing)."""
    return {k: v for k, v in config[section].items() if k not in keys}


# ==== The hash-keyed DEM runs (shear_cell.smk and cave.smk hold one rule per stage; the studies reuse them) ====
# Each run's params are exactly what it reads: this mine's runs, and every setting of the
# speed-against-accuracy study looked up by the hash in its path (the paths: workflow/rules/paths.smk).
# exactly what the shear-cell DEM rules read; their results are keyed by its hash
SHEAR_DEM = dem_params(config)
SHEAR_HASH = config_hash(SHEAR_DEM)
# The cave sector DEM: settle, draw and histories keyed by hashes of exactly what each reads.
CAVE_KEYS = CaveDemKeys.from_config(config)
CAVE_SETTLE = CAVE_KEYS.settle  # exactly what the settle reads
SETTLE_HASH, DRAW_HASH, HISTORIES_HASH = (
    CAVE_KEYS.settle_hash,
    CAVE_KEYS.draw_hash,
    CAVE_KEYS.histories_hash,
)
# The isolated-draw calibration of the same elements and contacts (IMZ width, cavefrag.cave.isolated_draw).
ISOLATED = isolated_draw_params(config)
IMZ_HASH = config_hash({"values": ISOLATED, "deck": deck_fingerprint()})

# Speed against accuracy (workflow/rules/studies.smk): every setting of each study
# (cavefrag.studies.settings) and the hashes that key its DEM runs.
SA = config["speed_accuracy"]
SA_SHEAR = study_settings(config, "shear_cell")
SA_SHEAR_DEM = {
    config_hash(dem_params(s.config)): dem_params(s.config) for s in SA_SHEAR
}
SA_SHEAR_HASHES = [config_hash(dem_params(s.config)) for s in SA_SHEAR]
SA_SIGMA = f"{round(SA['shear_cell']['sigma_n_pa']):d}"
SA_CAVE = study_settings(config, "cave")
SA_CAVE_KEYS = [CaveDemKeys.from_config(s.config) for s in SA_CAVE]

SA_CAVE_PARAMS = {  # hash -> what that rule reads
    **{k.settle_hash: {"settle": k.settle} for k in SA_CAVE_KEYS},
    **{k.draw_hash: {"settle": k.settle, "draw": k.draw} for k in SA_CAVE_KEYS},
    **{
        k.histories_hash: {"settle": k.settle, "draw": k.draw, "zones": k.zones}
        for k in SA_CAVE_KEYS
    },
}


def sa_shear_memory_mb(wildcards):
    """Memory of a study shear run: the streaming reader's peak (cavefrag.shear_cell.runs.expected_read_memory_mb)."""
    return round(
        500
        + expected_read_memory_mb(
            ShearCellSetup.from_config(SA_SHEAR_DEM[wildcards.shear_hash])
        )
    )


# ==== What the hybrid stages, the uncertainty study and the back-analysis read ======================
# each rule only the keys it reads (cavefrag.hybrid.rule_params, cavefrag.studies.rule_params)
HYBRID_PARAMS = hybrid_params(config, dem=True)  # from the DEM element histories
# along the nominal path (cave.loading: nominal)
NOMINAL_PARAMS = hybrid_params(config, dem=False)
XI_FROM_SHEAR_CELL = config["cave"]["shear_efficiency_xi"] == "from_shear_cell"
UNCERTAINTY = config["uncertainty"]
# what the sampled model of the uncertainty study and of the back-analysis reads (cave.nominal
# only for a nominal cave; cavefrag.studies.uncertainty.study.model_config turns it back into a config)
MODEL_PARAMS = model_params(config)
BACKANALYSIS_PARAMS = backanalysis_params(config)
UNCERTAIN = bool(active_inputs(config))
XI_DISTRIBUTION = (
    active_inputs(config).get("cave.shear_efficiency_xi", {}).get("distribution")
)


# ==== MPI launch of the LIGGGHTS rules (issue 8 item 4) ===========================================
# The ONE place the LIGGGHTS rules get their MPI ranks: every rule that runs LIGGGHTS has
#     threads: LIGGGHTS_RANKS["<scene>"]
#     resources: **mpi_resources("<scene>")        (tasks = ranks, mpi = launcher)
# with the scene's ranks from the mine config (shear_cell.ranks, cave.dem.ranks). Locally the
# launcher is mpirun and the ranks are the threads Snakemake grants (capped by --cores);
# profiles/slurm sets mpi = srun per rule and the ranks are then the `tasks` of the SLURM allocation
# (cavefrag.liggghts.runner.job_launch). A 1-rank run has no `mpi` resource: LIGGGHTS runs without
# a launcher, and the SLURM plugin submits it as a plain job (it refuses MPI jobs of 1 task).
LIGGGHTS_RANKS = {
    "shear_cell": config["shear_cell"]["ranks"],
    "cave": config["cave"]["dem"]["ranks"],
}
MPI_LAUNCHER = "mpirun"  # the local default; profiles/slurm overrides `mpi` per rule
# The cave settle and draw are the longest chain of a run: they start first, and the shear-cell
# runs fill the other cores meanwhile (with cave.dem.ranks 1 on 2 cores, both cores stay busy).
CAVE_DEM_PRIORITY = 10


def mpi_resources(scene):
    """The `resources` of the LIGGGHTS rules of `scene` (shear_cell or cave), i.e. tasks = its
    ranks and mpi = the launcher (only when ranks > 1)."""
    ranks = LIGGGHTS_RANKS[scene]
    return {"tasks": ranks, "mpi": MPI_LAUNCHER} if ranks > 1 else {"tasks": ranks}
