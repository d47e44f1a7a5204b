"""The comminution rows of ``benchmarks/stability_table.py``: 3, t10 at saturation and zero energy; 4, Hardin
compression at extreme stress and void ratio; 5, a crusher with K1 ≈ K2; 6, feeds with empty classes and
zero-mass streams."""

from __future__ import annotations

import numpy as np
from stability_common import GRID, PRIMARY, Row, mass_report, outcome

from cavefrag.comminution import psd
from cavefrag.comminution.breakage import OreBreakage, impact_breakage
from cavefrag.comminution.circuit import run_flowsheet
from cavefrag.comminution.compression import HardinParameters, compression_breakage, largest_size_m
from cavefrag.comminution.devices import Crusher, Grizzly, Screen
from cavefrag.comminution.drops import OreBin, TransferPoint
from tests.stability_cases import (
    ALL_IN_ONE_CLASS,
    CRUSHER_BREAKING_LITTLE,
    CRUSHER_K1_CLOSE_TO_K2,
    CRUSHER_K1_NOT_BELOW_K2,
    EMPTY_CLASSES,
    HARDIN_EXTREMES,
    HARDIN_LIMITS,
    IMPACT_EXTREMES,
    NOT_A_PSD,
    ZERO_MASS,
)

# -- 3, 4 ------------------------------------------------------------------------------------------


def breakage_rows(rock: OreBreakage) -> list[Row]:
    energies = np.array([0.0, 1e-300, 1.0, 1e3, 1e6, 1e300, np.inf])
    products = impact_breakage(GRID, np.broadcast_to(PRIMARY, (energies.size, GRID.n)), energies, rock)
    monotone = bool(np.all(np.diff(psd.passing(products), axis=0) >= -1e-12))
    unchanged = bool(np.array_equal(products[0], PRIMARY))
    t10_end = float(rock.t10_pct(np.inf, 1.0))
    observed = (
        f"{mass_report(products, PRIMARY)}; finer with E: {monotone}; E = 0 unchanged: {unchanged}; "
        f"t10(∞) = {t10_end:g} % = A"
    )
    return [
        Row(
            "3 t10 saturation",
            "JK impact breakage (eq. 2)",
            "E = 0, 1e-300, 1, 1e3, 1e6, 1e300, ∞ J/kg",
            "finite, mass conserved, monotone; t10 → A",
            observed,
            IMPACT_EXTREMES.node("jk", "no_t1_knot"),
            r"^finite True; \|mass − 1\| ≤ \d\.\de-1[3-9]; .*finer with E: True; E = 0 unchanged: True",
        ),
    ]


def hardin_rows() -> list[Row]:
    rock = HardinParameters(strength_pa=20e6, n_b=1.0, void_ratio_ref=0.6, void_ratio_exponent=1.0)
    stresses = [0.0, 1e-300, 1.0, 20e6, 1e12, 1e300]
    fractal = psd.fractal(GRID, float(largest_size_m(GRID, PRIMARY)), 2.5)
    envelope = np.maximum(psd.passing(fractal), psd.passing(PRIMARY))
    rows = []
    for void in (1e-300, 0.6, 1e6):
        products = np.stack([compression_breakage(GRID, PRIMARY, s, void, rock) for s in stresses])
        beyond = float(np.max(psd.passing(products) - envelope))
        rows.append(
            Row(
                "4 Hardin extremes",
                "Hardin B_r + fractal shift",
                f"σ_oct = 0 … 1e300 Pa, e = {void:g}",
                "finite, mass conserved, between feed and fractal grading",
                f"{mass_report(products, PRIMARY)}; finer than the envelope by ≤ {max(beyond, 0.0):.1e}",
                HARDIN_EXTREMES.node(repr(void)),
                r"^finite True; \|mass − 1\| ≤ .*envelope by ≤ 0\.0e\+00",
            )
        )
    rows.append(
        Row(
            "4 Hardin extremes",
            "Hardin B_r",
            "e = 0",
            "refused",
            outcome(lambda: str(compression_breakage(GRID, PRIMARY, 1e6, 0.0, rock))),
            HARDIN_LIMITS.node(),
            r"^ValueError: void_ratio must be finite and > 0, got 0.0",
        )
    )
    return rows


# -- 5, 6 ------------------------------------------------------------------------------------------


def crusher_rows(rock: OreBreakage) -> list[Row]:
    def crush(k1: float, k2: float, t10: float = 20.0) -> str:
        with np.errstate(all="raise"):
            product = Crusher(name="cone", ore=rock, k1_m=k1, k2_m=k2, t10_pct=t10).apply(GRID, PRIMARY)
        return mass_report(product[None, :], PRIMARY) + "; no floating-point warning"

    ok = r"^finite True; \|mass − 1\| ≤ .*no floating-point warning"
    return [
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K1 = K2 = 0.1 m",
            "refused",
            outcome(lambda: crush(0.1, 0.1)),
            CRUSHER_K1_NOT_BELOW_K2.node("k1-equals-k2"),
            r"^ValueError: crusher 'cone': k1_m \(0.1\) must be",
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K1 = 0.2 m > K2 = 0.1 m",
            "refused",
            outcome(lambda: crush(0.2, 0.1)),
            CRUSHER_K1_NOT_BELOW_K2.node("k1-above-k2"),
            r"^ValueError: crusher 'cone': k1_m \(0.2\) must be smaller",
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K2 = next float above K1 = 0.1 m",
            "sharp classifier",
            outcome(lambda: crush(0.1, float(np.nextafter(0.1, 1.0)))),
            CRUSHER_K1_CLOSE_TO_K2.node("next-float"),
            ok,
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "K1 = 1e-300 m, K2 − K1 subnormal",
            "sharp classifier",
            outcome(lambda: crush(1e-300, float(np.nextafter(1e-300, 1.0)))),
            CRUSHER_K1_CLOSE_TO_K2.node("subnormal-gap"),
            ok,
        ),
        Row(
            "5 crusher K1 ≈ K2",
            "Whiten crusher",
            "t10 = 1e-12 % (1 − B_jj C_j → 0)",
            "mass conserved",
            outcome(lambda: crush(0.1, 0.3, 1e-12)),
            CRUSHER_BREAKING_LITTLE.node("1e-12", "t1_knot"),
            ok,
        ),
    ]


def empty_class_rows(rock: OreBreakage) -> list[Row]:
    devices = [
        Screen(name="screen", d50c_m=0.2, alpha=3.0, bypass=0.1),
        Grizzly(
            name="grizzly",
            d50c_m=0.5,
            alpha=3.0,
            oversize=(Crusher(name="breaker", ore=rock, k1_m=0.3, k2_m=0.8, t10_pct=10.0),),
        ),
        Crusher(name="crusher", ore=rock, k1_m=0.1, k2_m=0.3, t10_pct=20.0),
        TransferPoint(name="transfer", ore=rock, drop_height_m=5.0, count=2),
        OreBin(name="bin", ore=rock, drop_height_m=10.0),
    ]
    gappy = PRIMARY.copy()
    gappy[1::2] = 0.0
    feeds = [np.eye(GRID.n)[0], np.eye(GRID.n)[GRID.n // 2], np.eye(GRID.n)[-1], gappy / gappy.sum()]
    products = np.stack([d.apply(GRID, f) for f in feeds for d in devices])
    coarser = max(
        float(np.max(psd.passing(f) - psd.passing(d.apply(GRID, f)))) for f in feeds for d in devices
    )
    error = float(np.max(np.abs(products.sum(axis=1) - 1.0)))
    finite = bool(np.all(np.isfinite(products)))
    observed = f"finite {finite}; |mass − 1| ≤ {error:.1e}; coarser ≤ {max(coarser, 0.0):.1e}"
    top = psd.summary_statistics(GRID, np.eye(GRID.n)[0])
    return [
        Row(
            "6 empty classes",
            "every device (screen, grizzly + breaker, crusher, transfer, bin)",
            "all mass in the top, a middle or the pan class; every other class empty",
            "finite, mass conserved",
            observed,
            EMPTY_CLASSES.node("crusher", "all-in-top"),
            r"^finite True; \|mass − 1\| ≤ (0\.0e\+00|\d\.\de-1[2-9]); coarser ≤ (0\.0e\+00|\d\.\de-1[2-9])$",
        ),
        Row(
            "6 empty classes",
            "run_flowsheet",
            "zero-mass stream",
            "refused",
            outcome(lambda: str(run_flowsheet(GRID, np.zeros(GRID.n), devices))),
            ZERO_MASS.node("crusher"),
            r"^ValueError: feed mass fractions must sum to 1, got 0.0$",
        ),
        Row(
            "6 empty classes",
            "size_at_passing (P80)",
            "zero-mass stream (was: 4 m, the top sieve)",
            "refused",
            outcome(lambda: f"{psd.size_at_passing(GRID, np.zeros(GRID.n), 0.8):g} m"),
            NOT_A_PSD.node("zero-mass"),
            r"^ValueError: size_at_passing PSD mass fractions must sum to 1, got 0.0",
        ),
        Row(
            "6 empty classes",
            "summary_statistics (P50, P80)",
            "30 % of a PSD (was: P80 = 2.4e8 m)",
            "refused",
            outcome(lambda: str(psd.summary_statistics(GRID, 0.3 * PRIMARY))),
            NOT_A_PSD.node("unnormalised"),
            r"^ValueError: .*must sum to 1, got 0.3",
        ),
        Row(
            "6 empty classes",
            "summary_statistics (P50, P80)",
            "all mass in the top class [2.83, 4) m",
            "inside the class",
            f"P50 {top['p50_m']:.3g} m, P80 {top['p80_m']:.3g} m",
            ALL_IN_ONE_CLASS.node("top"),
            r"^P50 3\.\d+ m, P80 3\.\d+ m",
        ),
    ]
