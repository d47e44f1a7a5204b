"""The cave speed-against-accuracy rule's job (cavefrag.studies.cave_study.cave_study_job) around a
stand-in for the drawn sectors: one prediction per setting from its own files, wall times of its
benchmark chain plus the prediction, the table and the chart written."""

from __future__ import annotations

import logging
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd

from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import write_psd_csv
from cavefrag.config import load_config
from cavefrag.hybrid.rule_params import hybrid_params
from cavefrag.studies import cave_study
from cavefrag.studies.settings import study_settings

REPO = Path(__file__).resolve().parents[2]
LOG = logging.getLogger("cavefrag.tests.cave_study")


def test_every_setting_is_predicted_from_its_files_and_timed_by_its_chain(tmp_path, monkeypatch, caplog):
    caplog.set_level(logging.INFO, logger=LOG.name)
    cfg = load_config(REPO / "config" / "ci.yaml")
    settings = study_settings(cfg, "cave")
    grid = psd.grid_from_config(cfg["size_classes"])
    write_psd_csv(tmp_path / "primary.csv", grid, psd.rosin_rammler(grid, 0.6, 1.1))
    n = len(settings)
    histories = [f"h{k}.h5" for k in range(n)]
    draw_logs = [f"d{k}.csv" for k in range(n)]
    chains = [[tmp_path / f"{rule}{k}.tsv" for k in range(n)] for rule in ("settle", "draw", "histories")]
    for r, files in enumerate(chains):
        for k, path in enumerate(files):
            path.write_text(f"s\th:m:s\n{10.0**r * (k + 1)}\t0:00:01\n")
    read = []

    class Sector:
        """Two windows; a setting's drawpoint PSDs get finer with its index (its reference is its knob's)."""

        @classmethod
        def from_files(cls, h, d, grid_, primary, mine, cave):
            read.append((h, d, mine["report_months"]))
            k = histories.index(h)
            drawpoint = np.stack([psd.rosin_rammler(grid, x50 / (1 + 0.01 * k), 1.0) for x50 in (0.5, 0.4)])
            sector = SimpleNamespace(windows=[SimpleNamespace(label=w) for w in ("00-01mo", "01-02mo")])
            sector.drawn = [0] * (k + 3)
            sector.predict = lambda material: SimpleNamespace(sector={"drawpoint": drawpoint})
            return sector

    monkeypatch.setattr(cave_study, "DrawnSector", Sector)
    table = cave_study.cave_study_job(
        settings, tmp_path / "primary.csv", histories, draw_logs, chains, **hybrid_params(cfg, dem=True),
        report_months=(1.0, 2.0), budget=cfg["speed_accuracy"]["budget"], table=tmp_path / "o" / "cave.csv",
        chart=tmp_path / "o" / "cave.png", log=LOG,
    )  # fmt: skip
    assert read == [(h, d, [1.0, 2.0]) for h, d in zip(histories, draw_logs, strict=True)]
    chain_s = np.array([111.0 * (k + 1) for k in range(n)])  # settle + draw + histories
    wall = table["wall_time_s"].to_numpy()
    assert np.all(wall >= chain_s) and np.all(wall < chain_s + 5.0)
    assert list(table["knob"]) == [s.knob for s in settings]
    assert {"p50_m_00-01mo", "p80_m_01-02mo", "budget_ratio", "chosen"} <= set(table.columns)
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "o" / "cave.csv"), table, check_dtype=False)
    assert (tmp_path / "o" / "cave.png").stat().st_size > 0
    messages = [r.getMessage() for r in caplog.records]
    assert messages[0] == f"{settings[0].label}: 3 elements drawn, {wall[0]:.1f} s" and len(messages) == n
