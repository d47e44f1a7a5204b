# Charts and summaries.


rule cave_to_mill:
    input:
        unpack(bands_input),
        unpack(batches_input),
        unpack(resolution_input),
        primary=psd_csv(PRIMARY_STAGE),
        stages=[
            psd_csv(stage, w)
            for w in WINDOWS
            for stage in [*CAVE_STAGES, *CIRCUIT_STAGES, SAG_FEED_STAGE]
        ],
        measured_sag_feed=MEASURED["sag_feed_csv"] or [],
    output:
        chart=report(
            f"{RESULTS}/charts/cave_to_mill.png",
            caption="../report/cave_to_mill.rst",
            category="Cave to mill",
        ),
        summary=f"{RESULTS}/summary.json",
    log:
        f"{LOGS}/cave_to_mill.log",
    benchmark:
        f"{RESULTS}/benchmarks/cave_to_mill.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        windows=WINDOWS,
        stages=[*CAVE_STAGES, *CIRCUIT_STAGES, SAG_FEED_STAGE],
        oversize_m=config["cave"]["oversize_m"],
        loading=config["cave"]["loading"],
        ore=without("ore", "hardin"),
        devices=config["circuit"]["devices"],
        description=config["mine"].get("description", config["mine"]["name"]),
        band_samples=UNCERTAINTY["samples"],
    script:
        "../scripts/cave_to_mill.py"


rule config_used:
    output:
        config=f"{RESULTS}/config_used.yaml",
    log:
        f"{LOGS}/config_used.log",
    benchmark:
        f"{RESULTS}/benchmarks/config_used.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        config=dict(config),
    script:
        "../scripts/config_used.py"
