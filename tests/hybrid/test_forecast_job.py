"""Rule ``forecast``'s job on the hybrid stages and circuit of a fake DEM draw: every output is written,
each period's tonnes are the window's drawn mass, the long table and the columns JSON match the wide
table, one log line per period, and files of different runs are refused."""

from __future__ import annotations

import copy
import json
import logging

import pandas as pd
import pytest

from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.core.stages import SAG_FEED_STAGE
from cavefrag.hybrid.forecast import COLUMNS
from cavefrag.hybrid.forecast_job import forecast_job, printed
from tests.cave.schedules import write_schedule
from tests.hybrid.sectors import WARM_UP_MONTHS, default_config, run_workflow


def fake_schedule(made, path, extra_t=0.0):
    """A schedule CSV of the fake draw's own tonnes per drawpoint and window (DP01's first ``extra_t``
    more), and the DEM params of the two-drawpoint sector drawn by it."""
    log = pd.read_csv(made.draw_log)
    log["window"] = ((log["month"] - WARM_UP_MONTHS) // 6.0).astype(int)
    drawn = log[log["window"] >= 0].groupby(["drawpoint", "window"])["mass_kg"].sum() / 1000.0
    rows = [
        (f"DP{dp + 1:02d}", 6.0 * k, 6.0 * (k + 1), t + extra_t * (dp == k == 0))
        for (dp, k), t in drawn.items()
    ]
    cfg = copy.deepcopy(made.cfg)
    cfg["cave"]["sector"]["drawpoints_x"] = 2
    cfg["cave"]["draw"]["schedule_csv"] = str(write_schedule(path, rows))
    return {"settle": settle_params(cfg), "draw": draw_params(cfg)}


def job_params(cfg):
    """The rule's params (workflow/rules/cave.smk) but the DEM's (:func:`fake_schedule`)."""
    mine, cave = cfg["mine"], cfg["cave"]
    return {
        "report_months": mine["report_months"],
        "rock_density_kg_m3": mine["rock_density_kg_m3"],
        "bulk_porosity": mine["bulk_porosity"],
        "oversize_m": cave["oversize_m"],
        "fragment_shape_factor": cave["fragment_shape_factor"],
        "spacing_x_m": cave["sector"]["spacing_x_m"],
        "spacing_y_m": cave["sector"]["spacing_y_m"],
    }


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """The hybrid stages and circuit of the fake draw, once for the module."""
    return run_workflow(default_config(), tmp_path_factory.mktemp("workflow"))


def run_forecast(made, tmp_path, caplog, drawn=None, extra_t=0.0):
    params = job_params(made.cfg) | fake_schedule(made, tmp_path / "schedule.csv", extra_t)
    outputs = {
        name: tmp_path / "forecast" / f"{name}.out" for name in ("drawpoints", "long", "columns", "sag_feed")
    }
    with caplog.at_level(logging.INFO, logger="cavefrag.tests"):
        wide = forecast_job(
            made.outputs["drawpoints"],
            drawn or made.outputs["elements"],
            made.draw_log,
            [made.psd(SAG_FEED_STAGE, w) for w in made.windows],
            None,
            params,
            outputs,
            logging.getLogger("cavefrag.tests"),
        )
    return outputs, wide


def test_forecast_job_writes_the_tables(made, tmp_path, caplog):
    outputs, wide = run_forecast(made, tmp_path, caplog)
    written = pd.read_csv(outputs["drawpoints"])
    assert list(written.columns) == [c.name for c in COLUMNS]
    # written to the digits the figures have (3 significant), the returned table in full
    assert written["p80_m"].tolist() == [float(f"{v:.3g}") for v in wide["p80_m"]]
    assert written["tonnes_t"].tolist() == [float(f"{v:.3g}") for v in wide["tonnes_t"]]
    pd.testing.assert_frame_equal(written, printed(wide), check_dtype=False)
    psds = pd.read_csv(made.outputs["drawpoints"]).groupby(["window", "drawpoint"])["mass_kg"].first()
    for label in made.windows:
        assert wide.loc[wide["period"] == label, "tonnes_t"].sum() == pytest.approx(
            psds.loc[label].sum() / 1000.0, rel=1e-14
        )
    assert written["drawpoint"].unique().tolist() == ["DP01", "DP02"]
    assert (written["mean_height_of_draw_m"] > 0.0).all()
    tidy = pd.read_csv(outputs["long"])
    assert len(tidy) == len(wide) * (len(COLUMNS) - 5)
    assert set(json.loads(outputs["columns"].read_text())) == {c.name for c in COLUMNS}
    feed = pd.read_csv(outputs["sag_feed"])
    assert feed["period"].tolist() == made.windows
    assert (feed["p80_m"] < written["p80_m"].min()).all()  # the circuit crushed the draw
    lines = [r.getMessage() for r in caplog.records if r.getMessage().startswith("period ")]
    assert len(lines) == len(made.windows) and "coarsest DP0" in lines[0] and "oversize" in lines[0]


def test_forecast_job_refuses_files_of_different_runs(made, tmp_path, caplog):
    elements = pd.read_csv(made.outputs["elements"])
    elements.loc[0, "mass_kg"] *= 2.0
    other = tmp_path / "elements.csv"
    elements.to_csv(other, index=False)
    with pytest.raises(ValueError, match="different runs"):
        run_forecast(made, tmp_path, caplog, drawn=other)


def test_forecast_job_refuses_a_draw_off_its_schedule(made, tmp_path, caplog):
    """Drawn within one element of the plan passes; a plan 30 t above what DP01 drew (an element is
    8–14 t) is refused, naming drawpoint and period."""
    _, wide = run_forecast(made, tmp_path, caplog, extra_t=5.0)
    assert (wide["tonnes_t"] - wide["scheduled_t"]).abs().max() == pytest.approx(5.0)
    with pytest.raises(
        ValueError, match=r"DP01 00-06mo: drew .* t, the schedule .* t: more than one element"
    ):
        run_forecast(made, tmp_path, caplog, extra_t=30.0)
