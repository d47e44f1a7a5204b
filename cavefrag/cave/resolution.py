"""What the cave DEM resolves of a layout: its IMZ width against the field rule, elements across the
opening, where neighbouring movement zones merge, and whether stagnant zones exist (docs/cave.md §IMZ).

Definitions (heights H above the apex level of the drawbells, m):

* DEM IMZ: the kinematic width W(H) of the isolated-draw calibration's B and H0
  (:func:`cavefrag.cave.imz.kinematic_width_m`); rule: W = 3.42 √(H d) for the element diameter d = 2R
  and for the mine's primary d50.
* Merge height of a layout of drawpoint spacing S (the smaller spacing): where W(H) = S. Below it the
  rock between neighbouring IMZs does not move: the stagnant pillars of isolated draw.
* Resolvable spacing: the DEM's IMZ width at the apex level, W(0). At a smaller spacing the DEM's movement
  zones overlap from the apex up, so its draw is interactive everywhere and the stagnant zones the layout
  makes in the field cannot form in it: a warning.
* Stagnant share: the mass-weighted share of element-months every tracked element spent stagnant
  (:mod:`cavefrag.cave.zones`) over the draw; stagnant zones exist when it is at least
  :data:`STAGNANT_SHARE_MIN`.
* Compression by zone (:func:`compression_by_zone`), of the drawn elements and of every element that
  was in the sector: those that spent at least half of their zone months stagnant against the others
  (an element with no zone months yet counts with the others) — their mass share, median Hardin stress
  (the largest strain-interval time-mean σ_oct) and mean Hardin relative breakage B_r (paper §4: the
  compression acts where the rock is stagnant).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from cavefrag.cave import imz
from cavefrag.comminution.compression import HardinParameters, predicted_relative_breakage
from cavefrag.core.rounding import honest_round, significant

REPORT_HEIGHTS_M = (6.0, 12.0, 18.0)
"""Heights above the apex (m) at which the IMZ widths are compared: within the calibration's fitted range."""
STAGNANT_SHARE_MIN = 0.05
"""Stagnant zones exist when at least this share of the element-months is stagnant."""
WIDE_RATIO = 2.0
"""The DEM's IMZ is flagged as wide when it is more than this multiple of the rule's for the mine's d50."""


def stagnant_share(mass_kg: np.ndarray, months: Mapping[str, np.ndarray]) -> float:
    """Σ m·months_stagnant / Σ m·(months_plug + months_shearing + months_stagnant) (-)."""
    mass = np.asarray(mass_kg, dtype=float)
    stagnant = np.sum(mass * np.asarray(months["months_stagnant"], dtype=float))
    total = sum(np.sum(mass * np.asarray(months[k], dtype=float)) for k in months)
    return float(stagnant / total) if total > 0.0 else math.nan


def compression_by_zone(
    mass_kg: np.ndarray,
    months: Mapping[str, np.ndarray],
    octahedral_stress_pa: np.ndarray,
    void_ratio: float,
    hardin: HardinParameters,
) -> dict[str, Any]:
    """Hardin loading of the drawn elements that were mostly stagnant against the others (module doc)."""
    mass = np.asarray(mass_kg, dtype=float)
    stagnant_months = np.asarray(months["months_stagnant"], dtype=float)
    total = sum(np.asarray(months[k], dtype=float) for k in months)
    mostly = (total > 0.0) & (stagnant_months >= 0.5 * total)  # no zone months (just entered): moving
    stress = np.asarray(octahedral_stress_pa, dtype=float)
    breakage = predicted_relative_breakage(stress, np.full(stress.shape, void_ratio), hardin)
    out: dict[str, Any] = {"mostly_stagnant_mass_share": round(float(mass[mostly].sum() / mass.sum()), 3)}
    for name, pick in (("mostly_stagnant", mostly), ("moving", ~mostly)):
        out[name] = {
            "elements": int(pick.sum()),
            "median_octahedral_stress_mpa": round(float(np.median(stress[pick])) / 1e6, 2)
            if pick.any()
            else None,
            "mean_relative_breakage": (
                round(float(np.average(breakage[pick], weights=mass[pick])), 4) if pick.any() else None
            ),
        }
    return out


def resolution_block(
    calibration: Mapping[str, Any],
    *,
    spacing_m: float,
    boundary: str,
    element_radius_m: float,
    dem_opening_m: float,
    mine_opening_m: float,
    primary_d50_m: float,
    stagnant: float,
) -> dict[str, Any]:
    """The ``resolution`` block of summary.json (SI; module docstring), with its ``warnings``.

    ``calibration`` is :func:`cavefrag.cave.isolated_draw.measure`'s result (``b_m``, ``b_block_se_m``,
    ``h0_m``); ``stagnant`` the :func:`stagnant_share` of the mine's own draw.
    """
    b, h0 = float(calibration["b_m"]), float(calibration["h0_m"])
    b_se = float(calibration["b_block_se_m"])
    if not (math.isfinite(b) and b > 0.0):
        raise ValueError(f"the isolated-draw calibration gave no diffusion length (B = {b!r} m)")
    d = 2.0 * element_radius_m
    relative = 0.5 * b_se / b if math.isfinite(b_se) else math.nan  # W ∝ √B

    def width(value: float) -> float:
        return honest_round(value, relative * value) if math.isfinite(relative) else round(value, 1)

    rows = []
    for h in REPORT_HEIGHTS_M:
        dem = float(imz.kinematic_width_m(b, h0, h))
        rule_d = float(imz.rule_width_m(h, d))
        rule_d50 = float(imz.rule_width_m(h, primary_d50_m))
        rows.append(
            {
                "height_above_apex_m": h,
                "dem_m": width(dem),
                "rule_element_m": round(rule_d, 1),
                "rule_d50_m": round(rule_d50, 1),
                "ratio_to_rule_element": round(dem / rule_d, 1),
                "ratio_to_rule_d50": round(dem / rule_d50, 1),
            }
        )
    resolvable = float(imz.kinematic_width_m(b, h0, 0.0))
    merge_dem = float(imz.kinematic_height_m(b, h0, spacing_m))
    merge_rule = float(imz.rule_height_m(spacing_m, primary_d50_m))
    block: dict[str, Any] = {
        "units": "m; heights above the apex level of the drawbells; ratios and shares (-)",
        "diffusion_length_m": honest_round(b, b_se) if math.isfinite(b_se) else b,
        "diffusion_length_se_m": significant(b_se),
        "virtual_origin_m": round(h0, 1),
        "element_diameter_m": round(d, 3),
        "primary_d50_m": round(primary_d50_m, 3),
        "imz_width": rows,
        "dem_opening_m": round(dem_opening_m, 2),
        "mine_opening_m": round(mine_opening_m, 2),
        "elements_across_opening": round(dem_opening_m / d, 1),
        "elements_across_mine_opening": round(mine_opening_m / d, 1),
        "boundary": boundary,
        "spacing_m": spacing_m,
        "resolvable_spacing_m": width(resolvable),
        "dem_merge_height_m": round(max(merge_dem, 0.0), 1),
        "rule_merge_height_m": round(merge_rule, 1),
        "stagnant_share": round(stagnant, 3),
        "stagnant_zones": bool(stagnant >= STAGNANT_SHARE_MIN),
    }
    warnings = []
    if spacing_m < resolvable:
        warnings.append(
            f"drawpoint spacing {spacing_m:g} m is below what the DEM resolves "
            f"({block['resolvable_spacing_m']:g} m, its IMZ width at the apex level): the DEM's movement "
            "zones overlap from the apex up, so its draw is interactive everywhere, while the field rule "
            f"(d50 {primary_d50_m:.3g} m) keeps them apart up to {merge_rule:.0f} m above the apex, with "
            "stagnant rock between them"
        )
    middle = rows[len(rows) // 2]
    if middle["ratio_to_rule_d50"] > WIDE_RATIO:
        warnings.append(
            f"the DEM's IMZ is {middle['ratio_to_rule_d50']:g}× the field rule's for the mine's d50 at "
            f"{middle['height_above_apex_m']:g} m above the apex ({middle['dem_m']:g} m against "
            f"{middle['rule_d50_m']:g} m); smaller elements did not narrow it (R = 0.75-1.5 m, docs/cave.md "
            "§6), so read the layout's interaction at the DEM's width"
        )
    if dem_opening_m > mine_opening_m:
        warnings.append(
            f"the DEM opening is {dem_opening_m:.3g} m, not the mine's {mine_opening_m:.3g} m: "
            f"{mine_opening_m / d:.1f} elements across it would arch"
        )
    block["resolved"] = bool(spacing_m >= resolvable)
    block["warnings"] = warnings
    return block
