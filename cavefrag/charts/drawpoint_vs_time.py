"""Rule ``drawpoint_vs_time`` (paper Fig. 6 from the rule's files): the primary PSD, each window's
drawpoint PSD and its ξ = 1 contrast, the measured sieving and, when the mine's inputs are uncertain,
the bands, read and drawn by :func:`cavefrag.charts.psd.drawpoint_vs_time_chart`."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path

from cavefrag.charts.psd import Bands, drawpoint_vs_time_chart
from cavefrag.comminution import psd
from cavefrag.comminution.psd_table import read_psd_csv
from cavefrag.hybrid.measured import read_measured_psd
from cavefrag.studies.uncertainty.study import band_label, read_bands


def drawpoint_vs_time_job(
    primary: str | Path,
    drawpoint: Sequence[str | Path],
    xi1: Sequence[str | Path],
    measured: Sequence[str | Path],
    bands: str | Path | None,
    *,
    windows: Sequence[str],
    measured_windows: Sequence[str],
    band_samples: int,
    description: str,
    chart: str | Path,
    log: logging.Logger,
) -> Path:
    """Chart the PSD CSVs of the ``primary``, of every window's ``drawpoint`` and ``xi1`` (ξ = 1) stage
    (one per label of ``windows``), the ``measured`` sieving (one per label of ``measured_windows``,
    marked "synthetic" where it is) and the ``bands`` CSV if given (its drawpoint bands per window and
    the primary's; ``band_samples`` names them), titled by ``description``, at ``chart``."""
    grid, primary_psd = read_psd_csv(primary)
    curves = [
        (f"drawpoint {label}", psd.passing(read_psd_csv(path)[1]))
        for label, path in zip(windows, drawpoint, strict=True)
    ]
    contrast = [
        (f"ξ = 1, {label}", psd.passing(read_psd_csv(path)[1]))
        for label, path in zip(windows, xi1, strict=True)
    ]
    sieved = []
    for label, path in zip(measured_windows, measured, strict=True):
        data = read_measured_psd(path)
        name = f"{'synthetic ' if data.synthetic else ''}measured {label}"
        sieved.append((name, data.sizes_m, data.passing))
    shaded = primary_band = None
    if bands:
        sampled = read_bands(bands, grid.upper_m)
        shaded = Bands([sampled[label, "drawpoint"] for label in windows], band_label(band_samples))
        primary_band = sampled[windows[0], "primary"]
    path = drawpoint_vs_time_chart(
        grid.upper_m,
        psd.passing(primary_psd),
        curves,
        chart,
        measured=sieved,
        contrast=contrast,
        bands=shaded,
        primary_band=primary_band,
        title=f"{description}: drawpoint PSD vs draw time",
    )
    log.info("charted %d windows, %d measured sets", len(curves), len(sieved))
    return path
