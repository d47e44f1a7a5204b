"""The JKMRC t-family: t_n (%) against t10 (%) for n in :data:`T_FAMILY_N`, and its ``scale``.

The table gives, for a parent of size Y, the product's cumulative passing t_n at Y/n as a function
of t10 (Narayanan & Whiten 1988; Napier-Munn et al. 1996, ch. 4), in % (the JK convention). The
appearance matrix built from these knots is in :mod:`cavefrag.comminution.appearance`.

Batches: the ``scale`` may be a NumPy array (one value per sampled parameter set); it broadcasts to
the leading shape of the t10 arrays the table is read at, and every element gets the same numbers,
bit for bit, as with that element's scalar scale.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import PchipInterpolator

from cavefrag.comminution.batch import row_values
from cavefrag.core import checks

T_FAMILY_N = (2, 4, 25, 50, 75)
"""The t_n curves a t-family table gives besides t10 (passing Y/n, Y = parent size)."""


@dataclass(frozen=True)
class TFamily:
    """t-family table: t_n (%) against t10 (%) for n in ``T_FAMILY_N``, interpolated monotonically.

    Each curve is a PCHIP (monotone cubic) through (0, 0), the table rows and the anchor (100, 100),
    so t10 = 0 means no breakage and t10 → 100 means everything is fine.

    ``scale`` s (> 0; ``ore.t_family.scale``) widens (s > 1) or narrows (s < 1) the product curve
    around t10: t_n' = t10 · (t_n / t10)^s for n in ``T_FAMILY_N`` (:meth:`knots_pct`). It is this
    project's parametrisation of the uncertainty of the t-family shape, one number on top of the
    table (Narayanan & Whiten 1988; Napier-Munn et al. 1996, ch. 4), not a JK convention; s = 1 is
    the table itself. It may be an array (one value per sampled parameter set), broadcast to the
    leading shape of the t10 arrays the table is read at.
    """

    t10_pct: NDArray[np.float64]
    tn_pct: Mapping[int, NDArray[np.float64]]
    scale: float | NDArray[np.float64] = 1.0
    _curves: tuple[PchipInterpolator, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t10 = np.asarray(self.t10_pct, dtype=float)
        if t10.ndim != 1 or t10.size < 1:
            raise ValueError("t_family.t10 must be a non-empty list")
        if set(self.tn_pct) != set(T_FAMILY_N):
            raise ValueError(f"t_family needs exactly the curves {T_FAMILY_N}, got {sorted(self.tn_pct)}")
        if np.any(t10 <= 0.0) or np.any(t10 >= 100.0) or np.any(np.diff(t10) <= 0.0):
            raise ValueError(
                f"t_family.t10 must be strictly increasing within (0, 100) %, got {t10.tolist()}"
            )
        cols = {n: np.asarray(self.tn_pct[n], dtype=float) for n in T_FAMILY_N}
        for n, col in cols.items():
            if col.shape != t10.shape:
                raise ValueError(f"t_family.t{n} must have {t10.size} values like t10, got {col.size}")
            if np.any(col < 0.0) or np.any(col > 100.0):
                raise ValueError(f"t_family.t{n} must lie in [0, 100] %, got {col.tolist()}")
            if np.any(np.diff(col) < 0.0):
                raise ValueError(f"t_family.t{n} is not monotone in t10: {col.tolist()}")
        ordered = np.vstack([cols[2], cols[4], t10, cols[25], cols[50], cols[75]])
        if np.any(np.diff(ordered, axis=0) > 0.0):
            row = int(np.argmax(np.any(np.diff(ordered, axis=0) > 0.0, axis=0)))
            raise ValueError(
                "t_family is not monotone across sizes (need t2 ≥ t4 ≥ t10 ≥ t25 ≥ t50 ≥ t75) "
                f"at t10 = {t10[row]!r}: {ordered[:, row].tolist()}"
            )
        x = np.concatenate([[0.0], t10, [100.0]])
        curves = tuple(PchipInterpolator(x, np.concatenate([[0.0], cols[n], [100.0]])) for n in T_FAMILY_N)
        object.__setattr__(self, "t10_pct", t10)
        object.__setattr__(self, "tn_pct", cols)
        object.__setattr__(
            self, "scale", checks.number_or_array("t_family.scale", self.scale, low=0.0, low_open=True)
        )
        object.__setattr__(self, "_curves", curves)

    def knots_pct(
        self, t10_pct: ArrayLike, *, scale: float | NDArray[np.float64] | None = None
    ) -> NDArray[np.float64]:
        """Product cumulative passing (%) at Y/n for n = 1, 2, 4, 10, 25, 50, 75; shape (..., 7).

        t_n is read off the table's curves at t10 and clipped to [0, 100] %; with a scale s ≠ 1
        (``scale``, default :attr:`scale`) it becomes t10 · (t_n / t10)^s, clipped again (t10 = 0
        stays no breakage). An array s broadcasts to ``t10_pct.shape[:-1]`` (one s per row of
        t10 values, as :func:`~cavefrag.comminution.appearance.product_passing` passes them);
        elements with s = 1 keep the table's t_n exactly. Order across sizes is then enforced
        (t2 ≥ t4 ≥ t10 ≥ t25 …) so the product curve is monotone.
        """
        if scale is None:
            return self._knots(t10_pct, self.scale)
        return self._knots(t10_pct, checks.number_or_array("t_family.scale", scale, low=0.0, low_open=True))

    def _knots(self, t10_pct: ArrayLike, s: float | NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`knots_pct` with a checked scale ``s``."""
        t10 = np.clip(np.asarray(t10_pct, dtype=float), 0.0, 100.0)
        t2, t4, t25, t50, t75 = (np.clip(c(t10), 0.0, 100.0) for c in self._curves)
        if not _all_one(s):
            exponent = row_values("t_family.scale", s, t10.shape)
            t2, t4, t25, t50, t75 = (_widen(t10, tn, exponent) for tn in (t2, t4, t25, t50, t75))
        t4 = np.maximum(t4, t10)
        t2 = np.maximum(t2, t4)
        t25 = np.minimum(t25, t10)
        t50 = np.minimum(t50, t25)
        t75 = np.minimum(t75, t50)
        return np.stack([np.full_like(t10, 100.0), t2, t4, t10, t25, t50, t75], axis=-1)


def _all_one(scale: float | NDArray[np.float64]) -> bool:
    """Whether a t-family scale is 1 everywhere (the table as it is, no transform)."""
    return bool(np.all(scale == 1.0)) if isinstance(scale, np.ndarray) else scale == 1.0


def _widen(
    t10: NDArray[np.float64], tn: NDArray[np.float64], exponent: NDArray[np.float64]
) -> NDArray[np.float64]:
    """t10 · (t_n / t10)^s clipped to [0, 100] % (:class:`TFamily` ``scale``); t_n where s = 1 or t10 = 0."""
    ratio = np.divide(tn, t10, out=np.zeros_like(tn), where=t10 > 0.0)
    widened = np.clip(t10 * np.power(ratio, exponent), 0.0, 100.0)
    return np.where(exponent == 1.0, tn, widened)


__all__ = ["T_FAMILY_N", "TFamily"]
