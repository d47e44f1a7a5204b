"""Appearance (breakage) matrices: a parent's product curve rebuilt from its t-family knots.

The product curve of a parent is rebuilt from its t_n (:mod:`cavefrag.comminution.t_family`) by one of
two named conventions, :data:`APPEARANCE_CONVENTIONS` (``docs/t_family_conventions.md``): ``no_t1_knot``
for low-energy events, ``t1_knot`` (JK-style) for crushers; :class:`Appearance` says which applies to
what. Percentages (t10, t_n) are in % (the JK convention) and named ``*_pct``.

Batches: the t-family ``scale`` may be a NumPy array broadcasting to the leading shape ``(...)`` of the
t10 arrays; every element of a batch gets the same numbers, bit for bit, as a call with that element's
scalar scale.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from cavefrag.comminution.batch import broadcasts
from cavefrag.comminution.psd import SizeGrid
from cavefrag.comminution.t_family import TFamily

T1_KNOT = "t1_knot"  # JK-style: t1 = 100 % at Y, natural cubic spline in (ln size, ln passing)
NO_T1_KNOT = "no_t1_knot"  # power laws between the t_n, the t4–t2 law continued up to Y
APPEARANCE_CONVENTIONS = (T1_KNOT, NO_T1_KNOT)

_KNOT_N = np.array([1.0, 2.0, 4.0, 10.0, 25.0, 50.0, 75.0])
_KNOT_LOG = -np.log(_KNOT_N)  # ln(x/Y) at the knots, descending from 0
_TINY = 1e-300  # stands for 0 % passing in log space
_KNOT_U = np.log(_KNOT_N)  # ln(Y/x) at the knots, ascending from 0
# S with M = S y: second derivatives at the knots of the natural cubic spline through (u_k, y_k)
_SPLINE_S = CubicSpline(_KNOT_U, np.eye(_KNOT_U.size), bc_type="natural")(_KNOT_U, 2)


def check_convention(name: str) -> str:
    """``name`` if it is one of :data:`APPEARANCE_CONVENTIONS`, else ``ValueError``."""
    if name not in APPEARANCE_CONVENTIONS:
        raise ValueError(f"appearance convention {name!r} is not one of {', '.join(APPEARANCE_CONVENTIONS)}")
    return name


@dataclass(frozen=True)
class Appearance:
    """Which t-family convention builds B for which event (``ore.appearance``; docs/t_family_conventions.md).

    ``crushers`` (``t1_knot``): crushers and rock breakers, calibrated in JK-style tools (t1 = 100 %
    at Y). ``low_energy`` (``no_t1_knot``): transfers, ore passes, bins, stockpiles, the cave's
    impact and shear, where a vanishing energy must move nothing out of a class.
    """

    crushers: str = T1_KNOT
    low_energy: str = NO_T1_KNOT

    def __post_init__(self) -> None:
        check_convention(self.crushers)
        check_convention(self.low_energy)


def appearance_matrix(
    grid: SizeGrid, t10_pct: ArrayLike, t_family: TFamily, *, convention: str = NO_T1_KNOT
) -> NDArray[np.float64]:
    """Appearance (breakage) matrix B[..., i, j]: fraction of broken parent class j that reports to class i.

    ``t10_pct`` has shape (..., n): one t10 per parent class (and per element on leading axes).
    The parent of class j has the class's geometric-mean size Y_j; its product passes Y_j/n with t_n
    from the t-family (Narayanan & Whiten 1988; Napier-Munn et al. 1996, ch. 4), n = 2 … 75, under
    ``convention`` (``docs/t_family_conventions.md``):

    * ``no_t1_knot``: power laws between knots (straight in log–log, Schuhmann-like); below Y/75 the
      t50–t75 law continues to size 0, above Y/2 the t4–t2 law continues up to Y (capped at 100 %).
      What it leaves unpassed at Y is unbroken or chipped parent and stays in class j: a weak
      impact moves only about t2 out of the class (∝ t10 as t10 → 0).
    * ``t1_knot``: t1 = 100 % at Y and a natural cubic spline through the seven knots in
      (ln size, ln passing), continued below Y/75 along its end tangent (the JK-style crusher
      convention). A broken parent leaves its class faster: ∝ t10^{0.31} on √2 sieves.

    In both the product passes Y/10 with t10 exactly; t10 = 0 gives B = I. Columns sum to 1; B is
    lower triangular. The t_n are those of ``t_family`` with its ``scale`` (an array scale
    broadcasts to ``t10_pct.shape[:-1]``, one per matrix).
    """
    cum = product_passing(grid, t10_pct, t_family, convention=convention)
    lower = np.concatenate([cum[..., 1:, :], np.zeros_like(cum[..., :1, :])], axis=-2)
    return cum - lower


def product_passing(
    grid: SizeGrid, t10_pct: ArrayLike, t_family: TFamily, *, convention: str = NO_T1_KNOT
) -> NDArray[np.float64]:
    """Cumulative passing C[..., i, j] of sieve i by the product of parent class j (see
    :func:`appearance_matrix`, which is its difference along i). 1 for i ≤ j.

    ``no_t1_knot``: every segment is a power law ``K_a · (x / x_a)^m_g`` anchored at a knot a with
    the log–log slope m_g of knot segment g: one gather and one exp per entry. ``t1_knot``: the
    spline's second derivatives are a fixed linear map of the log knots (the knot abscissae ln n are
    the same for every parent), so each entry is five gathers and one exp. Passing is made
    non-increasing down the sieves (the spline dips by < 0.6 % of t_n below t10 ≈ 0.55 %).
    """
    check_convention(convention)
    t10 = np.asarray(t10_pct, dtype=float)
    n = grid.n
    if t10.shape[-1:] != (n,):
        raise ValueError(f"t10_pct must have one value per size class ({n}), got shape {t10.shape}")
    # eq. (2) without the size effect gives every parent class the same t10: one set of knots then
    lead = t10.shape[:-1]
    flat = t10.reshape(-1, n)
    same = bool(np.all(flat == flat[:, :1]))
    scale = t_family.scale
    if isinstance(scale, np.ndarray):
        if not broadcasts(scale.shape, lead):
            raise ValueError(
                f"t_family.scale of shape {scale.shape} does not broadcast to the leading shape {lead}"
            )
        scale = np.broadcast_to(scale, lead).reshape(-1)
    knots = t_family._knots(flat[:, :1] if same else flat, scale) / 100.0
    return np.moveaxis(passing_by_sieve(grid, knots, convention), -1, 0).reshape(*lead, n, n)


def passing_by_sieve(grid: SizeGrid, knots: NDArray[np.float64], convention: str) -> NDArray[np.float64]:
    """:func:`product_passing` laid out C[i, j, e] (sieve, parent, element) from the knot passings
    (fractions) ``knots`` (e, p, 7) of each element's parents, p = n, or p = 1 for the same knots for
    every parent (no size effect).

    With p = 1 the passing of sieve i by parent j depends only on s = ln(x_i / Y_j), so it is
    evaluated once per distinct s (about 2n on a geometric grid instead of n(n − 1)/2) and gathered;
    each entry is the same operations on the same numbers as with p = n. The sieve-major layout
    makes the monotonicity guard (a running minimum down the sieves) and C f contiguous.
    """
    n = grid.n
    log_knots = np.log(np.maximum(knots, _TINY))
    rows, cols = np.tril_indices(n, -1)  # sieve i finer than the top of parent class j
    s = np.log(grid.upper_m[rows] / grid.representative_m[cols])  # ln(x_i / Y_j) < 0
    if knots.shape[-2] == 1:
        s, position = np.unique(s, return_inverse=True)
        parent = np.zeros(s.size, dtype=np.intp)
    else:
        position, parent = np.arange(s.size), cols
    with np.errstate(over="ignore"):
        if convention == T1_KNOT:
            lower = _t1_knot_passing(knots, log_knots, -s, parent)
        else:
            slopes = -np.diff(log_knots, axis=-1) / -np.diff(_KNOT_LOG)  # (e, p, 6): knots g, g+1
            k = np.clip(np.searchsorted(-_KNOT_LOG, -s, side="right") - 1, 1, _KNOT_N.size - 2)
            # above Y/2: the t2–t4 law continued up (anchor t2); below Y/75: the t50–t75 law down
            anchor = np.where(s < _KNOT_LOG[-1], _KNOT_N.size - 1, k)
            lower = knots[:, parent, anchor] * np.exp(slopes[:, parent, k] * (s - _KNOT_LOG[anchor]))
    # one gather builds C: entry (i, j) is value `position` of its pair below the diagonal, else 1
    values = np.empty((s.size + 1, lower.shape[0]))
    np.minimum(lower.T, 1.0, out=values[:-1])
    values[-1] = 1.0
    index = np.full((n, n), s.size, dtype=np.intp)
    index[rows, cols] = position
    cum = np.take(values, index.ravel(), axis=0).reshape(n, n, -1)
    for i in range(1, n):  # guard monotonicity against rounding (= minimum.accumulate down the sieves)
        np.minimum(cum[i - 1], cum[i], out=cum[i])
    return cum


def _t1_knot_passing(
    knots: NDArray[np.float64], log_knots: NDArray[np.float64], u: NDArray[np.float64], cols: NDArray[np.intp]
) -> NDArray[np.float64]:
    """Passing at u = ln(Y/x) for ``t1_knot``; a zero t_n means nothing passes Y/n or finer.

    ln 0 cannot be splined: a zero knot is replaced, for the spline only, by the log–log chord of the
    two knots before it, and the passing is set to 0 from that knot down (from Y when t2 = 0).
    """
    if np.all(knots[..., 1:] > 0.0):
        return np.exp(_spline_log_passing(log_knots, u, cols))
    log_k = log_knots.copy()
    for k in range(2, _KNOT_U.size):
        step = (_KNOT_U[k] - _KNOT_U[k - 1]) / (_KNOT_U[k - 1] - _KNOT_U[k - 2])
        chord = log_k[..., k - 1] + (log_k[..., k - 1] - log_k[..., k - 2]) * step
        log_k[..., k] = np.where(knots[..., k] > 0.0, log_k[..., k], chord)
    first_zero = np.where(knots > 0.0, np.inf, np.r_[0.0, 0.0, _KNOT_U[2:]]).min(axis=-1)  # t2 = 0: from Y
    return np.where(u < first_zero[..., cols], np.exp(_spline_log_passing(log_k, u, cols)), 0.0)


def _spline_log_passing(
    log_knots: NDArray[np.float64], u: NDArray[np.float64], cols: NDArray[np.intp]
) -> NDArray[np.float64]:
    """ln passing at u = ln(Y/x) > 0 on the natural cubic spline through (ln n, ln t_n) of parent ``cols``.

    On knot segment g (h = u_{g+1} − u_g, A = (u_{g+1} − u)/h, B = 1 − A) the spline is
    A y_g + B y_{g+1} + [(A³ − A) M_g + (B³ − B) M_{g+1}] h²/6 with M = S y (natural: M_0 = M_6 = 0);
    beyond Y/75 it is continued linearly with its end slope (y_6 − y_5)/h_5 + h_5 M_5/6.
    """
    last = _KNOT_U.size - 1
    g = np.clip(np.searchsorted(_KNOT_U, u, side="right") - 1, 0, last - 1)
    h = _KNOT_U[g + 1] - _KNOT_U[g]
    a = (_KNOT_U[g + 1] - u) / h
    b = 1.0 - a
    ca, cb = (a**3 - a) * h**2 / 6.0, (b**3 - b) * h**2 / 6.0
    beyond = u > _KNOT_U[last]
    ca = np.where(beyond, (u - _KNOT_U[last]) * h / 6.0, ca)  # here g = last − 1, a < 0, b > 1
    cb = np.where(beyond, 0.0, cb)
    y = log_knots  # knot values and second derivatives M = S y, (..., p, 7), summed in knot order
    m = y[..., :1] * _SPLINE_S[:, 0]
    for k in range(1, _KNOT_U.size):
        m = m + y[..., k : k + 1] * _SPLINE_S[:, k]
    return a * y[..., cols, g] + b * y[..., cols, g + 1] + ca * m[..., cols, g] + cb * m[..., cols, g + 1]


def break_psd(retained: ArrayLike, matrix: ArrayLike) -> NDArray[np.float64]:
    """Product p = B f of one breakage event for PSDs f (..., n) and matrices B (..., n, n)."""
    return np.einsum("...ij,...j->...i", np.asarray(matrix, dtype=float), np.asarray(retained, dtype=float))


__all__ = [
    "APPEARANCE_CONVENTIONS",
    "NO_T1_KNOT",
    "T1_KNOT",
    "Appearance",
    "appearance_matrix",
    "break_psd",
    "check_convention",
    "passing_by_sieve",
    "product_passing",
]
