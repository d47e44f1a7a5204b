# Speed against accuracy (`snakemake speed_accuracy`, docs/design.md §10): every numerical knob, one at a time
# around this mine's values, each setting a cached job. DEM runs are keyed by the hashes of exactly
# what they read, as in the main workflow, under results/speed_accuracy/ (shared by mines); the
# tables and charts are per mine.
from cavefrag.studies.settings import KNOBS

# Settings, hashes and input functions: workflow/rules/common.smk ("Speed against accuracy").


wildcard_constraints:
    shear_hash="[0-9a-f]+",
    settle_hash="[0-9a-f]+",
    draw_hash="[0-9a-f]+",
    histories_hash="[0-9a-f]+",


rule study_shear_compact:
    output:
        restart=f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/compacted.restart",
        summary=f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/compact.json",
    params:
        dem=lambda wc: SA_SHEAR_DEM[wc.shear_hash],
    log:
        f"logs/speed_accuracy/shear_cell/dem_{{shear_hash}}/compact_{{sigma}}Pa.log",
    benchmark:
        f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/compact_benchmark.tsv"
    threads: LIGGGHTS_RANKS["shear_cell"]
    resources:
        **mpi_resources("shear_cell"),
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/shear_compact.py"


rule study_shear_run:
    input:
        restart=f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/compacted.restart",
        summary=f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/compact.json",
    output:
        history=f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/history.h5",
        summary=f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/shear.json",
    params:
        dem=lambda wc: SA_SHEAR_DEM[wc.shear_hash],
        config_hash=lambda wc: wc.shear_hash,
    log:
        f"logs/speed_accuracy/shear_cell/dem_{{shear_hash}}/shear_{{sigma}}Pa.log",
    benchmark:
        f"{SA_DIR}/shear_cell/dem_{{shear_hash}}/sigma_{{sigma}}Pa/shear_benchmark.tsv"
    threads: LIGGGHTS_RANKS["shear_cell"]
    resources:
        mem_mb=sa_shear_memory_mb,
        **mpi_resources("shear_cell"),
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/shear_run.py"


rule speed_accuracy_shear:
    input:
        histories=[sa_shear_file(h, "history.h5") for h in SA_SHEAR_HASHES],
        compact_benchmarks=[sa_shear_file(h, "compact_benchmark.tsv") for h in SA_SHEAR_HASHES],
        shear_benchmarks=[sa_shear_file(h, "shear_benchmark.tsv") for h in SA_SHEAR_HASHES],
    output:
        table=f"{SA_RESULTS}/shear_cell.csv",
        chart=report(
            f"{SA_RESULTS}/shear_cell.png",
            caption="../report/speed_accuracy.rst",
            category="Speed and accuracy",
        ),
    params:
        settings=SA_SHEAR,
        hashes=SA_SHEAR_HASHES,
        xi=SA["shear_cell"]["xi"],
        kn_scale_n_per_m=config["shear_cell"]["kn_n_per_m"],
        normalisation=config["attrition"]["normalisation"],
        budget=SA["budget"],
    log:
        f"{LOGS}/speed_accuracy/shear_cell.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/shear_cell.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/speed_accuracy_shear.py"


rule study_cave_settle:
    output:
        restart=f"{SA_DIR}/cave/settle_{{settle_hash}}/settled.restart",
        summary=f"{SA_DIR}/cave/settle_{{settle_hash}}/settle.json",
    params:
        settle=lambda wc: SA_CAVE_PARAMS[wc.settle_hash]["settle"],
        config_hash=lambda wc: wc.settle_hash,
    log:
        f"logs/speed_accuracy/cave/settle_{{settle_hash}}/settle.log",
    benchmark:
        f"{SA_DIR}/cave/settle_{{settle_hash}}/settle_benchmark.tsv"
    threads: LIGGGHTS_RANKS["cave"]
    resources:
        **mpi_resources("cave"),
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/cave_settle.py"


rule study_cave_draw:
    input:
        restart=f"{SA_DIR}/cave/settle_{{settle_hash}}/settled.restart",
        settle=f"{SA_DIR}/cave/settle_{{settle_hash}}/settle.json",
    output:
        summary=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/draw.json",
        frames=temp(directory(f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/frames")),
        drawn=directory(f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/drawn"),
    params:
        settle=lambda wc: SA_CAVE_PARAMS[wc.draw_hash]["settle"],
        draw=lambda wc: SA_CAVE_PARAMS[wc.draw_hash]["draw"],
        config_hash=lambda wc: wc.draw_hash,
    log:
        f"logs/speed_accuracy/cave/settle_{{settle_hash}}/draw_{{draw_hash}}.log",
    benchmark:
        f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/draw_benchmark.tsv"
    threads: LIGGGHTS_RANKS["cave"]
    resources:
        **mpi_resources("cave"),
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/cave_draw.py"


rule study_cave_histories:
    input:
        draw=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/draw.json",
        frames=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/frames",
        drawn=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/drawn",
    output:
        histories=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/histories_{{histories_hash}}/histories.h5",
        draw_log=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/histories_{{histories_hash}}/draw_log.csv",
        summary=f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/histories_{{histories_hash}}/histories.json",
    params:
        settle=lambda wc: SA_CAVE_PARAMS[wc.histories_hash]["settle"],
        draw=lambda wc: SA_CAVE_PARAMS[wc.histories_hash]["draw"],
        zones=lambda wc: SA_CAVE_PARAMS[wc.histories_hash]["zones"],
        config_hash=lambda wc: wc.histories_hash,
    log:
        f"logs/speed_accuracy/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/histories_{{histories_hash}}.log",
    benchmark:
        f"{SA_DIR}/cave/settle_{{settle_hash}}/draw_{{draw_hash}}/histories_{{histories_hash}}/histories_benchmark.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/cave_histories.py"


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
    params:
        settings=SA_CAVE,
        **HYBRID_PARAMS,
        report_months=SA["cave"]["report_months"],
        budget=SA["budget"],
    log:
        f"{LOGS}/speed_accuracy/cave.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/cave.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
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
    params:
        **HYBRID_PARAMS,
        size_classes=config["size_classes"],
        primary_psd=config["primary_psd"],
        knob_values=SA["comminution"],
        budget=SA["budget"],
    log:
        f"{LOGS}/speed_accuracy/comminution.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/comminution.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/speed_accuracy_comminution.py"


SA_STUDIES = ["shear_cell", "cave", *(["comminution"] if DEM_CAVE else [])]


rule speed_accuracy:
    input:
        tables=[f"{SA_RESULTS}/{study}.csv" for study in SA_STUDIES],
    output:
        defaults=f"{SA_RESULTS}/defaults.csv",
    params:
        labels={study: {k: v.label for k, v in knobs.items()} for study, knobs in KNOBS.items()},
    log:
        f"{LOGS}/speed_accuracy/defaults.log",
    benchmark:
        f"{SA_RESULTS}/benchmarks/defaults.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/speed_accuracy_defaults.py"
