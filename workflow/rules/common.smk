# Config validation and the names and paths every rule shares.
from cavefrag.cave.isolated_draw import isolated_draw_params
from cavefrag.cave.keys import CaveDemKeys, deck_fingerprint
from cavefrag.cave.setup import CaveSetup
from cavefrag.core.hashing import config_hash
from cavefrag.config import validate_workflow_config
from cavefrag.core.stages import PRIMARY_STAGE, SAG_FEED_STAGE
from cavefrag.hybrid.checks import fit_with_keys, measured_campaigns
from cavefrag.core.stages import CAVE_STAGES
from cavefrag.hybrid.windows import reporting_windows
from cavefrag.shear_cell.runs import expected_read_memory_mb
from cavefrag.shear_cell.setup import ShearCellSetup, dem_params
from cavefrag.studies.settings import study_settings
from cavefrag.studies.uncertainty.inputs import active_inputs

# The given --configfile(s) re-read strictly (UTF-8, no duplicate keys), validated with the same
# one-line messages as cavefrag.config.load_config (overlay `base:` chains and --config overrides
# applied the same way), schema defaults filled into `config` in place.
validate_workflow_config(config, workflow.configfiles, workflow.config_settings.config)

MINE = config["mine"]["name"]
RESULTS = f"results/{MINE}"  # a mine's outputs; the name comes from its own config file
LOGS = f"logs/{MINE}"
SHEAR_RESULTS = f"{RESULTS}/shear_cell"  # this mine's studies; the DEM runs are shared by hash
CIRCUIT_STAGES = [device["name"] for device in config["circuit"]["devices"]]
WINDOWS = [w.label for w in reporting_windows(config["mine"]["report_months"])]
DEM_CAVE = config["cave"]["loading"] == "dem"
MEASURED = config["measured"]
SYNTHETIC = MEASURED.get("synthetic") if not MEASURED["drawpoint"] else None
CAMPAIGNS = measured_campaigns(MEASURED)  # (window, file) of each sieving
MEASURED_WINDOWS = [c[0] for c in CAMPAIGNS] or (WINDOWS if SYNTHETIC else [])

wildcard_constraints:
    window=r"[0-9]{2}(p[0-9])?-[0-9]{2}(p[0-9])?mo",


def psd_csv(stage, window=None):
    """A stage's PSD CSV: primary has none; every later stage has one per reporting window."""
    return f"{RESULTS}/psd/{stage}.csv" if window is None else f"{RESULTS}/psd/{stage}_{window}.csv"


def measured_files():
    """The measured drawpoint sieving per measured window: the config's files, or the synthetic set."""
    if CAMPAIGNS:
        return [c[1] for c in CAMPAIGNS]
    return [f"{RESULTS}/measured/synthetic_drawpoint_{w}.csv" for w in MEASURED_WINDOWS]


def without(section, *keys):
    """A config section minus keys the rule does not use (so editing them re-runs nothing)."""
    return {k: v for k, v in config[section].items() if k not in keys}


def all_outputs():
    return [
        psd_csv(PRIMARY_STAGE),
        *[psd_csv(stage, w) for stage in [*CAVE_STAGES, *CIRCUIT_STAGES, SAG_FEED_STAGE] for w in WINDOWS],
        f"{RESULTS}/charts/cave_to_mill.png",
        f"{RESULTS}/charts/drawpoint_vs_time.png",
        f"{RESULTS}/summary.json",
        f"{RESULTS}/config_used.yaml",
        *SHEAR_OUTPUTS,
        *(CAVE_OUTPUTS if DEM_CAVE else []),
        *([f"{RESULTS}/xi_backanalysis.json", f"{RESULTS}/charts/xi_backanalysis.png"]
          if DEM_CAVE and MEASURED_WINDOWS else []),
        *(UNCERTAINTY_OUTPUTS if UNCERTAIN else []),
    ]


SHEAR_OUTPUTS = [
    f"{SHEAR_RESULTS}/attrition_fits.csv",
    f"{SHEAR_RESULTS}/xi_b.json",
    f"{SHEAR_RESULTS}/attrition_vs_strain.png",
    f"{SHEAR_RESULTS}/stress_study.png",
]
CAVE_OUTPUTS = [
    f"{RESULTS}/charts/section_shear_strain.png",
    f"{RESULTS}/charts/section_octahedral_stress.png",
    f"{RESULTS}/charts/section_flow_zones.png",
    f"{RESULTS}/vtu/elements_end_of_draw.vtu",
    f"{RESULTS}/cave/drawn_elements.csv",
    f"{RESULTS}/cave/resolution.json",
    f"{RESULTS}/charts/imz_width.png",
]


# The cave sector DEM: settle, draw and histories keyed by hashes of exactly what each reads.
CAVE_KEYS = CaveDemKeys.from_config(config)
CAVE_SETTLE = CAVE_KEYS.settle  # exactly what the settle reads
CAVE_DRAW = CAVE_KEYS.draw  # what the draw reads besides
CAVE_ZONES = CAVE_KEYS.zones
SETTLE_HASH, DRAW_HASH, HISTORIES_HASH = CAVE_KEYS.settle_hash, CAVE_KEYS.draw_hash, CAVE_KEYS.histories_hash
SETTLE_DIR = f"results/cave/settle_{SETTLE_HASH}"
DRAW_DIR = f"{SETTLE_DIR}/draw_{DRAW_HASH}"
HISTORIES_DIR = f"{DRAW_DIR}/histories_{HISTORIES_HASH}"
CAVE_LOGS = f"logs/cave/settle_{SETTLE_HASH}"
# The isolated-draw calibration of the same elements and contacts (IMZ width, cavefrag.cave.isolated_draw).
ISOLATED = isolated_draw_params(config)
IMZ_HASH = config_hash({"values": ISOLATED, "deck": deck_fingerprint()})
IMZ_DIR = f"results/cave/imz_{IMZ_HASH}"
HYBRID_PARAMS = {
    "mine": {k: config["mine"][k] for k in ("name", "rock_density_kg_m3", "bulk_porosity", "report_months")},
    "ore": config["ore"],
    "cave": {
        k: config["cave"][k] for k in ("shear_efficiency_xi", "air_gap_m", "air_gap_table", "nominal", "energy_bins")
    },
}
XI_FROM_SHEAR_CELL = config["cave"]["shear_efficiency_xi"] == "from_shear_cell"


def hybrid_outputs():
    return {
        **{f"{stage}_{w}": psd_csv(stage, w) for stage in CAVE_STAGES for w in WINDOWS},
        **{f"xi1_{w}": psd_csv("drawpoint_xi1", w) for w in WINDOWS},
    }


def xi_b_input(wildcards):
    return {"xi_b": f"{SHEAR_RESULTS}/xi_b.json"} if XI_FROM_SHEAR_CELL else {}


# ==== Uncertainty bands and sensitivity (workflow/rules/uncertainty.smk) ==========================
UNCERTAINTY = config["uncertainty"]
# what the sampled model of the uncertainty study and of the back-analysis reads
# (cavefrag.studies.uncertainty.study.model_config turns it back into a config)
MODEL_PARAMS = {
    **HYBRID_PARAMS,
    "cave_extra": {k: config["cave"][k] for k in ("loading", "oversize_m")},
    "primary_psd": config["primary_psd"],
    "size_classes": config["size_classes"],
    "circuit": config["circuit"],
    "uncertainty": UNCERTAINTY,
}
# the back-analysis reads only the priors of the inputs it fits with ξ (editing another input's spread
# re-runs the uncertainty study, not the fit)
BACKANALYSIS_PARAMS = {
    **MODEL_PARAMS,
    "uncertainty": {
        "inputs": {k: UNCERTAINTY["inputs"][k] for k in fit_with_keys(config)},
        "element_bins": UNCERTAINTY["element_bins"],
        "correlations": [],
    },
}
UNCERTAIN = bool(active_inputs(config))
UNCERTAINTY_DIR = f"{RESULTS}/uncertainty"
UNCERTAINTY_OUTPUTS = [
    f"{UNCERTAINTY_DIR}/bands.csv",
    f"{UNCERTAINTY_DIR}/statistics.csv",
    f"{UNCERTAINTY_DIR}/sensitivity.csv",
    f"{UNCERTAINTY_DIR}/summary.json",
    f"{RESULTS}/charts/sensitivity.png",
]
XI_DISTRIBUTION = active_inputs(config).get("cave.shear_efficiency_xi", {}).get("distribution")


def uncertainty_inputs(wildcards):
    """The DEM element histories (never re-run for a sample) and the ξ sources the config names."""
    inputs = {}
    if DEM_CAVE:
        inputs |= {"histories": f"{HISTORIES_DIR}/histories.h5", "draw_log": f"{HISTORIES_DIR}/draw_log.csv"}
    if XI_FROM_SHEAR_CELL or XI_DISTRIBUTION == "from_shear_cell":
        inputs["xi_b"] = f"{SHEAR_RESULTS}/xi_b.json"
    if XI_DISTRIBUTION == "from_backanalysis":
        inputs["xi_backanalysis"] = f"{RESULTS}/xi_backanalysis.json"
    return inputs


def batches_input(wildcards):
    """The drawpoint PSDs of each window's batches (the realisation error), for a DEM cave."""
    return {"batches": f"{RESULTS}/cave/batch_drawpoint_psds.csv"} if DEM_CAVE else {}


def resolution_input(wildcards):
    return {"resolution": f"{RESULTS}/cave/resolution.json"} if DEM_CAVE else {}


def bands_input(wildcards):
    return {"bands": f"{UNCERTAINTY_DIR}/bands.csv"} if UNCERTAIN else {}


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


# ==== Speed against accuracy (workflow/rules/studies.smk) ========================================
# Every setting of each study (cavefrag.studies.settings) and the hashes that key its DEM runs.
SA_DIR = "results/speed_accuracy"
SA_RESULTS = f"{RESULTS}/speed_accuracy"
SA = config["speed_accuracy"]
SA_SHEAR = study_settings(config, "shear_cell")
SA_SHEAR_DEM = {config_hash(dem_params(s.config)): dem_params(s.config) for s in SA_SHEAR}
SA_SHEAR_HASHES = [config_hash(dem_params(s.config)) for s in SA_SHEAR]
SA_SIGMA = f"{round(SA['shear_cell']['sigma_n_pa']):d}"
SA_CAVE = study_settings(config, "cave")
SA_CAVE_KEYS = [CaveDemKeys.from_config(s.config) for s in SA_CAVE]
SA_CAVE_PARAMS = {  # hash -> what that rule reads
    **{k.settle_hash: {"settle": k.settle} for k in SA_CAVE_KEYS},
    **{k.draw_hash: {"settle": k.settle, "draw": k.draw} for k in SA_CAVE_KEYS},
    **{k.histories_hash: {"settle": k.settle, "draw": k.draw, "zones": k.zones} for k in SA_CAVE_KEYS},
}


def sa_shear_file(shear_hash, name):
    return f"{SA_DIR}/shear_cell/dem_{shear_hash}/sigma_{SA_SIGMA}Pa/{name}"


def sa_cave_inputs(name):
    """One file per cave setting: a benchmark of its settle or draw, or ``name`` in its histories folder."""
    if name == "settle_benchmark.tsv":
        return [f"{SA_DIR}/cave/settle_{k.settle_hash}/{name}" for k in SA_CAVE_KEYS]
    if name == "draw_benchmark.tsv":
        return [f"{SA_DIR}/cave/settle_{k.settle_hash}/draw_{k.draw_hash}/{name}" for k in SA_CAVE_KEYS]
    return [
        f"{SA_DIR}/cave/settle_{k.settle_hash}/draw_{k.draw_hash}/histories_{k.histories_hash}/{name}"
        for k in SA_CAVE_KEYS
    ]


def sa_shear_memory_mb(wildcards):
    """Memory of a study shear run: the streaming reader's peak (cavefrag.shear_cell.runs.expected_read_memory_mb)."""
    return round(500 + expected_read_memory_mb(ShearCellSetup.from_config(SA_SHEAR_DEM[wildcards.shear_hash])))
