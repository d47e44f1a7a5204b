# Comminution chain: primary PSD (-> cave stages, cave.smk) -> handling circuit per window -> SAG feed.
# Each rule's params are exactly the config values its script reads.


rule primary_psd:
    output:
        psd=psd_csv("primary"),
    params:
        size_classes=config["size_classes"],
        primary_psd=config["primary_psd"],
    log:
        f"{LOGS}/primary_psd.log",
    benchmark:
        f"{RESULTS}/benchmarks/primary_psd.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/primary_psd.py"


rule circuit:
    input:
        drawpoint=psd_csv("drawpoint", "{window}"),
    output:
        stages=[psd_csv(stage, "{window}") for stage in CIRCUIT_STAGES],
        sag_feed=psd_csv(SAG_FEED_STAGE, "{window}"),
    params:
        ore=without("ore", "hardin"),
        devices=config["circuit"]["devices"],
    log:
        f"{LOGS}/circuit_{{window}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/circuit_{{window}}.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/circuit.py"
