"""Config checks of the hybrid prediction a schema cannot express (reporting windows, measured sieving,
the back-analysis bounds and fitted inputs). Each raises ``ValueError`` naming the key and the value."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cavefrag.core.errors import key_value
from cavefrag.hybrid.windows import reporting_windows


def check_report_months(mine: Mapping[str, Any]) -> None:
    """``mine.report_months`` increase strictly (they bound the reporting windows)."""
    reporting_windows(mine["report_months"])


def measured_campaigns(measured: Mapping[str, Any]) -> list[tuple[str, str]]:
    """(window, file) of every campaign of ``measured.drawpoint``, in config order (a window's value
    is a file or a list of files)."""
    return [
        (window, str(item))
        for window, value in measured["drawpoint"].items()
        for item in (value if isinstance(value, list) else [value])
    ]


def check_measured_windows(config: Mapping[str, Any]) -> None:
    """Every window of ``measured.drawpoint`` is one of the reporting windows of ``mine.report_months``."""
    labels = [w.label for w in reporting_windows(config["mine"]["report_months"])]
    for window in config["measured"]["drawpoint"]:
        if window not in labels:
            raise ValueError(
                f"{key_value('measured.drawpoint', window)}: not a reporting window of "
                f"mine.report_months (windows: {', '.join(labels)})"
            )


def check_xi_bounds(measured: Mapping[str, Any]) -> None:
    """``measured.xi_bounds`` = [low, high] with low < high (the back-analysis searches between)."""
    low, high = measured["xi_bounds"]
    if not low < high:
        raise ValueError(
            f"config key 'measured.xi_bounds' = {[low, high]!r}: must be [low, high] with low < high"
        )


DEFAULT_FIT_WITH = ("primary_psd.x50_m", "ore.hardin.strength_pa")
"""The inputs fitted with ξ when ``measured.fit_with`` is null (those of them that have a prior)."""


def _has_prior(config: Mapping[str, Any], key: str) -> bool:
    spec = config["uncertainty"]["inputs"].get(key)
    return spec is not None and spec.get("distribution") not in ("from_backanalysis", "from_shear_cell")


def fit_with_keys(config: Mapping[str, Any]) -> list[str]:
    """The inputs the back-analysis fits with ξ: ``measured.fit_with``, or when null those of
    :data:`DEFAULT_FIT_WITH` that have a distribution in ``uncertainty.inputs``."""
    given = config["measured"]["fit_with"]
    return list(given) if given is not None else [k for k in DEFAULT_FIT_WITH if _has_prior(config, k)]


def check_fit_with(config: Mapping[str, Any]) -> None:
    """Every input named in ``measured.fit_with`` has a distribution in ``uncertainty.inputs`` (its
    prior) when the back-analysis runs (DEM cave and measured or synthetic drawpoint sieving)."""
    measured = config["measured"]
    runs = config["cave"]["loading"] == "dem" and (measured["drawpoint"] or measured.get("synthetic"))
    if not runs or measured["fit_with"] is None:
        return
    for key in measured["fit_with"]:
        if not _has_prior(config, key):
            raise ValueError(
                f"config key 'measured.fit_with' = {measured['fit_with']!r}: {key} needs a distribution "
                f"in uncertainty.inputs (its prior in the back-analysis); give one or drop {key}"
            )
