# Comminution chain: primary PSD -> cave stages -> handling circuit -> SAG feed.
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


rule cave_nominal:
    input:
        primary=psd_csv("primary"),
    output:
        impact=psd_csv("cave_impact"),
        shear=psd_csv("cave_shear"),
        drawpoint=psd_csv("drawpoint"),
        energies=f"{RESULTS}/cave_energies.json",
    params:
        mine={k: config["mine"][k] for k in ("rock_density_kg_m3", "bulk_porosity")},
        ore=config["ore"],
        cave=config["cave"],
    log:
        f"{LOGS}/cave_nominal.log",
    benchmark:
        f"{RESULTS}/benchmarks/cave_nominal.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/cave_nominal.py"


rule circuit:
    input:
        drawpoint=psd_csv("drawpoint"),
    output:
        stages=[psd_csv(stage) for stage in CIRCUIT_STAGES],
        sag_feed=psd_csv("sag_feed"),
    params:
        ore=without("ore", "hardin"),
        devices=config["circuit"]["devices"],
    log:
        f"{LOGS}/circuit.log",
    benchmark:
        f"{RESULTS}/benchmarks/circuit.tsv"
    threads: 1
    conda:
        "../envs/cavefrag.yaml"
    script:
        "../scripts/circuit.py"
