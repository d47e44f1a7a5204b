"""Compression breakage: Hardin (1985) breakage measures and the fractal-grading PSD shift.

Hardin (1985) measures crushing by the *breakage potential* ``B_p = ∫ b_p df`` with
``b_p = log10(D / 0.074 mm)`` for ``D ≥ 0.074 mm`` (0 below, the No. 200 sieve), the *total
breakage* ``B_t = B_p(before) − B_p(after)`` and the *relative breakage* ``B_r = B_t / B_p0``.

Hardin gives ``B_r = S^{n_b} / (1 + S^{n_b})`` with ``S`` built from the ratio of the octahedral
stress to a particle strength (his hardness), the void ratio and the particle angularity/shape.
We could not check the exact coefficients of his hardness correlation, so this module uses the
stated parametrised form (:class:`HardinParameters`)::

    S = (σ_oct / σ_s) · (e / e_ref)^κ,        B_r = S^{n_b} / (1 + S^{n_b})

* ``σ_s`` (``strength_pa``): octahedral stress at which ``B_r = 1/2`` at the reference void ratio;
* ``n_b``: exponent of the S-curve (larger for more uniform/rounded material — Hardin's shape
  effect enters here);
* ``e_ref`` (``void_ratio_ref``) and ``κ`` (``void_ratio_exponent``): looser packings (larger void
  ratio, fewer contacts) break more for ``κ > 0``.

The PSD is then rotated about its largest size toward a fractal grading
``F_u(d) = (d/d_max)^{3−D}`` (McDowell et al. 1996; Einav 2007), never making it coarser
(see :func:`fractal_shift`): ``F = (1 − w) F_0 + w F_u*`` with
``w`` chosen in closed form (``B_p`` is linear in the PSD) so that ``B_t(F) = B_r · B_p0``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import expit

from cavefrag.comminution.psd import SizeGrid, check_psd, discretise_cdf, passing, retained_from_passing
from cavefrag.core import checks

HARDIN_MIN_SIZE_M = 0.074e-3
"""No. 200 sieve (m): Hardin's (1985) lower size limit of the breakage potential."""

LARGEST_SIZE_PASSING = 0.99
"""Fraction passing that defines a grading's largest size d_max for the fractal rotation."""


def breakage_potential(grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
    """Hardin (1985) ``B_p = Σ_i f_i · max(log10(D_i / 0.074 mm), 0)``, ``D_i`` the class
    representative size (pan included). Linear in ``retained``; shape ``(..., n)`` → ``(...)``."""
    psd = np.asarray(retained, dtype=float)
    _check_classes(grid, psd)
    b_p = np.maximum(np.log10(grid.representative_m / HARDIN_MIN_SIZE_M), 0.0)
    total = psd[..., 0] * b_p[0]
    for i in range(1, grid.n):  # in class order: the same bits however many PSDs are summed together
        total = total + psd[..., i] * b_p[i]
    return np.asarray(total)


def total_breakage(grid: SizeGrid, before: ArrayLike, after: ArrayLike) -> NDArray[np.float64]:
    """Hardin (1985) total breakage ``B_t = B_p(before) − B_p(after)``."""
    f0, f1 = check_psd(before, "before"), check_psd(after, "after")
    return breakage_potential(grid, f0) - breakage_potential(grid, f1)


def relative_breakage(grid: SizeGrid, before: ArrayLike, after: ArrayLike) -> NDArray[np.float64]:
    """Hardin (1985) relative breakage ``B_r = B_t / B_p(before)`` (0 where ``B_p(before) = 0``)."""
    b_t = total_breakage(grid, before, after)
    b_p0 = breakage_potential(grid, before)
    return np.asarray(np.divide(b_t, b_p0, out=np.zeros_like(b_t), where=b_p0 > 0.0))


def void_ratio_from_porosity(porosity: float) -> float:
    """Void ratio e = n / (1 − n) of a granular mass of porosity n."""
    return porosity / (1.0 - porosity)


@dataclass(frozen=True)
class HardinParameters:
    """Parameters of ``S = (σ_oct/σ_s)(e/e_ref)^κ`` and ``B_r = S^{n_b}/(1 + S^{n_b})``.

    A parameter may be an array (one value per sample of an uncertainty study) that broadcasts
    against the stresses :func:`predicted_relative_breakage` is given."""

    strength_pa: float | NDArray[np.float64]
    n_b: float | NDArray[np.float64]
    void_ratio_ref: float
    void_ratio_exponent: float

    def __post_init__(self) -> None:
        for name in ("strength_pa", "n_b", "void_ratio_ref"):
            checks.number_or_array(name, getattr(self, name), low=0.0, low_open=True)
        checks.number_or_array("void_ratio_exponent", self.void_ratio_exponent, low=0.0)

    @classmethod
    def from_config(cls, hardin: Mapping[str, Any]) -> HardinParameters:
        """From the validated ``ore.hardin`` config section."""
        return cls(**{name: hardin[name] for name in cls.__dataclass_fields__})


def predicted_relative_breakage(
    octahedral_stress_pa: ArrayLike, void_ratio: ArrayLike, params: HardinParameters
) -> NDArray[np.float64]:
    """Hardin-type (1985) ``B_r = S^{n_b}/(1 + S^{n_b})``, ``S = (σ_oct/σ_s)(e/e_ref)^κ``.

    Evaluated as ``expit(n_b · ln S)``: finite (→ 1) for huge stresses, exactly 0 at σ = 0.
    """
    stress = np.asarray(octahedral_stress_pa, dtype=float)
    void = np.asarray(void_ratio, dtype=float)
    if not np.all(np.isfinite(stress)) or np.any(stress < 0.0):
        worst = float(np.min(stress))
        raise ValueError(f"octahedral_stress_pa must be finite and ≥ 0 Pa, got {worst!r}")
    if not np.all(np.isfinite(void)) or np.any(void <= 0.0):
        raise ValueError(f"void_ratio must be finite and > 0, got {float(np.min(void))!r}")
    with np.errstate(divide="ignore"):
        log_s = np.log(stress / params.strength_pa)
    log_s = log_s + params.void_ratio_exponent * np.log(void / params.void_ratio_ref)
    return np.asarray(expit(params.n_b * log_s))


def largest_size_m(grid: SizeGrid, retained: ArrayLike) -> NDArray[np.float64]:
    """The grading's largest size d_max (m): the finest sieve that at least 99 % passes.

    A fitted primary PSD (Rosin–Rammler) has an unbounded tail, so "the coarsest class with any
    mass" would put d_max at the top sieve whatever the grading; the P99 sieve is robust to that.
    """
    return grid.upper_m[_largest_sieve(passing(retained))]


def _largest_sieve(cum: NDArray[np.float64]) -> NDArray[np.intp]:
    """Index of the finest sieve that at least 99 % passes, from cumulative passing (..., n)."""
    return cum.shape[-1] - 1 - np.argmax(np.flip(cum, axis=-1) >= LARGEST_SIZE_PASSING, axis=-1)


def fractal_shift(
    grid: SizeGrid, retained: ArrayLike, target_relative_breakage: ArrayLike, dimension: float = 2.5
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Rotate each PSD about its largest size toward ``F_u = (d/d_max)^{3−D}``; return ``(F, w)``.

    ``d_max`` is :func:`largest_size_m` (per element). Compression only ever makes a grading
    finer, so the limit grading is the envelope ``F_u* = max(F_u, F_0)`` of cumulative passing
    (where the primary is already finer than the fractal line it stays as it is; a plain blend
    with ``F_u`` would make a broad caved-rock PSD *coarser* near its top size). Then
    ``F = (1 − w) F_0 + w F_u*`` with ``w = B_r · B_p0 / (B_p0 − B_p(F_u*))`` so that Hardin's
    (1985) ``B_t(F) = B_r · B_p0`` (``B_p`` is linear in F). ``w`` is clipped into [0, 1]:
    ``w = 0`` where ``F_u* = F_0`` (nothing finer to reach); ``w = 1`` where the target exceeds
    the limit's ``1 − B_p(F_u*)/B_p0``, and there ``B_t`` falls short of the prediction.
    """
    psd = check_psd(retained, "retained")
    _check_classes(grid, psd)
    checks.in_range("dimension", dimension, 0.0, 3.0, low_open=True, high_open=True)
    target = np.broadcast_to(np.asarray(target_relative_breakage, dtype=float), psd.shape[:-1])
    if not np.all(np.isfinite(target)) or np.any((target < 0.0) | (target > 1.0)):
        lo, hi = float(target.min()), float(target.max())
        raise ValueError(f"target_relative_breakage must be in [0, 1], got {lo!r}..{hi!r}")
    ultimate, b_p0, span = fractal_limit(grid, psd, dimension)
    w = shift_weight(target, b_p0, span)
    return (1.0 - w[..., None]) * psd + w[..., None] * ultimate, w


def fractal_limit(
    grid: SizeGrid, retained: NDArray[np.float64], dimension: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The limit grading ``F_u* = max(F_u, F_0)`` of :func:`fractal_shift` (retained, (..., n)), Hardin's
    ``B_p0 = B_p(F_0)`` and the span ``B_p0 − B_p(F_u*)`` (≥ 0) for checked PSDs ``retained``."""
    cum = passing(retained)
    # F_u for d_max at each sieve k (row k), then each PSD's own row: n rows, not one per element
    fractal_rows = passing(
        discretise_cdf(grid, np.minimum(grid.upper_m / grid.upper_m[:, None], 1.0) ** (3.0 - dimension))
    )
    ultimate = retained_from_passing(np.maximum(fractal_rows[_largest_sieve(cum)], cum))
    b_p0 = breakage_potential(grid, retained)
    return ultimate, b_p0, b_p0 - breakage_potential(grid, ultimate)


def shift_weight(
    target_relative_breakage: ArrayLike, b_p0: ArrayLike, span: ArrayLike
) -> NDArray[np.float64]:
    """The weight ``w = B_r · B_p0 / (B_p0 − B_p(F_u*))`` of the limit grading, clipped into [0, 1]
    (0 where the span is 0): ``F = (1 − w) F_0 + w F_u*`` is linear in w (:func:`fractal_shift`)."""
    b_p0 = np.asarray(b_p0, dtype=float)
    span = np.asarray(span, dtype=float)
    target = np.asarray(target_relative_breakage, dtype=float)
    w = np.divide(
        target * b_p0, span, out=np.zeros(np.broadcast_shapes(target.shape, span.shape)), where=span > 0.0
    )
    return np.clip(w, 0.0, 1.0)


def compression_breakage(
    grid: SizeGrid,
    retained: ArrayLike,
    octahedral_stress_pa: ArrayLike,
    void_ratio: ArrayLike,
    params: HardinParameters,
    dimension: float = 2.5,
) -> NDArray[np.float64]:
    """PSD after compression: Hardin (1985) ``B_r`` from stress and void ratio, then the shift."""
    b_r = predicted_relative_breakage(octahedral_stress_pa, void_ratio, params)
    return fractal_shift(grid, retained, b_r, dimension)[0]


def _check_classes(grid: SizeGrid, psd: NDArray[np.float64]) -> None:
    if psd.ndim == 0 or psd.shape[-1] != grid.n:
        raise ValueError(f"retained must have {grid.n} size classes on its last axis, got {psd.shape}")
