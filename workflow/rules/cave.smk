# The cave as a comminution device (paper §4): sector DEM (settle -> draw -> element histories), shared
# by every mine with the same DEM values (keyed by hash, see common.smk), then each mine's hybrid
# stages per window.


# The DEM stages, one rule each, keyed by the hashes in their paths: this mine's runs under
# results/cave/; the speed-against-accuracy study reuses each rule for its settings under its own root
# with its own params (`use rule ... as study_...`, workflow/rules/studies.smk).


rule cave_settle:
    output:
        restart=f"{SETTLE_DIR}/settled.restart",
        summary=f"{SETTLE_DIR}/settle.json",
    log:
        f"{settle_dir(CAVE_LOGS_ROOT, SETTLE_HASH)}/settle.log",
    benchmark:
        f"{CAVE_ROOT}/benchmarks/settle_{SETTLE_HASH}.tsv"
    priority: CAVE_DEM_PRIORITY
    conda:
        "../envs/cavefrag.yaml"
    threads: LIGGGHTS_RANKS["cave"]
    resources:
        **mpi_resources("cave"),
    params:
        settle=CAVE_SETTLE,
        config_hash=SETTLE_HASH,
    script:
        "../scripts/cave_settle.py"


rule cave_draw:
    input:
        restart=f"{SETTLE_DIR}/settled.restart",
        settle=f"{SETTLE_DIR}/settle.json",
    output:
        summary=f"{DRAW_DIR}/draw.json",
        frames=temp(directory(f"{DRAW_DIR}/frames")),  # deleted once the histories exist
        drawn=directory(f"{DRAW_DIR}/drawn"),
    log:
        f"{settle_dir(CAVE_LOGS_ROOT, SETTLE_HASH)}/draw_{DRAW_HASH}.log",
    benchmark:
        f"{CAVE_ROOT}/benchmarks/draw_{DRAW_HASH}.tsv"
    priority: CAVE_DEM_PRIORITY
    conda:
        "../envs/cavefrag.yaml"
    threads: LIGGGHTS_RANKS["cave"]
    resources:
        **mpi_resources("cave"),
    params:
        settle=CAVE_SETTLE,
        draw=CAVE_KEYS.draw,
        config_hash=DRAW_HASH,
    script:
        "../scripts/cave_draw.py"


rule cave_histories:
    input:
        draw=f"{DRAW_DIR}/draw.json",
        frames=f"{DRAW_DIR}/frames",
        drawn=f"{DRAW_DIR}/drawn",
    output:
        histories=f"{HISTORIES_DIR}/histories.h5",
        draw_log=f"{HISTORIES_DIR}/draw_log.csv",
        summary=f"{HISTORIES_DIR}/histories.json",
    log:
        f"{settle_dir(CAVE_LOGS_ROOT, SETTLE_HASH)}/histories_{HISTORIES_HASH}.log",
    benchmark:
        f"{CAVE_ROOT}/benchmarks/histories_{HISTORIES_HASH}.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        settle=CAVE_SETTLE,
        draw=CAVE_KEYS.draw,
        zones=CAVE_KEYS.zones,
        config_hash=HISTORIES_HASH,
    script:
        "../scripts/cave_histories.py"


if DEM_CAVE:

    rule cave_imz:
        output:
            calibration=f"{IMZ_DIR}/calibration.json",
        log:
            f"{CAVE_LOGS_ROOT}/imz_{IMZ_HASH}/imz.log",
        benchmark:
            f"{CAVE_ROOT}/benchmarks/imz_{IMZ_HASH}.tsv"
        priority: CAVE_DEM_PRIORITY
        conda:
            "../envs/cavefrag.yaml"
        threads: LIGGGHTS_RANKS["cave"]
        resources:
            **mpi_resources("cave"),
        params:
            isolated=ISOLATED,
            config_hash=IMZ_HASH,
        script:
            "../scripts/cave_imz.py"

    rule cave_resolution:
        input:
            calibration=f"{IMZ_DIR}/calibration.json",
            histories=f"{HISTORIES_DIR}/histories.h5",
            primary=psd_csv(PRIMARY_STAGE),
            drawn=f"{RESULTS}/cave/drawn_elements.csv",
        output:
            resolution=f"{RESULTS}/cave/resolution.json",
            chart=report(
                f"{RESULTS}/charts/imz_width.png",
                caption="../report/imz_width.rst",
                category="Cave",
            ),
        log:
            f"{LOGS}/cave_resolution.log",
        benchmark:
            f"{RESULTS}/benchmarks/cave_resolution.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            settle=CAVE_SETTLE,
            hardin=config["ore"]["hardin"],
            bulk_porosity=config["mine"]["bulk_porosity"],
        script:
            "../scripts/cave_resolution.py"

    rule cave_hybrid:
        input:
            unpack(xi_b_input),
            histories=f"{HISTORIES_DIR}/histories.h5",
            draw_log=f"{HISTORIES_DIR}/draw_log.csv",
            primary=psd_csv(PRIMARY_STAGE),
        output:
            **hybrid_outputs(),
            drawpoints=f"{RESULTS}/cave/drawpoint_psds.csv",
            batches=f"{RESULTS}/cave/batch_drawpoint_psds.csv",
            elements=f"{RESULTS}/cave/drawn_elements.csv",
            energies=f"{RESULTS}/cave_energies.json",
        log:
            f"{LOGS}/cave_hybrid.log",
        benchmark:
            f"{RESULTS}/benchmarks/cave_hybrid.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            **HYBRID_PARAMS,
        script:
            "../scripts/cave_hybrid.py"

    rule synthetic_measured:
        input:
            histories=f"{HISTORIES_DIR}/histories.h5",
            draw_log=f"{HISTORIES_DIR}/draw_log.csv",
            primary=psd_csv(PRIMARY_STAGE),
        output:
            **{w: f"{RESULTS}/measured/synthetic_drawpoint_{w}.csv" for w in WINDOWS},
        log:
            f"{LOGS}/synthetic_measured.log",
        benchmark:
            f"{RESULTS}/benchmarks/synthetic_measured.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            **HYBRID_PARAMS,
            primary_psd=config["primary_psd"],
            synthetic=SYNTHETIC,
        script:
            "../scripts/synthetic_measured.py"

    rule xi_backanalysis:
        input:
            unpack(xi_b_input),
            histories=f"{HISTORIES_DIR}/histories.h5",
            draw_log=f"{HISTORIES_DIR}/draw_log.csv",
            primary=psd_csv(PRIMARY_STAGE),
            measured=measured_files(),
        output:
            fit=f"{RESULTS}/xi_backanalysis.json",
            chart=report(
                f"{RESULTS}/charts/xi_backanalysis.png",
                caption="../report/xi_backanalysis.rst",
                category="Cave",
            ),
        log:
            f"{LOGS}/xi_backanalysis.log",
        benchmark:
            f"{RESULTS}/benchmarks/xi_backanalysis.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            **BACKANALYSIS_PARAMS,
            windows=WINDOWS,
            measured_windows=MEASURED_WINDOWS,
            bounds=MEASURED["xi_bounds"],
            fit_with=fit_with_keys(config),
            synthetic=SYNTHETIC,
        script:
            "../scripts/xi_backanalysis.py"

    rule forecast:
        input:
            drawpoint_psds=f"{RESULTS}/cave/drawpoint_psds.csv",
            drawn=f"{RESULTS}/cave/drawn_elements.csv",
            draw_log=f"{HISTORIES_DIR}/draw_log.csv",
            sag_feed=[psd_csv(SAG_FEED_STAGE, w) for w in WINDOWS],
            bands=DRAWPOINT_BANDS if UNCERTAIN else [],
        output:
            drawpoints=f"{RESULTS}/forecast/drawpoints.csv",
            long=f"{RESULTS}/forecast/drawpoints_long.csv",
            columns=f"{RESULTS}/forecast/drawpoints_columns.json",
            sag_feed=f"{RESULTS}/forecast/sag_feed.csv",
            heatmap=report(
                f"{RESULTS}/charts/forecast_heatmap.png",
                caption="../report/forecast.rst",
                category="Cave",
            ),
            psds=report(
                f"{RESULTS}/charts/drawpoint_psds.png",
                caption="../report/forecast.rst",
                category="Cave",
            ),
        log:
            f"{LOGS}/forecast.log",
        benchmark:
            f"{RESULTS}/benchmarks/forecast.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            report_months=config["mine"]["report_months"],
            settle=CAVE_SETTLE,
            draw=CAVE_KEYS.draw,
            rock_density_kg_m3=config["mine"]["rock_density_kg_m3"],
            bulk_porosity=config["mine"]["bulk_porosity"],
            oversize_m=config["cave"]["oversize_m"],
            fragment_shape_factor=config["cave"]["fragment_shape_factor"],
            spacing_x_m=config["cave"]["sector"]["spacing_x_m"],
            spacing_y_m=config["cave"]["sector"]["spacing_y_m"],
            description=config["mine"].get("description", MINE),
        script:
            "../scripts/forecast.py"

    rule cave_sections:
        input:
            histories=f"{HISTORIES_DIR}/histories.h5",
        output:
            strain=report(
                f"{RESULTS}/charts/section_shear_strain.png",
                caption="../report/sections.rst",
                category="Cave",
            ),
            stress=report(
                f"{RESULTS}/charts/section_octahedral_stress.png",
                caption="../report/sections.rst",
                category="Cave",
            ),
            zones=report(
                f"{RESULTS}/charts/section_flow_zones.png",
                caption="../report/sections.rst",
                category="Cave",
            ),
            vtu=f"{RESULTS}/vtu/elements_end_of_draw.vtu",
        log:
            f"{LOGS}/cave_sections.log",
        benchmark:
            f"{RESULTS}/benchmarks/cave_sections.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            geometry=CaveSetup.from_config(CAVE_SETTLE).section_geometry(),
            description=config["mine"].get("description", MINE),
        script:
            "../scripts/cave_sections.py"

else:

    rule cave_nominal:
        input:
            primary=psd_csv(PRIMARY_STAGE),
        output:
            **hybrid_outputs(),
            energies=f"{RESULTS}/cave_energies.json",
        log:
            f"{LOGS}/cave_nominal.log",
        benchmark:
            f"{RESULTS}/benchmarks/cave_nominal.tsv"
        conda:
            "../envs/cavefrag.yaml"
        threads: 1
        params:
            **NOMINAL_PARAMS,
            windows=WINDOWS,
        script:
            "../scripts/cave_nominal.py"


rule drawpoint_vs_time:
    input:
        unpack(bands_input),
        primary=psd_csv(PRIMARY_STAGE),
        drawpoint=[psd_csv("drawpoint", w) for w in WINDOWS],
        xi1=[psd_csv("drawpoint_xi1", w) for w in WINDOWS],
        measured=measured_files() if DEM_CAVE else [],
    output:
        chart=report(
            f"{RESULTS}/charts/drawpoint_vs_time.png",
            caption="../report/drawpoint_vs_time.rst",
            category="Cave",
        ),
    log:
        f"{LOGS}/drawpoint_vs_time.log",
    benchmark:
        f"{RESULTS}/benchmarks/drawpoint_vs_time.tsv"
    conda:
        "../envs/cavefrag.yaml"
    threads: 1
    params:
        windows=WINDOWS,
        measured_windows=MEASURED_WINDOWS if DEM_CAVE else [],
        description=config["mine"].get("description", MINE),
        band_samples=UNCERTAINTY["samples"],
    script:
        "../scripts/drawpoint_vs_time.py"
