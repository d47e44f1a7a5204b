# Annular shear cell (paper §3): compaction per σ_N -> shear run -> slip work -> attrition fits.
from cavefrag.core.hashing import config_hash
from cavefrag.shear_cell.lab import reference_lab_data_path
from cavefrag.shear_cell.setup import dem_params
from cavefrag.shear_cell.study import shear_stresses_pa

SHEAR_DEM = dem_params(config)  # exactly what the DEM rules read; their results are keyed by its hash
SHEAR_HASH = config_hash(SHEAR_DEM)
SHEAR_DIR = f"results/shear_cell/dem_{SHEAR_HASH}"
SHEAR_SIGMAS = [f"{round(s):d}" for s in shear_stresses_pa(config["shear_cell"])]
SHEAR_STUDIES = {k: config["shear_cell"][k] for k in ("study_xi", "study_stress")}
LAB_CSV = config["attrition"]["lab_data_csv"] or str(reference_lab_data_path())


rule shear_compact:
    output:
        restart=f"{SHEAR_DIR}/sigma_{{sigma}}Pa/compacted.restart",
        summary=f"{SHEAR_DIR}/sigma_{{sigma}}Pa/compact.json",
    params:
        dem=SHEAR_DEM,
    log:
        f"logs/shear_cell/dem_{SHEAR_HASH}/compact_{{sigma}}Pa.log",
    benchmark:
        f"results/shear_cell/benchmarks/compact_{SHEAR_HASH}_{{sigma}}Pa.tsv"
    threads: LIGGGHTS_RANKS["shear_cell"]
    resources:
        **mpi_resources("shear_cell"),
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/shear_compact.py"


rule shear_run:
    input:
        restart=f"{SHEAR_DIR}/sigma_{{sigma}}Pa/compacted.restart",
        summary=f"{SHEAR_DIR}/sigma_{{sigma}}Pa/compact.json",
    output:
        history=f"{SHEAR_DIR}/sigma_{{sigma}}Pa/history.h5",
        summary=f"{SHEAR_DIR}/sigma_{{sigma}}Pa/shear.json",
    params:
        dem=SHEAR_DEM,
        config_hash=SHEAR_HASH,
    log:
        f"logs/shear_cell/dem_{SHEAR_HASH}/shear_{{sigma}}Pa.log",
    benchmark:
        f"results/shear_cell/benchmarks/shear_{SHEAR_HASH}_{{sigma}}Pa.tsv"
    threads: LIGGGHTS_RANKS["shear_cell"]
    resources:
        **mpi_resources("shear_cell"),
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/shear_run.py"


rule attrition_fits:
    input:
        histories=expand(f"{SHEAR_DIR}/sigma_{{sigma}}Pa/history.h5", sigma=SHEAR_SIGMAS),
        lab=LAB_CSV,
    output:
        fits=f"{SHEAR_RESULTS}/attrition_fits.csv",
        curves=f"{SHEAR_RESULTS}/attrition_curves.csv",
        xi_b=f"{SHEAR_RESULTS}/xi_b.json",
    params:
        studies=SHEAR_STUDIES,
        normalisation=config["attrition"]["normalisation"],
        lab_material=config["attrition"]["lab_material"],
        ore=config["ore"],
        config_hash=SHEAR_HASH,
    log:
        f"{LOGS}/shear_cell/attrition_fits.log",
    benchmark:
        f"{SHEAR_RESULTS}/benchmarks/attrition_fits.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/attrition_fits.py"


rule shear_charts:
    input:
        fits=f"{SHEAR_RESULTS}/attrition_fits.csv",
        curves=f"{SHEAR_RESULTS}/attrition_curves.csv",
        xi_b=f"{SHEAR_RESULTS}/xi_b.json",
        lab=LAB_CSV,
    output:
        attrition=report(
            f"{SHEAR_RESULTS}/attrition_vs_strain.png",
            caption="../report/attrition_vs_strain.rst",
            category="Shear cell",
        ),
        stress=report(
            f"{SHEAR_RESULTS}/stress_study.png",
            caption="../report/stress_study.rst",
            category="Shear cell",
        ),
    log:
        f"{LOGS}/shear_cell/shear_charts.log",
    benchmark:
        f"{SHEAR_RESULTS}/benchmarks/shear_charts.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/shear_charts.py"
