"""The vectorised cave chain against a straightforward reference, element by element and parent by parent.

The reference rebuilds each parent's product curve from its t_n (eq. 2 and the t-family) with plain
interpolation (``np.interp`` in log–log for ``no_t1_knot``, scipy's natural ``CubicSpline`` for
``t1_knot``), applies it sieve by sieve, then Hardin's B_r and the fractal shift written out directly.
The fast path (distinct-offset evaluation, sieve-major gathers, no per-class t10 without the size effect)
must agree to 1e-12 on every PSD.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from cavefrag.comminution import psd
from cavefrag.comminution.appearance import Appearance
from cavefrag.comminution.breakage import OreBreakage
from cavefrag.comminution.compression import HARDIN_MIN_SIZE_M, LARGEST_SIZE_PASSING, HardinParameters
from cavefrag.comminution.energy import J_PER_KG_PER_KWH_PER_T
from cavefrag.hybrid.products import CaveMaterial, ElementLoading, cave_products, specific_energies
from tests.t_family_table import example_t_family

KNOT_N = np.array([1.0, 2.0, 4.0, 10.0, 25.0, 50.0, 75.0])
TOLERANCE = 1e-12


def reference_t10_pct(energy: float, size_m: float, ore: OreBreakage) -> float:
    """Eq. (2), or Shi–Kojovic with the parent size, for one parent."""
    if ore.f_mat_kg_per_j_m is None:
        return ore.a_pct * (1.0 - np.exp(-ore.b_t_per_kwh * energy / J_PER_KG_PER_KWH_PER_T))
    excess = max(energy - ore.e_min_j_per_kg, 0.0)
    return ore.a_pct * (1.0 - np.exp(-ore.f_mat_kg_per_j_m * size_m * excess))


def reference_curve(knots: np.ndarray, convention: str) -> Callable[[float], float]:
    """Fraction of a parent passing Y/e^u (u = ln(Y/x) > 0) from its knots (fractions at Y/n)."""
    ln_n, ln_t = np.log(KNOT_N), np.log(knots)
    if convention == "no_t1_knot":  # power laws between Y/2 … Y/75, the end laws continued both ways
        top = (ln_t[2] - ln_t[1]) / (ln_n[2] - ln_n[1])
        tail = (ln_t[-1] - ln_t[-2]) / (ln_n[-1] - ln_n[-2])

        def power_laws(u: float) -> float:
            if u <= ln_n[1]:
                return float(np.exp(ln_t[1] + top * (u - ln_n[1])))
            if u >= ln_n[-1]:
                return float(np.exp(ln_t[-1] + tail * (u - ln_n[-1])))
            return float(np.exp(np.interp(u, ln_n[1:], ln_t[1:])))

        return power_laws
    spline = CubicSpline(ln_n, ln_t, bc_type="natural")  # t1 = 100 % at Y

    def knotted(u: float) -> float:
        if u > ln_n[-1]:  # continued along the end tangent
            return float(np.exp(spline(ln_n[-1]) + spline(ln_n[-1], 1) * (u - ln_n[-1])))
        return float(np.exp(spline(u)))

    return knotted


def reference_break(grid: psd.SizeGrid, feed: np.ndarray, energy: float, ore: OreBreakage) -> np.ndarray:
    """One breakage event of one PSD: C[i, j] sieve by sieve (≤ 1), made non-increasing down the sieves."""
    if energy == 0.0:
        return feed.copy()
    n = grid.n
    cum = np.ones((n, n))
    for j in range(n):
        y = grid.representative_m[j]
        knots = ore.t_family.knots_pct(reference_t10_pct(energy, y, ore)) / 100.0
        curve = reference_curve(knots, ore.appearance.low_energy)
        for i in range(j + 1, n):
            cum[i, j] = min(curve(np.log(y / grid.upper_m[i])), 1.0, cum[i - 1, j])
    passing = cum @ feed
    return passing - np.append(passing[1:], 0.0)


def reference_compress(
    grid: psd.SizeGrid,
    feed: np.ndarray,
    stress_pa: float,
    void_ratio: float,
    hardin: HardinParameters,
    dim: float,
) -> np.ndarray:
    """Hardin's B_r = S^n/(1 + S^n), S = (σ/σ_s)(e/e_ref)^κ, and the shift toward max(F_u, F_0)."""
    s = (stress_pa / hardin.strength_pa) * (void_ratio / hardin.void_ratio_ref) ** hardin.void_ratio_exponent
    b_r = s**hardin.n_b / (1.0 + s**hardin.n_b)
    cum0 = np.cumsum(feed[::-1])[::-1]
    d_max = grid.upper_m[max(i for i in range(grid.n) if cum0[i] >= LARGEST_SIZE_PASSING)]
    fractal = np.minimum(grid.upper_m / d_max, 1.0) ** (3.0 - dim)
    fractal[0] = 1.0
    ultimate_cum = np.maximum(fractal, cum0)
    ultimate = ultimate_cum - np.append(ultimate_cum[1:], 0.0)
    weights = np.maximum(np.log10(grid.representative_m / HARDIN_MIN_SIZE_M), 0.0)
    b_p0, b_pu = feed @ weights, ultimate @ weights
    w = np.clip(b_r * b_p0 / (b_p0 - b_pu), 0.0, 1.0) if b_p0 > b_pu else 0.0
    return (1.0 - w) * feed + w * ultimate


def reference_chain(
    grid: psd.SizeGrid, primary: np.ndarray, loading: ElementLoading, material: CaveMaterial
) -> dict[str, np.ndarray]:
    impact_e, shear_e = specific_energies(loading, material)
    out: dict[str, list[np.ndarray]] = {"cave_impact": [], "cave_shear": [], "drawpoint": []}
    for k in range(impact_e.size):
        impact = reference_break(grid, primary, float(impact_e[k]), material.ore)
        shear = reference_break(grid, impact, float(shear_e[k]), material.ore)
        compressed = reference_compress(
            grid,
            shear,
            float(loading.octahedral_stress_pa[k]),
            float(loading.void_ratio[k]),
            material.hardin,
            material.fractal_dimension,
        )
        for stage, value in zip(out, (impact, shear, compressed), strict=True):
            out[stage].append(value)
    return {stage: np.array(rows) for stage, rows in out.items()}


def random_loading(n: int, seed: int) -> ElementLoading:
    rng = np.random.default_rng(seed)
    zero = rng.uniform(size=(3, n)) < 0.15  # some elements see no air gap, no shear, no stress
    return ElementLoading(
        fall_height_m=np.where(zero[0], 0.0, rng.uniform(0.0, 40.0, n)),
        normal_stress_pa=rng.lognormal(np.log(1.0e6), 0.5, n),
        shear_strain=np.where(zero[1], 0.0, rng.uniform(0.0, 8.0, n)),
        octahedral_stress_pa=np.where(zero[2], 0.0, rng.lognormal(np.log(4.0e6), 0.7, n)),
        void_ratio=rng.uniform(0.4, 0.8, n),
    )


def material_with(convention: str, f_mat: float | None) -> CaveMaterial:
    ore = OreBreakage(
        62.0, 0.9, example_t_family(), f_mat_kg_per_j_m=f_mat, appearance=Appearance(low_energy=convention)
    )
    hardin = HardinParameters(strength_pa=3.0e7, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
    return CaveMaterial(
        ore, hardin, shear_efficiency_xi=0.05, bulk_density_kg_m3=1755.0, fractal_dimension=2.8
    )


GRIDS = {
    "sqrt2": psd.sieve_series(5.0, 1e-4),
    "fourth_root2": psd.sieve_series(5.0, 1e-4, 2.0**0.25),
    "irregular": psd.SizeGrid(np.sort(np.random.default_rng(7).uniform(1e-4, 5.0, 25))[::-1]),
}


@pytest.mark.parametrize("grid_name", sorted(GRIDS))
@pytest.mark.parametrize("convention", ["no_t1_knot", "t1_knot"])
@pytest.mark.parametrize("f_mat", [None, 2.0e-3])
def test_cave_products_equal_the_element_by_element_reference(grid_name, convention, f_mat):
    grid = GRIDS[grid_name]
    primary = psd.rosin_rammler(grid, 0.6, 1.1)
    material = material_with(convention, f_mat)
    loading = random_loading(12, seed=len(grid_name))
    fast = cave_products(grid, primary, loading, material)
    slow = reference_chain(grid, primary, loading, material)
    for stage in slow:
        np.testing.assert_allclose(fast[stage], slow[stage], rtol=0.0, atol=TOLERANCE, err_msg=stage)
    assert not np.allclose(fast["cave_shear"], fast["cave_impact"], atol=1e-3)  # the chain does break


def test_an_element_gets_the_same_bits_alone_or_in_a_batch():
    grid = GRIDS["sqrt2"]
    primary = psd.rosin_rammler(grid, 0.6, 1.1)
    loading = random_loading(3000, seed=11)  # more than one chunk of the breakage
    for material in (material_with("no_t1_knot", None), material_with("t1_knot", 2.0e-3)):
        batch = cave_products(grid, primary, loading, material)
        for k in (0, 5, 2047, 2048, 2999):
            alone = cave_products(
                grid,
                primary,
                ElementLoading(**{f: v[k : k + 1] for f, v in loading.__dict__.items()}),
                material,
            )
            for stage, rows in batch.items():
                np.testing.assert_array_equal(alone[stage][0], rows[k], err_msg=f"{stage} element {k}")


def test_no_energy_leaves_the_feed_bit_for_bit():
    grid = GRIDS["sqrt2"]
    primary = psd.rosin_rammler(grid, 0.6, 1.1)
    loading = dataclasses.replace(
        random_loading(50, seed=3), fall_height_m=np.zeros(50), shear_strain=np.zeros(50)
    )
    out = cave_products(grid, primary, loading, material_with("no_t1_knot", None))
    np.testing.assert_array_equal(out["cave_impact"], np.broadcast_to(primary, (50, grid.n)))
    np.testing.assert_array_equal(out["cave_shear"], out["cave_impact"])
