"""The cave-to-mill job: ``summary.json`` holds every window's figures rounded to their errors (3
digits without, for a nominal cave), the SAG feed of the last window and the DEM's resolution; the
chart's chain runs primary → drawpoint windows → the last window's devices, with bands where the
uncertainty study made them."""

from __future__ import annotations

import json
import logging
from types import SimpleNamespace

import pytest

from cavefrag.charts.psd import cave_to_mill_chart
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.core.stages import CAVE_STAGES, SAG_FEED_STAGE
from cavefrag.hybrid.measured import write_measured_psd
from cavefrag.hybrid.precision import three_digits
from cavefrag.studies.cave_to_mill import DIGITS, UNITS, cave_to_mill
from cavefrag.studies.jobs import uncertainty
from cavefrag.studies.rule_params import model_params
from cavefrag.studies.uncertainty.study import model_config
from tests.hybrid.sectors import default_config, run_workflow
from tests.studies.mines import BACKANALYSIS

LOG = logging.getLogger("cavefrag.tests")


def bands_of(made, folder):
    """The uncertainty study's ``bands.csv`` of a mine (16 base samples)."""
    cfg = model_config(SimpleNamespace(**model_params(made.cfg)))
    cfg["uncertainty"] = {**cfg["uncertainty"], "samples": 16}
    backanalysis = folder / "xi_backanalysis.json"
    backanalysis.write_text(json.dumps(BACKANALYSIS))
    stages = [*CAVE_STAGES, *made.circuit]
    outputs = {name: folder / f"{name}.out" for name in ("bands", "statistics", "sensitivity", "summary")}
    sources = {"histories": made.histories, "draw_log": made.draw_log} if made.histories else {}
    if made.cfg["cave"]["loading"] == "dem":
        sources["backanalysis_json"] = backanalysis
    uncertainty(cfg, made.windows, made.stage_csvs(stages), stages, "t", outputs, LOG, **sources)
    return outputs["bands"]


def run_job(made, folder, **inputs):
    stages = [*CAVE_STAGES, *made.circuit, SAG_FEED_STAGE]
    cfg = made.cfg
    summary_json = folder / "summary.json"
    chain = cave_to_mill(
        made.primary,
        made.stage_csvs(stages),
        made.windows,
        stages,
        cfg["cave"]["oversize_m"],
        cfg["cave"]["loading"],
        {k: v for k, v in cfg["ore"].items() if k != "hardin"},
        cfg["circuit"]["devices"],
        "Test mine",
        16,
        summary_json,
        LOG,
        **inputs,
    )
    return chain, json.loads(summary_json.read_text()), stages


def raw_figures(made, window, stage):
    grid, retained = read_psd_csv(made.psd(stage, window))
    return psd.summary_statistics(grid, retained, made.cfg["cave"]["oversize_m"])


def test_a_dem_cave_has_errors_resolution_bands_and_the_measured_feed(tmp_path, caplog):
    made = run_workflow(default_config(), tmp_path / "mine")
    resolution = tmp_path / "resolution.json"
    resolution.write_text(json.dumps({"warnings": ["drawpoints closer than the IMZ"], "imz_width_m": 3.0}))
    grid, sag_feed = read_psd_csv(made.psd(SAG_FEED_STAGE, made.windows[-1]))
    measured = tmp_path / "sag_feed.csv"
    write_measured_psd(measured, grid.upper_m[::4], psd.passing(sag_feed)[::4])
    with caplog.at_level(logging.INFO, logger=LOG.name):
        chain, summary, stages = run_job(
            made,
            tmp_path,
            batches_csv=made.outputs["batches"],
            resolution_json=resolution,
            bands_csv=bands_of(made, tmp_path),
            measured_sag_feed=measured,
        )
    assert list(summary) == [
        "cave_loading",
        "oversize_m",
        "units",
        "digits",
        "primary",
        "windows",
        "errors",
        "resolution",
        "sag_feed",
    ]
    assert (
        summary["units"] == UNITS
        and summary["digits"] == DIGITS
        and summary["resolution"]["imz_width_m"] == 3.0
    )
    assert "resolution: drawpoints closer than the IMZ" in caplog.text
    last = made.windows[-1]
    assert summary["sag_feed"] == {"window": last, **summary["windows"][last][SAG_FEED_STAGE]}
    for w in made.windows:
        assert list(summary["windows"][w]) == stages == list(summary["errors"][w])
        for stage in stages:
            for name, raw in raw_figures(made, w, stage).items():
                error = summary["errors"][w][stage][name]["error"]
                assert error > 0.0
                assert summary["windows"][w][stage][name] == pytest.approx(raw, abs=0.5 * error + 1e-12)
    circuit = stages[stages.index("drawpoint") + 1 :]
    assert len(chain.curves) == 1 + len(made.windows) + len(circuit) == len(chain.band_pairs)
    assert chain.curves[0][0].startswith("primary (P80 ") and " ± " in chain.curves[1][0]
    assert chain.curves[-1][0].startswith(f"sag feed {last} (P80 ")
    assert chain.measured_sag_feed is not None and chain.title == "Test mine (dem cave loading)"
    assert chain.band_label == "P5–P95 band (32 samples)"
    assert f"charted {len(chain.curves)} stages; SAG feed {last}" in caplog.text
    assert cave_to_mill_chart(chain, tmp_path / "chart.png").stat().st_size > 0


def test_a_nominal_cave_keeps_three_digits_and_has_no_bands(tmp_path):
    made = run_workflow(default_config(loading="nominal"), tmp_path / "mine")
    chain, summary, stages = run_job(made, tmp_path, measured_sag_feed=[])
    assert summary["errors"] is None and "resolution" not in summary
    for stage in stages:
        raw = raw_figures(made, made.windows[0], stage)
        assert summary["windows"][made.windows[0]][stage] == {k: three_digits(k, v) for k, v in raw.items()}
    primary = psd.summary_statistics(*read_psd_csv(made.primary), made.cfg["cave"]["oversize_m"])
    assert summary["primary"] == {k: three_digits(k, v) for k, v in primary.items()}
    assert chain.band_pairs is None and chain.measured_sag_feed is None
    assert " ± " not in chain.curves[1][0]
    assert cave_to_mill_chart(chain, tmp_path / "chart.png").stat().st_size > 0
