"""Mass balance of a handling-circuit device: every row of its output keeps the mass of its feed.

Devices and the flowsheet (:mod:`cavefrag.comminution.circuit`) check each output to
:data:`MASS_TOLERANCE` and renormalise round-off away.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cavefrag.comminution.batch import at_index, first_index
from cavefrag.comminution.psd import check_psd

MASS_TOLERANCE = 1e-12
"""Largest mass a device may lose or gain (per unit feed mass) before it is an error."""


def conserve_mass(psd: ArrayLike, mass: ArrayLike, label: str) -> NDArray[np.float64]:
    """Check every row of ``psd`` (..., n) keeps its ``mass`` (a number or one per row) to
    ``MASS_TOLERANCE``; clip round-off negatives, renormalise the rows that are off."""
    out = np.ascontiguousarray(psd, dtype=float)  # each row summed as that row alone
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{label}: output contains non-finite values")
    if np.any(out < -MASS_TOLERANCE):
        raise ValueError(f"{label}: output has a negative mass fraction ({float(out.min())!r})")
    out = np.maximum(out, 0.0)
    total = out.sum(axis=-1)
    mass_in = np.asarray(mass, dtype=float)
    if not np.all(np.abs(total - mass_in) <= MASS_TOLERANCE):
        mass_in, total = np.broadcast_arrays(mass_in, total)
        row = first_index(~(np.abs(total - mass_in) <= MASS_TOLERANCE))
        raise ValueError(
            f"{label} does not conserve mass: {float(mass_in[row])!r} in, {float(total[row])!r} out"
            f"{at_index(row)}"
        )
    differs = total != mass_in
    if np.any(differs):
        ratio = np.divide(mass_in, total, out=np.ones(differs.shape), where=differs)
        out = np.where(differs[..., None], out * ratio[..., None], out)
    return check_psd(out, f"{label} output")


__all__ = ["MASS_TOLERANCE", "conserve_mass"]
