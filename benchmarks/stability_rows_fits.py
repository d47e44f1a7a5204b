"""The rows of ``benchmarks/stability_table.py`` on fits and memory: 2, the attrition fit flagged when its
decay is not exponential or absent; 7, the back-analysis of ξ on a flat misfit; 9, an element or size-class
count past the machine's memory, refused at validation."""

from __future__ import annotations

import copy
import math
from collections.abc import Callable

import numpy as np
from stability_common import REPO, Row, outcome

from cavefrag.cave import memory
from cavefrag.cave.keys import draw_params, settle_params
from cavefrag.cave.setup import CaveSetup
from cavefrag.comminution import psd
from cavefrag.comminution.checks import size_class_count
from cavefrag.config import load_config, validate_config
from cavefrag.hybrid.backanalysis import fit_xi, predicted_passing_at, synthetic_measured
from cavefrag.shear_cell import attrition
from tests.stability_cases import (
    ABSURD_SECTOR,
    FLAT_MISFIT,
    MEMORY_ESTIMATE,
    NEARLY_FLAT_MISFIT,
    NO_DECAY,
    NOT_EXPONENTIAL,
    TOO_MANY_SIZE_CLASSES,
)

# -- 2 ---------------------------------------------------------------------------------------------


def attrition_rows() -> list[Row]:
    r_m, kn = 1.5e-3, 2.5e3
    rng = np.random.default_rng(20030101)
    per_particle = rng.lognormal(-0.02, 0.2, 300)
    strain = 0.5 * np.arange(1, 101)
    uneven = 0.015 * kn * r_m**2 * per_particle * rng.lognormal(-0.125, 0.5, (100, 300))
    even = np.full((100, 7), 1e-5)

    def fit(work: np.ndarray, xi: float) -> str:
        f = attrition.fit_attrition(strain, work, r_m, kn, xi)
        return (
            f"fit_flag {f.flag} (decay at end {f.decay_at_end:.2g}, relative rms vs work "
            f"{f.relative_rms_vs_work:.2g})"
        )

    return [
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "uneven slip work, ξ = 1",
            "flagged not_exponential",
            fit(uneven, 1.0),
            NOT_EXPONENTIAL.node(),
            r"^fit_flag not_exponential",
        ),
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "uneven slip work, ξ = 0.001",
            "ok",
            fit(uneven, 0.001),
            NOT_EXPONENTIAL.node(),
            r"^fit_flag ok",
        ),
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "uniform slip work, ξ = 1e-13",
            "flagged no_decay",
            fit(even, 1e-13),
            NO_DECAY.node("tiny-xi-round-off"),
            r"^fit_flag no_decay",
        ),
        Row(
            "2 attrition fit",
            "law (3) + eq. (4)",
            "no slip work (no shear)",
            "flagged no_decay",
            fit(np.zeros_like(even), 0.1),
            NO_DECAY.node("no-slip-work"),
            r"^fit_flag no_decay",
        ),
    ]


# -- 7 ---------------------------------------------------------------------------------------------


def backanalysis_rows() -> list[Row]:
    grid = psd.sieve_series(3.0, 0.005).upper_m
    sieves = np.geomspace(1.6, 0.02, 12)

    def passing(xi: float, c: float = 0.8) -> np.ndarray:
        return 1.0 - np.exp(-np.log(2.0) * (grid / (c / (1.0 + 20.0 * xi))) ** 1.2)

    measured = [synthetic_measured(predicted_passing_at(grid, passing(0.05), sieves), sieves, 0.01, seed=1)]

    def fitted(predict: Callable[[float], np.ndarray]) -> str:
        fit = fit_xi(predict, measured, grid)
        xi = "None" if fit.xi is None else f"{fit.xi:.3g}"
        return f"identifiable {fit.identifiable}, ξ {xi}: {fit.message}"

    def curved(curvature: float) -> Callable[[float], np.ndarray]:
        return lambda xi: passing(0.05, 0.8 * (1 + curvature * (math.log10(xi) - math.log10(0.05)) ** 2))[
            None, :
        ]

    return [
        Row(
            "7 flat misfit",
            "fit_xi (profile interval)",
            "prediction independent of ξ",
            "not identifiable, no optimum",
            fitted(lambda xi: passing(0.05)[None, :]),
            FLAT_MISFIT.node("independent"),
            r"^identifiable False, ξ None: .*no optimum reported",
        ),
        Row(
            "7 flat misfit",
            "fit_xi (profile interval)",
            "minimum at ξ = 0.05, misfit varies ~20 % over [1e-4, 1]",
            "not identifiable, interval open at both ends",
            fitted(curved(1e-3)),
            NEARLY_FLAT_MISFIT.node("nearly-flat"),
            r"^identifiable False, .*\[open, open\].*not identifiable",
        ),
        Row(
            "7 flat misfit",
            "fit_xi (profile interval)",
            "the same, curved (misfit × 65)",
            "identifiable, closed interval",
            fitted(curved(3e-2)),
            NEARLY_FLAT_MISFIT.node("curved"),
            r"^identifiable True, ξ 0.05: .*interval \[0\.0\d+, 0\.\d+\]",
        ),
    ]


# -- 9 ---------------------------------------------------------------------------------------------


def memory_rows() -> list[Row]:
    default = load_config(REPO / "config" / "config.yaml")
    absurd = copy.deepcopy(default)
    absurd["cave"]["sector"].update(
        drawpoints_x=8,
        drawpoints_y=8,
        spacing_x_m=60.0,
        spacing_y_m=60.0,
        column_height_m=600.0,
        element_radius_m=0.2,
    )
    setup = CaveSetup.from_config(settle_params(default), draw_params(default))
    estimate = memory.estimate_memory(
        setup, size_class_count(default["size_classes"]), default["cave"]["dem"]["ranks"]
    )
    machine = memory.machine_memory_bytes() / memory.GIB
    return [
        Row(
            "9 memory",
            "config validation (cave sector)",
            "8 × 8 drawpoints, 600 m column, 0.2 m elements",
            "refused with the estimate",
            outcome(lambda: str(validate_config(absurd)) and "accepted"),
            ABSURD_SECTOR.node(),
            r"^ConfigError: config key 'cave.sector.element_radius_m' = 0.2: the cave run needs ≈ .* GiB",
        ),
        Row(
            "9 memory",
            "config validation (cave sector)",
            "the default sector (config.yaml)",
            "accepted",
            outcome(
                lambda: (
                    bool(validate_config(default))
                    and f"accepted: needs {estimate.describe()} of {machine:.3g} GiB"
                )
            ),
            MEMORY_ESTIMATE.node(),
            r"^accepted: needs ≈ 0\.\d+ GiB",
        ),
        Row(
            "9 memory",
            "config validation (size classes)",
            "bottom_m = 1e-296 m at ratio 1.05",
            "refused before any grid",
            outcome(
                lambda: (
                    str(
                        validate_config(
                            default | {"size_classes": {"top_m": 5.0, "bottom_m": 1e-296, "ratio": 1.05}}
                        )
                    )
                    and "accepted"
                )
            ),
            TOO_MANY_SIZE_CLASSES.node("bottom-1e-296-ratio-1.05"),
            r"^ConfigError: config key 'size_classes.bottom_m' = 1e-296: gives \d+ size classes",
        ),
    ]
