# Speed against accuracy (`snakemake speed_accuracy`, docs/design.md §10): every numerical knob, one at a time
# around this mine's values, each setting a cached job. DEM runs are the main workflow's rules, keyed by
# the hashes of exactly what they read, each run's params looked up by the hash in its path, under
# results/speed_accuracy/ (shared by mines); the tables and charts are per mine.
from cavefrag.studies.settings import KNOBS

# Settings and hashes: workflow/rules/common.smk; paths and input functions: workflow/rules/paths.smk.


use rule shear_compact as study_shear_compact with:
    output:
        restart=f"{shear_dir(SA_SHEAR_ROOT)}/compacted.restart",
        summary=f"{shear_dir(SA_SHEAR_ROOT)}/compact.json",
    log:
        f"{SA_LOGS}/shear_cell/dem_{{shear_hash}}/compact_{{sigma}}Pa.log",
    benchmark:
        f"{shear_dir(SA_SHEAR_ROOT)}/compact_benchmark.tsv"
    params:
        dem=lambda wc: SA_SHEAR_DEM[wc.shear_hash],


use rule shear_run as study_shear_run with:
    input:
        restart=f"{shear_dir(SA_SHEAR_ROOT)}/compacted.restart",
        summary=f"{shear_dir(SA_SHEAR_ROOT)}/compact.json",
    output:
        history=f"{shear_dir(SA_SHEAR_ROOT)}/history.h5",
        summary=f"{shear_dir(SA_SHEAR_ROOT)}/shear.json",
    log:
        f"{SA_LOGS}/shear_cell/dem_{{shear_hash}}/shear_{{sigma}}Pa.log",
    benchmark:
        f"{shear_dir(SA_SHEAR_ROOT)}/shear_benchmark.tsv"
    resources:
        **mpi_resources("shear_cell"),
        mem_mb=sa_shear_memory_mb,
    params:
        dem=lambda wc: SA_SHEAR_DEM[wc.shear_hash],
        config_hash=lambda wc: wc.shear_hash,


rule speed_accuracy_shear:
    input:
        histories=[sa_shear_file(h, "history.h5") for h in SA_SHEAR_HASHES],
        compact_benchmarks=[
            sa_shear_file(h, "compact_benchmark.tsv") for h in SA_SHEAR_HASHES
        ],
        shear_benchmarks=[
            sa_shear_file(h, "shear_benchmark.tsv") for h in SA_SHEAR_HASHES
        ],
    output:
        table=f"{SA_RESULTS}/shear_cell.csv",
        chart=report(
            f"{SA_RESULTS}/shear_cell.png",
            caption="../report/speed_accuracy.rst",
            category="Speed and accuracy",
        ),
    log:
        f"{LOGS}/speed_accuracy/shear_cell.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/shear_cell.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        settings=SA_SHEAR,
        hashes=SA_SHEAR_HASHES,
        xi=SA["shear_cell"]["xi"],
        kn_scale_n_per_m=config["shear_cell"]["kn_n_per_m"],
        normalisation=config["attrition"]["normalisation"],
        budget=SA["budget"],
    script:
        "../scripts/speed_accuracy_shear.py"


use rule cave_settle as study_cave_settle with:
    output:
        restart=f"{settle_dir(SA_CAVE_ROOT)}/settled.restart",
        summary=f"{settle_dir(SA_CAVE_ROOT)}/settle.json",
    log:
        f"{settle_dir(SA_CAVE_LOGS)}/settle.log",
    benchmark:
        f"{settle_dir(SA_CAVE_ROOT)}/settle_benchmark.tsv"
    priority: 0
    params:
        settle=lambda wc: SA_CAVE_PARAMS[wc.settle_hash]["settle"],
        config_hash=lambda wc: wc.settle_hash,


use rule cave_draw as study_cave_draw with:
    input:
        restart=f"{settle_dir(SA_CAVE_ROOT)}/settled.restart",
        settle=f"{settle_dir(SA_CAVE_ROOT)}/settle.json",
    output:
        summary=f"{draw_dir(SA_CAVE_ROOT)}/draw.json",
        frames=temp(directory(f"{draw_dir(SA_CAVE_ROOT)}/frames")),
        drawn=directory(f"{draw_dir(SA_CAVE_ROOT)}/drawn"),
    log:
        f"{draw_dir(SA_CAVE_LOGS)}.log",
    benchmark:
        f"{draw_dir(SA_CAVE_ROOT)}/draw_benchmark.tsv"
    priority: 0
    params:
        settle=lambda wc: SA_CAVE_PARAMS[wc.draw_hash]["settle"],
        draw=lambda wc: SA_CAVE_PARAMS[wc.draw_hash]["draw"],
        config_hash=lambda wc: wc.draw_hash,


use rule cave_histories as study_cave_histories with:
    input:
        draw=f"{draw_dir(SA_CAVE_ROOT)}/draw.json",
        frames=f"{draw_dir(SA_CAVE_ROOT)}/frames",
        drawn=f"{draw_dir(SA_CAVE_ROOT)}/drawn",
    output:
        histories=f"{histories_dir(SA_CAVE_ROOT)}/histories.h5",
        draw_log=f"{histories_dir(SA_CAVE_ROOT)}/draw_log.csv",
        summary=f"{histories_dir(SA_CAVE_ROOT)}/histories.json",
    log:
        f"{histories_dir(SA_CAVE_LOGS)}.log",
    benchmark:
        f"{histories_dir(SA_CAVE_ROOT)}/histories_benchmark.tsv"
    params:
        settle=lambda wc: SA_CAVE_PARAMS[wc.histories_hash]["settle"],
        draw=lambda wc: SA_CAVE_PARAMS[wc.histories_hash]["draw"],
        zones=lambda wc: SA_CAVE_PARAMS[wc.histories_hash]["zones"],
        config_hash=lambda wc: wc.histories_hash,


rule speed_accuracy_cave:
    input:
        primary=psd_csv(PRIMARY_STAGE),
        histories=sa_cave_inputs("histories.h5"),
        draw_logs=sa_cave_inputs("draw_log.csv"),
        settle_benchmarks=sa_cave_inputs("settle_benchmark.tsv"),
        draw_benchmarks=sa_cave_inputs("draw_benchmark.tsv"),
        histories_benchmarks=sa_cave_inputs("histories_benchmark.tsv"),
    output:
        table=f"{SA_RESULTS}/cave.csv",
        chart=report(
            f"{SA_RESULTS}/cave.png",
            caption="../report/speed_accuracy.rst",
            category="Speed and accuracy",
        ),
    log:
        f"{LOGS}/speed_accuracy/cave.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/cave.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        **HYBRID_PARAMS,
        settings=SA_CAVE,
        report_months=SA["cave"]["report_months"],
        budget=SA["budget"],
    script:
        "../scripts/speed_accuracy_cave.py"


rule speed_accuracy_comminution:
    input:
        unpack(xi_b_input),
        histories=f"{HISTORIES_DIR}/histories.h5",
        draw_log=f"{HISTORIES_DIR}/draw_log.csv",
        primary=psd_csv(PRIMARY_STAGE),
    output:
        table=f"{SA_RESULTS}/comminution.csv",
        chart=report(
            f"{SA_RESULTS}/comminution.png",
            caption="../report/speed_accuracy.rst",
            category="Speed and accuracy",
        ),
    log:
        f"{LOGS}/speed_accuracy/comminution.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/comminution.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        **HYBRID_PARAMS,
        size_classes=config["size_classes"],
        primary_psd=config["primary_psd"],
        knob_values=SA["comminution"],
        budget=SA["budget"],
    script:
        "../scripts/speed_accuracy_comminution.py"


SA_STUDIES = ["shear_cell", "cave", *(["comminution"] if DEM_CAVE else [])]


rule speed_accuracy:
    input:
        tables=[f"{SA_RESULTS}/{study}.csv" for study in SA_STUDIES],
    output:
        defaults=f"{SA_RESULTS}/defaults.csv",
    log:
        f"{LOGS}/speed_accuracy/defaults.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/defaults.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        labels={
            study: {k: v.label for k, v in knobs.items()}
            for study, knobs in KNOBS.items()
        },
    script:
        "../scripts/speed_accuracy_defaults.py"
