# Comminution chain: primary PSD (-> cave stages, cave.smk) -> handling circuit per window -> SAG feed.
# Each rule's params are exactly the config values its script reads.


rule primary_psd:
    output:
        psd=psd_csv("primary"),
    log:
        f"{LOGS}/primary_psd.log",
    benchmark:
        f"{RESULTS}/benchmarks/primary_psd.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        size_classes=config["size_classes"],
        primary_psd=config["primary_psd"],
    script:
        "../scripts/primary_psd.py"


rule circuit:
    input:
        drawpoint=psd_csv("drawpoint", "{window}"),
    output:
        stages=[psd_csv(stage, "{window}") for stage in CIRCUIT_STAGES],
        sag_feed=psd_csv(SAG_FEED_STAGE, "{window}"),
    log:
        f"{LOGS}/circuit_{{window}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/circuit_{{window}}.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        ore=without("ore", "hardin"),
        devices=config["circuit"]["devices"],
    script:
        "../scripts/circuit.py"
