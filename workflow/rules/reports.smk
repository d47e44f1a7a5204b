# Charts and summaries.


rule cave_to_mill:
    input:
        stages=[psd_csv(stage) for stage in STAGES],
    output:
        chart=report(
            f"{RESULTS}/charts/cave_to_mill.png",
            caption="../report/cave_to_mill.rst",
            category="Cave to mill",
        ),
        summary=f"{RESULTS}/summary.json",
    params:
        stages=STAGES,
        description=config["mine"].get("description", config["mine"]["name"]),
    log:
        f"{LOGS}/cave_to_mill.log",
    benchmark:
        f"{RESULTS}/benchmarks/cave_to_mill.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/cave_to_mill.py"


rule config_used:
    output:
        config=f"{RESULTS}/config_used.yaml",
    params:
        config=dict(config),
    log:
        f"{LOGS}/config_used.log",
    benchmark:
        f"{RESULTS}/benchmarks/config_used.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/config_used.py"
