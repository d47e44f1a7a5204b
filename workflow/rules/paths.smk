# Every result path the rules use, in one place. A mine's own outputs are under results/<mine>/;
# the DEM runs are shared by every mine with the same values, keyed by the hash of what each reads,
# under results/shear_cell/ and results/cave/ (cavefrag.config.semantics.SHARED_RESULTS), and the
# speed-against-accuracy study's under results/speed_accuracy/.

RESULTS = f"results/{MINE}"  # a mine's outputs; the name comes from its own config file
LOGS = f"logs/{MINE}"
# this mine's shear-cell studies; the DEM runs are shared by hash
SHEAR_RESULTS = f"{RESULTS}/shear_cell"
UNCERTAINTY_DIR = f"{RESULTS}/uncertainty"
# this mine's speed-against-accuracy tables and charts
SA_RESULTS = f"{RESULTS}/speed_accuracy"

# ---- The hash-keyed DEM runs: one pattern per stage under a root (the workflow's or the study's) ----
SHEAR_ROOT = "results/shear_cell"
CAVE_ROOT = "results/cave"
SA_DIR = "results/speed_accuracy"
SA_SHEAR_ROOT = f"{SA_DIR}/shear_cell"
SA_CAVE_ROOT = f"{SA_DIR}/cave"
SHEAR_LOGS_ROOT = "logs/shear_cell"
CAVE_LOGS_ROOT = "logs/cave"
SA_LOGS = "logs/speed_accuracy"
SA_CAVE_LOGS = f"{SA_LOGS}/cave"


def shear_dir(root, shear_hash="{shear_hash}", sigma="{sigma}"):
    """One shear-cell sample (compaction and shear run) at σ_N = ``sigma`` Pa."""
    return f"{root}/dem_{shear_hash}/sigma_{sigma}Pa"


def settle_dir(root, settle_hash="{settle_hash}"):
    return f"{root}/settle_{settle_hash}"


def draw_dir(root, settle_hash="{settle_hash}", draw_hash="{draw_hash}"):
    return f"{settle_dir(root, settle_hash)}/draw_{draw_hash}"


def histories_dir(
    root,
    settle_hash="{settle_hash}",
    draw_hash="{draw_hash}",
    histories_hash="{histories_hash}",
):
    return f"{draw_dir(root, settle_hash, draw_hash)}/histories_{histories_hash}"


# this mine's DEM runs
SETTLE_DIR = settle_dir(CAVE_ROOT, SETTLE_HASH)
DRAW_DIR = draw_dir(CAVE_ROOT, SETTLE_HASH, DRAW_HASH)
HISTORIES_DIR = histories_dir(CAVE_ROOT, SETTLE_HASH, DRAW_HASH, HISTORIES_HASH)
IMZ_DIR = f"{CAVE_ROOT}/imz_{IMZ_HASH}"


def psd_csv(stage, window=None):
    """A stage's PSD CSV: primary has none; every later stage has one per reporting window."""
    return (
        f"{RESULTS}/psd/{stage}.csv"
        if window is None
        else f"{RESULTS}/psd/{stage}_{window}.csv"
    )


def measured_files():
    """The measured drawpoint sieving per measured window: the config's files, or the synthetic set."""
    if CAMPAIGNS:
        return [c[1] for c in CAMPAIGNS]
    return [f"{RESULTS}/measured/synthetic_drawpoint_{w}.csv" for w in MEASURED_WINDOWS]


def all_outputs():
    return [
        psd_csv(PRIMARY_STAGE),
        *[
            psd_csv(stage, w)
            for stage in [*CAVE_STAGES, *CIRCUIT_STAGES, SAG_FEED_STAGE]
            for w in WINDOWS
        ],
        f"{RESULTS}/charts/cave_to_mill.png",
        f"{RESULTS}/charts/drawpoint_vs_time.png",
        f"{RESULTS}/summary.json",
        f"{RESULTS}/config_used.yaml",
        *SHEAR_OUTPUTS,
        *(CAVE_OUTPUTS if DEM_CAVE else []),
        *(
            [f"{RESULTS}/xi_backanalysis.json", f"{RESULTS}/charts/xi_backanalysis.png"]
            if DEM_CAVE and MEASURED_WINDOWS
            else []
        ),
        *(UNCERTAINTY_OUTPUTS if UNCERTAIN else []),
    ]


SHEAR_OUTPUTS = [
    f"{SHEAR_RESULTS}/attrition_fits.csv",
    f"{SHEAR_RESULTS}/xi_b.json",
    f"{SHEAR_RESULTS}/attrition_vs_strain.png",
    f"{SHEAR_RESULTS}/stress_study.png",
]
DRAWPOINT_BANDS = (
    f"{RESULTS}/forecast/drawpoint_bands.csv"  # the uncertainty study's, per drawpoint
)
CAVE_OUTPUTS = [
    f"{RESULTS}/charts/section_shear_strain.png",
    f"{RESULTS}/charts/section_octahedral_stress.png",
    f"{RESULTS}/charts/section_flow_zones.png",
    f"{RESULTS}/vtu/elements_end_of_draw.vtu",
    f"{RESULTS}/cave/drawn_elements.csv",
    f"{RESULTS}/cave/resolution.json",
    f"{RESULTS}/charts/imz_width.png",
    f"{RESULTS}/forecast/drawpoints.csv",
    f"{RESULTS}/forecast/drawpoints_long.csv",
    f"{RESULTS}/forecast/drawpoints_columns.json",
    f"{RESULTS}/forecast/sag_feed.csv",
    f"{RESULTS}/charts/forecast_heatmap.png",
    f"{RESULTS}/charts/drawpoint_psds.png",
]
UNCERTAINTY_OUTPUTS = [
    f"{UNCERTAINTY_DIR}/bands.csv",
    f"{UNCERTAINTY_DIR}/statistics.csv",
    f"{UNCERTAINTY_DIR}/sensitivity.csv",
    f"{UNCERTAINTY_DIR}/summary.json",
    f"{RESULTS}/charts/sensitivity.png",
]


def hybrid_outputs():
    return {
        **{f"{stage}_{w}": psd_csv(stage, w) for stage in CAVE_STAGES for w in WINDOWS},
        **{f"xi1_{w}": psd_csv("drawpoint_xi1", w) for w in WINDOWS},
    }


# ---- Input functions: the files a rule reads that depend on the config ----
def xi_b_input(wildcards):
    return {"xi_b": f"{SHEAR_RESULTS}/xi_b.json"} if XI_FROM_SHEAR_CELL else {}


def uncertainty_inputs(wildcards):
    """The DEM element histories (never re-run for a sample) and the ξ sources the config names."""
    inputs = {}
    if DEM_CAVE:
        inputs |= {
            "histories": f"{HISTORIES_DIR}/histories.h5",
            "draw_log": f"{HISTORIES_DIR}/draw_log.csv",
        }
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


def sa_shear_file(shear_hash, name):
    return f"{shear_dir(SA_SHEAR_ROOT, shear_hash, SA_SIGMA)}/{name}"


def sa_cave_inputs(name):
    """One file per cave setting: a benchmark of its settle or draw, or ``name`` in its histories folder."""
    if name == "settle_benchmark.tsv":
        return [
            f"{settle_dir(SA_CAVE_ROOT, k.settle_hash)}/{name}" for k in SA_CAVE_KEYS
        ]
    if name == "draw_benchmark.tsv":
        return [
            f"{draw_dir(SA_CAVE_ROOT, k.settle_hash, k.draw_hash)}/{name}"
            for k in SA_CAVE_KEYS
        ]
    return [
        f"{histories_dir(SA_CAVE_ROOT, k.settle_hash, k.draw_hash, k.histories_hash)}/{name}"
        for k in SA_CAVE_KEYS
    ]
