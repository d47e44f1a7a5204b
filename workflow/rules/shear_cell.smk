# Annular shear cell (paper §3): compaction per σ_N -> shear run -> slip work -> attrition fits.
from cavefrag.shear_cell.lab import reference_lab_data_path
from cavefrag.shear_cell.study import shear_stresses_pa

SHEAR_SIGMAS = [f"{round(s):d}" for s in shear_stresses_pa(config["shear_cell"])]
SHEAR_STUDIES = {k: config["shear_cell"][k] for k in ("study_xi", "study_stress")}
LAB_CSV = config["attrition"]["lab_data_csv"] or str(reference_lab_data_path())


# The DEM stages, one rule each, keyed by the hash in their paths: this mine's runs under
# results/shear_cell/; the speed-against-accuracy study reuses each rule for its settings under its own
# root with its own params (`use rule ... as study_...`, workflow/rules/studies.smk).
rule shear_compact:
    output:
        restart=f"{shear_dir(SHEAR_ROOT, SHEAR_HASH)}/compacted.restart",
        summary=f"{shear_dir(SHEAR_ROOT, SHEAR_HASH)}/compact.json",
    log:
        f"{SHEAR_LOGS_ROOT}/dem_{SHEAR_HASH}/compact_{{sigma}}Pa.log",
    benchmark:
        f"{SHEAR_ROOT}/benchmarks/compact_{SHEAR_HASH}_{{sigma}}Pa.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: LIGGGHTS_RANKS["shear_cell"]
    resources:
        **mpi_resources("shear_cell"),
    params:
        dem=SHEAR_DEM,
    script:
        "../scripts/shear_compact.py"


rule shear_run:
    input:
        restart=f"{shear_dir(SHEAR_ROOT, SHEAR_HASH)}/compacted.restart",
        summary=f"{shear_dir(SHEAR_ROOT, SHEAR_HASH)}/compact.json",
    output:
        history=f"{shear_dir(SHEAR_ROOT, SHEAR_HASH)}/history.h5",
        summary=f"{shear_dir(SHEAR_ROOT, SHEAR_HASH)}/shear.json",
    log:
        f"{SHEAR_LOGS_ROOT}/dem_{SHEAR_HASH}/shear_{{sigma}}Pa.log",
    benchmark:
        f"{SHEAR_ROOT}/benchmarks/shear_{SHEAR_HASH}_{{sigma}}Pa.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: LIGGGHTS_RANKS["shear_cell"]
    resources:
        **mpi_resources("shear_cell"),
    params:
        dem=SHEAR_DEM,
        config_hash=SHEAR_HASH,
    script:
        "../scripts/shear_run.py"


rule attrition_fits:
    input:
        histories=[
            f"{shear_dir(SHEAR_ROOT, SHEAR_HASH, sigma)}/history.h5"
            for sigma in SHEAR_SIGMAS
        ],
        lab=LAB_CSV,
    output:
        fits=f"{SHEAR_RESULTS}/attrition_fits.csv",
        curves=f"{SHEAR_RESULTS}/attrition_curves.csv",
        xi_b=f"{SHEAR_RESULTS}/xi_b.json",
    log:
        f"{LOGS}/shear_cell/attrition_fits.log",
    benchmark:
        f"{SHEAR_RESULTS}/benchmarks/attrition_fits.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        studies=SHEAR_STUDIES,
        normalisation=config["attrition"]["normalisation"],
        lab_material=config["attrition"]["lab_material"],
        ore=config["ore"],
        config_hash=SHEAR_HASH,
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
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    script:
        "../scripts/shear_charts.py"
