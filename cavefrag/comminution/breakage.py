"""JKMRC impact breakage: t10(E) (paper eq. 2), Shi–Kojovic size effect, t-family, appearance matrix.

Percentages: t10, A and the t-family table are in % (the JK convention) and named ``*_pct``.
Specific energies are J/kg inside; b is in t/kWh and converted here (``energy.J_PER_KG_PER_KWH_PER_T``).
The product curve of a parent is rebuilt from its t_n by one of two named conventions,
:data:`APPEARANCE_CONVENTIONS` (``docs/t_family_conventions.md``): ``no_t1_knot`` for low-energy
events, ``t1_knot`` (JK-style) for crushers; :class:`Appearance` says which applies to what.

Batches: A, b and the t-family ``scale`` may be NumPy arrays (one value per sampled parameter set,
:meth:`OreBreakage.with_values`); they broadcast to the leading shape ``(...)`` of the ``(..., n)``
arrays processed, and every element of a batch gets the same numbers, bit for bit, as a call with
that element's scalar parameters.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline, PchipInterpolator

from cavefrag.comminution.energy import kwh_per_t_from_j_per_kg
from cavefrag.comminution.psd import SizeGrid, retained_from_passing
from cavefrag.core import checks
from cavefrag.core.constants import ELEMENT_CHUNK

T_FAMILY_N = (2, 4, 25, 50, 75)
"""The t_n curves a t-family table gives besides t10 (passing Y/n, Y = parent size)."""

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


def _specific_energy(values: ArrayLike) -> NDArray[np.float64]:
    """Specific energies (J/kg) as an array: NaN and negative values refused, +inf allowed (t10 → A)."""
    energy = np.asarray(values, dtype=float)
    bad = np.isnan(energy) | (energy < 0.0)
    if np.any(bad):
        raise ValueError(f"specific energy must be ≥ 0 J/kg, got {float(energy[bad].flat[0])!r}")
    return energy


def t10_jk_pct(
    specific_energy_j_per_kg: ArrayLike,
    a_pct: float | NDArray[np.float64],
    b_t_per_kwh: float | NDArray[np.float64],
) -> NDArray[np.float64]:
    """Eq. (2): t10 = A (1 − exp(−b·Ecs)) with Ecs in kWh/t (converted from J/kg here).

    A and b may be arrays (checked elementwise); they broadcast with the energy (NumPy rules).
    """
    a_pct, b_t_per_kwh = _check_ab(a_pct, b_t_per_kwh)
    energy = _specific_energy(specific_energy_j_per_kg)
    ecs = kwh_per_t_from_j_per_kg(energy)
    return a_pct * -np.expm1(-b_t_per_kwh * ecs)


def t10_shi_kojovic_pct(
    specific_energy_j_per_kg: ArrayLike,
    size_m: ArrayLike,
    m_pct: float | NDArray[np.float64],
    f_mat_kg_per_j_m: float,
    e_min_j_per_kg: float = 0.0,
    impacts: float = 1.0,
) -> NDArray[np.float64]:
    """Shi & Kojovic (2007): t10 = M {1 − exp[−f_mat · x · k · (Ecs − E_min)]}, SI units.

    x is the particle size (m), Ecs and E_min in J/kg, f_mat in kg/(J·m), k the number of impacts.
    Energies below E_min give no breakage. With k = 1 and E_min = 0 this is eq. (2) with
    b [t/kWh] = 3600 · f_mat · x. M may be an array (broadcast with the energy and size).
    """
    m_pct, f_mat_kg_per_j_m = _check_ab(m_pct, f_mat_kg_per_j_m)
    checks.non_negative("e_min_j_per_kg", e_min_j_per_kg)
    excess = np.maximum(_specific_energy(specific_energy_j_per_kg) - e_min_j_per_kg, 0.0)
    return m_pct * -np.expm1(-f_mat_kg_per_j_m * np.asarray(size_m, dtype=float) * impacts * excess)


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
        t10 values, as :func:`product_passing` passes them); elements with s = 1 keep the table's
        t_n exactly. Order across sizes is then enforced (t2 ≥ t4 ≥ t10 ≥ t25 …) so the product
        curve is monotone.
        """
        if scale is None:
            return self._knots(t10_pct, self.scale)
        return self._knots(t10_pct, checks.number_or_array("t_family.scale", scale, low=0.0, low_open=True))

    def _knots(self, t10_pct: ArrayLike, s: float | NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`knots_pct` with a checked scale ``s``."""
        t10 = np.clip(np.asarray(t10_pct, dtype=float), 0.0, 100.0)
        t2, t4, t25, t50, t75 = (np.clip(c(t10), 0.0, 100.0) for c in self._curves)
        if not _all_one(s):
            exponent = _row_values("t_family.scale", s, t10.shape)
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


def _row_values(
    name: str, values: float | NDArray[np.float64], shape: tuple[int, ...]
) -> NDArray[np.float64]:
    """``values`` (a scalar, or an array broadcasting to ``shape[:-1]``) laid out contiguously over
    ``shape``, the same per row: one operand layout whatever the batch, so each element gets the
    same bits as alone."""
    v = np.asarray(values, dtype=float)
    if v.ndim:
        lead = shape[:-1]
        if not _broadcasts(v.shape, lead):
            raise ValueError(f"{name} of shape {v.shape} does not broadcast to the leading shape {lead}")
        v = v[..., None]
    return np.broadcast_to(v, shape).copy()  # C order, 0-d kept


def _broadcasts(shape: tuple[int, ...], lead: tuple[int, ...]) -> bool:
    """Whether an array of ``shape`` broadcasts to ``lead`` (without growing it)."""
    try:
        return np.broadcast_shapes(shape, lead) == lead
    except ValueError:
        return False


def _widen(
    t10: NDArray[np.float64], tn: NDArray[np.float64], exponent: NDArray[np.float64]
) -> NDArray[np.float64]:
    """t10 · (t_n / t10)^s clipped to [0, 100] % (:class:`TFamily` ``scale``); t_n where s = 1 or t10 = 0."""
    ratio = np.divide(tn, t10, out=np.zeros_like(tn), where=t10 > 0.0)
    widened = np.clip(t10 * np.power(ratio, exponent), 0.0, 100.0)
    return np.where(exponent == 1.0, tn, widened)


@dataclass(frozen=True)
class OreBreakage:
    """An ore's impact-breakage parameters: JK A (%), b (t/kWh), t-family, optional Shi–Kojovic size effect.

    With ``f_mat_kg_per_j_m`` set, t10 depends on the parent size (Shi & Kojovic 2007) with M = A;
    otherwise eq. (2) applies to every size.

    A, b and ``t_family.scale`` may be arrays (a batch of sampled parameter sets, built with
    :meth:`with_values`), checked elementwise; they must broadcast together and, in
    :func:`impact_breakage`, to the leading shape of the PSDs broken.
    """

    a_pct: float | NDArray[np.float64]
    b_t_per_kwh: float | NDArray[np.float64]
    t_family: TFamily
    f_mat_kg_per_j_m: float | None = None
    e_min_j_per_kg: float = 0.0
    appearance: Appearance = Appearance()

    def __post_init__(self) -> None:
        a, b = _check_ab(self.a_pct, self.b_t_per_kwh)
        for key, value in (("a_pct", a), ("b_t_per_kwh", b)):
            if isinstance(value, np.ndarray):  # scalars are kept as given
                object.__setattr__(self, key, value)
        try:
            np.broadcast_shapes(np.shape(a), np.shape(b), np.shape(self.t_family.scale))
        except ValueError:
            raise ValueError(
                f"ore parameter arrays do not broadcast together: a_pct {np.shape(a)}, "
                f"b_t_per_kwh {np.shape(b)}, t_family.scale {np.shape(self.t_family.scale)}"
            ) from None

    def with_values(
        self,
        *,
        a_pct: float | NDArray[np.float64] | None = None,
        b_t_per_kwh: float | NDArray[np.float64] | None = None,
        t_family_scale: float | NDArray[np.float64] | None = None,
    ) -> OreBreakage:
        """A copy with A (%), b (t/kWh) and/or the t-family scale replaced (``None``: kept).

        Values may be floats or arrays (e.g. shape (S,) for S sampled parameter sets): this is how a
        batch ore is made for :func:`impact_breakage` and the handling-circuit devices.
        """
        changes: dict[str, Any] = {}
        if a_pct is not None:
            changes["a_pct"] = a_pct
        if b_t_per_kwh is not None:
            changes["b_t_per_kwh"] = b_t_per_kwh
        if t_family_scale is not None:
            changes["t_family"] = dataclasses.replace(self.t_family, scale=t_family_scale)
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_config(cls, ore: Mapping[str, Any]) -> OreBreakage:
        """From the validated ``ore`` section (A, b, t-family table, size effect, appearance conventions)."""
        table = ore["t_family"]
        t_family = TFamily(
            np.asarray(table["t10"], float),
            {n: np.asarray(table[f"t{n}"], float) for n in T_FAMILY_N},
            scale=table.get("scale", 1.0),
        )
        size_effect = ore.get("size_effect", {})
        shi_kojovic = size_effect.get("model", "none") == "shi_kojovic"
        return cls(
            a_pct=ore["a_pct"],
            b_t_per_kwh=ore["b_t_per_kwh"],
            t_family=t_family,
            f_mat_kg_per_j_m=size_effect["f_mat_kg_per_j_m"] if shi_kojovic else None,
            e_min_j_per_kg=size_effect.get("e_min_j_per_kg", 0.0),
            appearance=Appearance(**ore.get("appearance", {})),
        )

    def t10_pct(self, specific_energy_j_per_kg: ArrayLike, size_m: ArrayLike) -> NDArray[np.float64]:
        """t10 (%) for the given specific energy (J/kg) and parent size (m), broadcast together (and
        with array A, b by NumPy rules)."""
        energy = np.asarray(specific_energy_j_per_kg, dtype=float)
        if self.f_mat_kg_per_j_m is None:
            return np.broadcast_to(
                t10_jk_pct(energy, self.a_pct, self.b_t_per_kwh),
                np.broadcast_shapes(
                    energy.shape, np.shape(size_m), np.shape(self.a_pct), np.shape(self.b_t_per_kwh)
                ),
            ).copy()
        return t10_shi_kojovic_pct(energy, size_m, self.a_pct, self.f_mat_kg_per_j_m, self.e_min_j_per_kg)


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
        if not _broadcasts(scale.shape, lead):
            raise ValueError(
                f"t_family.scale of shape {scale.shape} does not broadcast to the leading shape {lead}"
            )
        scale = np.broadcast_to(scale, lead).reshape(-1)
    knots = t_family._knots(flat[:, :1] if same else flat, scale) / 100.0
    return np.moveaxis(_passing_by_sieve(grid, knots, convention), -1, 0).reshape(*lead, n, n)


def _passing_by_sieve(grid: SizeGrid, knots: NDArray[np.float64], convention: str) -> NDArray[np.float64]:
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


def impact_breakage(
    grid: SizeGrid,
    retained: ArrayLike,
    specific_energy_j_per_kg: ArrayLike,
    ore: OreBreakage,
    *,
    convention: str | None = None,
) -> NDArray[np.float64]:
    """Break every element's PSD once with its own specific energy (J/kg), vectorised in chunks.

    ``retained`` is (..., n), ``specific_energy_j_per_kg`` broadcasts to the leading shape (...),
    and so do the ore's A, b and t-family scale when they are arrays (a batch of parameter sets):
    each element breaks with its own energy, A, b and scale. Each parent class gets t10 from the ore
    at that energy and its representative size (eq. 2, Napier-Munn et al. 1996; or Shi–Kojovic with
    M = A). ``convention`` defaults to the ore's ``appearance.low_energy``.
    """
    convention = ore.appearance.low_energy if convention is None else check_convention(convention)
    psd = np.asarray(retained, dtype=float)
    lead = psd.shape[:-1]
    energy = np.broadcast_to(np.asarray(specific_energy_j_per_kg, dtype=float), lead)
    flat_psd = psd.reshape(-1, grid.n)
    flat_energy = energy.reshape(-1)
    params = [
        _flat_parameter(name, value, lead)
        for name, value in (
            ("a_pct", ore.a_pct),
            ("b_t_per_kwh", ore.b_t_per_kwh),
            ("t_family.scale", ore.t_family.scale),
        )
    ]
    out = np.empty_like(flat_psd)
    for start in range(0, flat_psd.shape[0], ELEMENT_CHUNK):
        stop = start + ELEMENT_CHUNK
        a, b, scale = (p[start:stop] if isinstance(p, np.ndarray) else p for p in params)
        knots = _parent_knots_pct(grid, ore, flat_energy[start:stop], a, b, scale) / 100.0
        cum = _passing_by_sieve(grid, knots, convention)  # C[i, j, e]
        out[start:stop] = retained_from_passing(_matvec(cum, flat_psd[start:stop].T).T)
    return out.reshape(psd.shape)


def _flat_parameter(name: str, value: float | NDArray[np.float64], lead: tuple[int, ...]) -> Any:
    """A scalar ore parameter as it is; an array one broadcast to ``lead`` and flattened like the elements."""
    if not isinstance(value, np.ndarray):
        return value
    if not _broadcasts(value.shape, lead):
        raise ValueError(
            f"ore {name} of shape {value.shape} does not broadcast to the leading shape {lead} of the PSDs"
        )
    return np.broadcast_to(value, lead).reshape(-1)


def _parent_knots_pct(
    grid: SizeGrid,
    ore: OreBreakage,
    energy_j_per_kg: NDArray[np.float64],
    a_pct: Any,
    b_t_per_kwh: Any,
    scale: Any,
) -> NDArray[np.float64]:
    """t-family knots (%) of each element's parents, (e, 1, 7) without the size effect (eq. 2 gives every
    class the same t10, so one set per element), (e, n, 7) with Shi–Kojovic (t10 per parent size).
    ``a_pct``, ``b_t_per_kwh`` and ``scale`` are the ore's scalars or one value per element (e,)."""
    if ore.f_mat_kg_per_j_m is None:
        t10 = t10_jk_pct(energy_j_per_kg, a_pct, b_t_per_kwh)[:, None]
    else:
        m_pct = a_pct[:, None] if isinstance(a_pct, np.ndarray) else a_pct
        t10 = t10_shi_kojovic_pct(
            energy_j_per_kg[:, None],
            grid.representative_m[None, :],
            m_pct,
            ore.f_mat_kg_per_j_m,
            ore.e_min_j_per_kg,
        )
    return ore.t_family._knots(t10, scale)


def _matvec(cum: NDArray[np.float64], feed: NDArray[np.float64]) -> NDArray[np.float64]:
    """Passing P[i, e] = Σ_j C[i, j, e] f[j, e]: the feed's own passing (C = 1 for i ≤ j) plus each
    parent's product below its class, added in class order, so each element's result is the same bit
    for bit however many elements are computed together."""
    total = np.flip(np.cumsum(np.flip(feed, axis=0), axis=0), axis=0)
    for j in range(feed.shape[0] - 1):
        total[j + 1 :] += cum[j + 1 :, j, :] * feed[j]
    return total


def _check_ab(a_pct: Any, b: Any) -> tuple[Any, Any]:
    """A in (0, 100] % and b > 0 (or f_mat), each a number or an array checked elementwise; the
    arrays come back as read-only float arrays, scalars as given."""
    a_checked = checks.number_or_array("A (t10 limit, %)", a_pct, low=0.0, high=100.0, low_open=True)
    b_checked = checks.number_or_array("b", b, low=0.0, low_open=True)
    return (
        a_checked if isinstance(a_checked, np.ndarray) else a_pct,
        b_checked if isinstance(b_checked, np.ndarray) else b,
    )


__all__ = [
    "APPEARANCE_CONVENTIONS",
    "NO_T1_KNOT",
    "T1_KNOT",
    "T_FAMILY_N",
    "Appearance",
    "OreBreakage",
    "TFamily",
    "appearance_matrix",
    "break_psd",
    "check_convention",
    "impact_breakage",
    "product_passing",
    "t10_jk_pct",
    "t10_shi_kojovic_pct",
]
