# How far to trust a forecast: sampled inputs through the hybrid stages and the circuit, with the
# DEM element histories fixed (no LIGGGHTS rule re-runs for a sample); bands and Sobol indices.


if UNCERTAIN:

    rule uncertainty:
        input:
            unpack(uncertainty_inputs),
            deterministic=[
                psd_csv(stage, w)
                for w in WINDOWS
                for stage in [*CAVE_STAGES, *CIRCUIT_STAGES]
            ],
        output:
            **({"drawpoint_bands": DRAWPOINT_BANDS} if DEM_CAVE else {}),
            bands=f"{UNCERTAINTY_DIR}/bands.csv",
            statistics=f"{UNCERTAINTY_DIR}/statistics.csv",
            sensitivity=f"{UNCERTAINTY_DIR}/sensitivity.csv",
            summary=f"{UNCERTAINTY_DIR}/summary.json",
            chart=report(
                f"{RESULTS}/charts/sensitivity.png",
                caption="../report/sensitivity.rst",
                category="How far to trust it",
            ),
        log:
            f"{LOGS}/uncertainty.log",
        benchmark:
            f"{RESULTS}/benchmarks/uncertainty.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            **MODEL_PARAMS,
            windows=WINDOWS,
            deterministic_stages=[*CAVE_STAGES, *CIRCUIT_STAGES],
            description=config["mine"].get("description", MINE),
        script:
            "../scripts/uncertainty.py"
