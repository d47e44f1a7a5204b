"""Real LIGGGHTS runs of a tiny shear cell: compaction, servo, energy budget, refused and failing steps."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import h5py
import numpy as np
import pytest

from cavefrag.liggghts.history import read_history, units_of, write_history
from cavefrag.liggghts.runner import LiggghtsError, RunResult, check_inserted
from cavefrag.shear_cell.history import history_datasets, load_history
from cavefrag.shear_cell.runs import (
    SERVO_TOLERANCE,
    check_shear_run,
    read_shear_run,
    run_compaction,
    run_shear,
    servo_error,
)
from cavefrag.shear_cell.setup import ShearCellSetup
from tests.shear_cell.cells import cell, cell_config

SIGMA_N_PA = 24.8e3
BUDGET_TOLERANCE = 0.02  # the energy budget closes within ±2 % of the plate work
COMPACTION_TOLERANCE = 0.02  # σ_N at the end of compaction within 2 % of the target
pytestmark = pytest.mark.liggghts


@pytest.fixture(scope="module")
def setup() -> ShearCellSetup:
    return cell(strain_target=1.5)


def _shear(setup, sigma_n_pa, workdir):
    compact = run_compaction(setup, sigma_n_pa, workdir, workdir / "compact.log")
    result = run_shear(setup, sigma_n_pa, compact["gap_m"], workdir, workdir / "shear.log")
    return compact, result, read_shear_run(setup, workdir, compact["restart_step"]), workdir


@pytest.fixture(scope="module")
def sheared(setup, tmp_path_factory):
    return _shear(setup, SIGMA_N_PA, tmp_path_factory.mktemp("shear_cell"))


@pytest.fixture(scope="module")
def sheared_150kpa(setup, tmp_path_factory):
    return _shear(setup, 150e3, tmp_path_factory.mktemp("shear_cell_150kpa"))


def steps_run(workdir: Path, prefix: str = "compact") -> int:
    """Steps LIGGGHTS reports having run in the logs ``<prefix>*.log`` of ``workdir``."""
    loops = re.compile(r"^Loop time of \S+ on \d+ procs for (\d+) steps", re.M)
    return sum(int(n) for log in workdir.glob(f"{prefix}*.log") for n in loops.findall(log.read_text()))


def test_compaction_inserts_all_particles_and_reaches_the_load(setup, sheared):
    compact, *_ = sheared
    assert compact["inserted"] == setup.particles
    assert compact["sigma_n_end_pa"] == pytest.approx(SIGMA_N_PA, rel=SERVO_TOLERANCE)
    assert compact["gap_m"] > 4 * setup.particle_radius_m


def test_servo_holds_normal_stress_during_shear(sheared):
    _, _, history, _ = sheared
    assert servo_error(history, SIGMA_N_PA) < SERVO_TOLERANCE
    assert history.strain[-1] == pytest.approx(1.5, rel=0.05)
    assert np.all(np.diff(history.strain) > 0.0)


def test_slip_work_is_most_of_the_plate_work(sheared):
    _, _, history, _ = sheared
    balance = history.energy_balance()
    assert 0.5 <= balance["slip_fraction_of_plate_work"] <= 1.0, balance
    assert balance["damping_j"] > 0.0
    # particles each get half of a contact's work: the per-particle sum is at most the total
    assert history.slip_work_j.sum() <= history.slip_total_j.sum() * (1 + 1e-12)
    assert np.all(history.slip_work_j >= 0.0)
    assert -0.6 < history.tau_pa.mean() / history.sigma_n_pa.mean() < -0.1  # friction-like τ/σ


@pytest.mark.parametrize("which", ["sheared", "sheared_150kpa"])
def test_energy_budget_closes_on_the_plate_work(which, request):
    """Plate work (shear + servo) + gravity = slip + damping + Δ(elastic + kinetic), within ±2 %."""
    _, _, history, _ = request.getfixturevalue(which)
    balance = history.energy_balance()
    closure = balance["unaccounted_j"] / balance["plate_shear_work_j"]
    assert abs(closure) < BUDGET_TOLERANCE, balance


def test_a_sound_run_passes_the_checks_and_a_cut_short_one_is_refused(setup, sheared):
    """A run stopped before its strain target (LIGGGHTS answers a SIGTERM with a forced restart and
    a normal exit) must not become a history: the check compares the reached strain with the target."""
    _, _, history, _ = sheared
    assert check_shear_run(history, setup) == history.energy_balance()
    half = history.step.size // 2
    per_sample = [f.name for f in dataclasses.fields(history) if np.shape(getattr(history, f.name))[:1] == (
        history.step.size,)]  # fmt: skip
    cut = dataclasses.replace(history, **{name: getattr(history, name)[:half] for name in per_sample})
    with pytest.raises(ValueError, match=r"reached a strain of 0\.7\d* of its target 1\.5: it was cut short"):
        check_shear_run(cut, setup)


def test_an_unstable_timestep_fails_the_energy_balance(tmp_path):
    """dt = 0.2 of the Rayleigh time passes the timestep check (its limit) but the integration gains
    energy; the energy balance refuses the run instead of reporting its ω̂."""
    fast = cell(strain_target=1.5, numerics={"timestep_fraction": 0.2, "rayleigh_fraction": 0.2})
    _, _, history, _ = _shear(fast, SIGMA_N_PA, tmp_path)
    with pytest.raises(ValueError, match="energy does not balance"):
        check_shear_run(history, fast)


def test_stiff_cell_compaction_holds_until_the_plate_has_arrived(tmp_path):
    """K_n = 3000 N/m: the fixed compaction ended at 3–4 kPa of 24.8 kPa and was accepted."""
    stiff = cell(kn_n_per_m=3000.0)
    try:
        compact = run_compaction(stiff, SIGMA_N_PA, tmp_path, tmp_path / "compact.log")
    except ValueError as error:  # the other acceptable outcome: a failure that gives the numbers
        assert re.search(r"sigma_N .*Pa.*gap", str(error)), error
        return
    assert compact["sigma_n_end_pa"] == pytest.approx(SIGMA_N_PA, rel=COMPACTION_TOLERANCE)
    assert compact["restart_step"] == steps_run(tmp_path)


def test_compaction_that_is_not_steady_fails_with_the_numbers(tmp_path):
    from cavefrag.shear_cell.runs import CompactionError

    stiff = cell(kn_n_per_m=3000.0, hold_extensions=0)
    with pytest.raises(
        CompactionError, match=r"not steady after 14001 steps .* sigma_N \d+\.\d Pa vs target 24800"
    ):
        run_compaction(stiff, SIGMA_N_PA, tmp_path, tmp_path / "compact.log")


def test_restart_step_is_the_restarts_own_when_sampling_does_not_divide_the_run(tmp_path):
    odd = cell(sample_every_steps=64)
    compact = run_compaction(odd, SIGMA_N_PA, tmp_path, tmp_path / "compact.log")
    assert compact["restart_step"] == steps_run(tmp_path)


def test_history_round_trips_through_hdf5_with_units_and_hash(sheared, tmp_path):
    _, _, history, _ = sheared
    path = write_history(
        tmp_path / "h.h5", history_datasets(history), {"sigma_n_target_pa": SIGMA_N_PA}, "abc123"
    )
    arrays, attrs = read_history(path, expected_hash="abc123")
    back = load_history(arrays, history.gravity_work_j)
    assert np.array_equal(back.slip_work_j, history.slip_work_j)
    assert attrs["sigma_n_target_pa"] == SIGMA_N_PA
    assert units_of(path)["slip_work_j"] == "J" and units_of(path)["sigma_n_pa"] == "Pa"
    with pytest.raises(ValueError, match="config hash 'abc123', expected 'other'"):
        read_history(path, expected_hash="other")
    with h5py.File(path) as h5:
        assert h5["slip_work_j"].shape == history.slip_work_j.shape


def test_oversized_timestep_is_refused_before_running(setup, tmp_path):
    cfg = cell_config(timestep_s=5e-5)
    with pytest.raises(ValueError, match="largest allowed timestep"):
        ShearCellSetup.from_config(cfg)
    assert list(tmp_path.iterdir()) == []  # nothing was rendered or run


def test_unrefused_blow_up_fails_with_the_liggghts_error(setup, tmp_path):
    reckless = dataclasses.replace(setup, timestep_s=40 * setup.timestep_s)  # bypasses check()
    with pytest.raises(LiggghtsError, match=r"ERROR.*(time-step|timestep|Rayleigh|lost).*log: "):
        run_compaction(reckless, SIGMA_N_PA, tmp_path, tmp_path / "compact.log")
    assert "ERROR" in (tmp_path / "compact.log.screen").read_text()


def test_a_timestep_at_exactly_the_allowed_limit_runs(tmp_path):
    """timestep_fraction = rayleigh_fraction passes our check; LIGGGHTS's own check of the same limit
    once refused it on the last digit ("time-step is 20.000000 % of rayleigh time")."""
    at_limit = cell(numerics={"timestep_fraction": 0.2, "rayleigh_fraction": 0.2})
    at_limit = dataclasses.replace(at_limit, settle_steps=2000, ramp_steps=1000, hold_steps=1000)
    compact = run_compaction(at_limit, SIGMA_N_PA, tmp_path, tmp_path / "compact.log")
    assert compact["inserted"] == at_limit.particles


def test_two_ranks_give_a_valid_compaction(setup, tmp_path):
    parallel = dataclasses.replace(setup, settle_steps=2000, ramp_steps=1000, hold_steps=1000)
    compact = run_compaction(parallel, SIGMA_N_PA, tmp_path, tmp_path / "compact.log", ranks=2)
    assert compact["inserted"] == setup.particles
    assert "on 2 procs" in (tmp_path / "compact.log").read_text()


def test_short_insertion_is_an_error(tmp_path):
    result = RunResult(tmp_path / "x.log", 1.0, 1.0, 10, 10, {"inserted": "280"})
    assert check_inserted(result, 290, tolerance=0.05) == 280
    with pytest.raises(LiggghtsError, match="inserted 280 of 300 particles"):
        check_inserted(result, 300, tolerance=0.05)


def test_hertz_option_runs(setup, tmp_path):
    hertz = dataclasses.replace(
        setup, contact_model="hertz", settle_steps=2000, ramp_steps=1000, hold_steps=1000
    )
    hertz.check()
    compact = run_compaction(hertz, SIGMA_N_PA, tmp_path, tmp_path / "compact.log")
    assert compact["inserted"] == setup.particles
    assert "model hertz" in (tmp_path / "compact.in").read_text()
