"""The tests that pin the stability cases (docs/design.md §10, issue 8 item 3): one table, read by the
tests and by ``benchmarks/stability_table.py``.

Each failure mode of a method (a timestep past the critical time, an attrition fit without decay, t10 at
saturation, Hardin compression at extreme stress, a crusher with K1 ≈ K2, PSDs with empty classes, a flat
back-analysis misfit, a hung-up drawpoint, a sector past the machine's memory, LIGGGHTS stopped by a signal)
is pinned by a pytest test. A :class:`PinnedTest` names that test once: its file, its function and the ids
of its parametrize axes. The tests take explicit parametrize ids from here (``ids=NO_DECAY.ids()``); ids
pytest makes from the values themselves (appearance conventions, device names, floats) are listed here as
pytest writes them. The benchmark builds the node id of each row it reports with :meth:`PinnedTest.node`,
which refuses an id the test does not have, so no node id is written by hand.
``tests/test_stability_cases.py`` collects the files named here and checks that each test has exactly
the nodes this table gives it.

Data only, with the tests (the library holds no test names): it imports nothing of the package; the
benchmark's rows put the repository root on their path to read it (``benchmarks/stability_common.py``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

APPEARANCE_IDS = ("t1_knot", "no_t1_knot")
"""pytest's ids of ``cavefrag.comminution.appearance.APPEARANCE_CONVENTIONS`` as a parametrize axis."""
DEVICE_IDS = ("screen", "grizzly", "crusher", "transfer", "bin", "stockpile")
"""The names of the devices every device test of the stability cases runs (``tests/comminution/``)."""


@dataclass(frozen=True)
class PinnedTest:
    """A pytest test that pins a stability case.

    ``path`` is its file from the repository root, ``function`` its name and ``axes`` the ids of its
    parametrize decorators, the one nearest the function first (pytest joins one id of each with ``-``
    in that order). A test without parametrize has no axes.
    """

    path: str
    function: str
    axes: tuple[tuple[str, ...], ...] = ()

    def ids(self, axis: int = 0) -> list[str]:
        """The ids of one parametrize axis, for ``pytest.mark.parametrize(..., ids=...)``."""
        return list(self.axes[axis])

    def node(self, *ids: str) -> str:
        """The pytest node id of the test with one id of each axis; an id the test lacks is refused."""
        if len(ids) != len(self.axes) or any(i not in axis for i, axis in zip(ids, self.axes, strict=True)):
            raise ValueError(f"{self.path}::{self.function} has no case {list(ids)} (its axes: {self.axes})")
        return f"{self.path}::{self.function}" + (f"[{'-'.join(ids)}]" if ids else "")

    def nodes(self) -> list[str]:
        """Every node id of the test: one for each combination of its axes' ids."""
        return [self.node(*combination) for combination in itertools.product(*self.axes)]


# -- 1. timestep past the critical time ----------------------------------------------------------------

SHEAR_TIMESTEP_REFUSED = PinnedTest(
    "tests/shear_cell/test_shear_cell_liggghts.py", "test_oversized_timestep_is_refused_before_running"
)
CAVE_TIMESTEP_REFUSED = PinnedTest(
    "tests/cave/test_checks.py", "test_a_cave_timestep_past_the_critical_time_is_refused_with_key_and_value"
)
SHEAR_BLOW_UP = PinnedTest(
    "tests/shear_cell/test_shear_cell_liggghts.py", "test_unrefused_blow_up_fails_with_the_liggghts_error"
)
SHEAR_ENERGY_BALANCE = PinnedTest(
    "tests/shear_cell/test_shear_cell_liggghts.py", "test_an_unstable_timestep_fails_the_energy_balance"
)
CAVE_BLOW_UP = PinnedTest(
    "tests/cave/test_stability_cave.py",
    "test_a_forced_timestep_far_past_the_critical_time_fails_with_the_liggghts_error",
)
TIMESTEP_REFUSED = PinnedTest(
    "tests/liggghts/test_timestep.py",
    "test_a_timestep_no_finite_critical_time_vouches_for_is_refused",
    (("past-the-limit", "nan-timestep", "infinite-limit", "nan-limit"),),
)

# -- 2. the attrition fit: not exponential, no decay ---------------------------------------------------

NOT_EXPONENTIAL = PinnedTest(
    "tests/shear_cell/test_attrition.py", "test_a_non_exponential_decay_is_flagged_and_an_exact_one_is_not"
)
NO_DECAY = PinnedTest(
    "tests/shear_cell/test_attrition.py",
    "test_a_decay_lost_in_round_off_or_absent_is_flagged_no_decay",
    (("tiny-xi-round-off", "no-slip-work"),),
)

# -- 3. t10 at saturation and at zero energy; 4. Hardin compression at extreme stress -------------------

IMPACT_EXTREMES = PinnedTest(
    "tests/comminution/test_breakage.py",
    "test_impact_breakage_from_zero_to_infinite_energy_is_finite_conserving_and_monotone",
    (("jk", "shi-kojovic"), APPEARANCE_IDS),
)
HARDIN_EXTREMES = PinnedTest(
    "tests/comminution/test_compression.py",
    "test_hardin_compression_at_extreme_stress_stays_between_the_feed_and_the_fractal_grading",
    (("1e-300", "1e-06", "0.6", "10.0", "1000000.0"),),
)
HARDIN_LIMITS = PinnedTest(
    "tests/comminution/test_compression.py", "test_hardin_limits_of_the_void_ratio_and_refused_inputs"
)

# -- 5. crusher with K1 ≈ K2 ----------------------------------------------------------------------------

CRUSHER_K1_NOT_BELOW_K2 = PinnedTest(
    "tests/comminution/test_devices.py",
    "test_a_crusher_with_k1_not_below_k2_is_refused",
    (("k1-equals-k2", "k1-above-k2"),),
)
CRUSHER_K1_CLOSE_TO_K2 = PinnedTest(
    "tests/comminution/test_devices.py",
    "test_a_crusher_with_k1_close_to_k2_is_the_sharp_classifier",
    (("relative-1e-12", "next-float", "subnormal-gap"),),
)
CRUSHER_BREAKING_LITTLE = PinnedTest(
    "tests/comminution/test_devices.py",
    "test_a_crusher_that_breaks_little_out_of_a_class_keeps_mass",
    (("1e-12", "1e-06", "0.001", "100.0"), APPEARANCE_IDS),
)

# -- 6. PSDs with empty classes and zero-mass streams -----------------------------------------------------

EMPTY_CLASSES = PinnedTest(
    "tests/comminution/test_devices.py",
    "test_every_device_takes_feeds_with_empty_classes",
    (DEVICE_IDS, ("all-in-top", "all-in-middle", "all-in-pan", "every-other-class-empty")),
)
ZERO_MASS = PinnedTest(
    "tests/comminution/test_devices.py",
    "test_a_zero_mass_stream_is_refused_by_every_device_and_the_circuit",
    (DEVICE_IDS,),
)
NOT_A_PSD = PinnedTest(
    "tests/comminution/test_psd.py",
    "test_p50_p80_and_passing_of_a_stream_that_is_not_a_psd_are_refused",
    (("zero-mass", "unnormalised", "nan-row", "wrong-grid"),),
)
ALL_IN_ONE_CLASS = PinnedTest(
    "tests/comminution/test_psd.py",
    "test_p50_and_p80_of_all_mass_in_one_class_lie_inside_that_class",
    (("top", "middle", "pan"),),
)

# -- 7. back-analysis with a flat misfit --------------------------------------------------------------------

FLAT_MISFIT = PinnedTest(
    "tests/hybrid/test_backanalysis.py",
    "test_flat_misfit_is_not_identifiable",
    (("independent", "negligible"),),
)
NEARLY_FLAT_MISFIT = PinnedTest(
    "tests/hybrid/test_backanalysis.py",
    "test_a_nearly_flat_misfit_with_an_interior_minimum_is_not_a_false_optimum",
    (("nearly-flat", "curved"),),
)

# -- 8. a hung-up drawpoint; 9. an element or size-class count past the machine's memory ---------------

HANG_UP = PinnedTest(
    "tests/cave/test_stability_cave.py", "test_a_drawpoint_whose_flow_stops_fails_the_draw_with_its_month"
)
ABSURD_SECTOR = PinnedTest(
    "tests/cave/test_memory.py",
    "test_an_absurd_sector_is_refused_at_validation_with_the_estimate_and_nothing_allocated",
)
MEMORY_ESTIMATE = PinnedTest(
    "tests/cave/test_memory.py", "test_the_memory_estimate_scales_with_the_elements_and_the_size_classes"
)
TOO_MANY_SIZE_CLASSES = PinnedTest(
    "tests/config/test_validation.py",
    "test_too_many_size_classes_are_rejected_before_allocation",
    (("bottom-5e-324", "bottom-1e-296-ratio-1.05", "bottom-1e-08-ratio-1.05"),),
)

# -- 10. LIGGGHTS stopped by a signal (a cluster's time limit) ---------------------------------------------

STOPPED_BY_SIGNAL = PinnedTest("tests/liggghts/test_runner.py", "test_a_run_stopped_by_sigterm_is_an_error")

PINNED_TESTS: tuple[PinnedTest, ...] = (
    SHEAR_TIMESTEP_REFUSED,
    CAVE_TIMESTEP_REFUSED,
    SHEAR_BLOW_UP,
    SHEAR_ENERGY_BALANCE,
    CAVE_BLOW_UP,
    TIMESTEP_REFUSED,
    NOT_EXPONENTIAL,
    NO_DECAY,
    IMPACT_EXTREMES,
    HARDIN_EXTREMES,
    HARDIN_LIMITS,
    CRUSHER_K1_NOT_BELOW_K2,
    CRUSHER_K1_CLOSE_TO_K2,
    CRUSHER_BREAKING_LITTLE,
    EMPTY_CLASSES,
    ZERO_MASS,
    NOT_A_PSD,
    ALL_IN_ONE_CLASS,
    FLAT_MISFIT,
    NEARLY_FLAT_MISFIT,
    HANG_UP,
    ABSURD_SECTOR,
    MEMORY_ESTIMATE,
    TOO_MANY_SIZE_CLASSES,
    STOPPED_BY_SIGNAL,
)
"""Every test of the table, in the order of the cases (the guard test checks none is left out)."""
