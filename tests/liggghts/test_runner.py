"""The LIGGGHTS command line and MPI launch: ranks, launcher choice (mpirun/srun), job resources.

No LIGGGHTS is run: the binaries are faked with ``shutil.which`` so the commands can be checked on a
machine without SLURM.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from cavefrag.liggghts import runner
from cavefrag.liggghts.runner import (
    LAUNCHERS,
    Launch,
    LiggghtsError,
    job_launch,
    liggghts_command,
    mpi_launcher,
    run_liggghts,
)

DECK, LOG = Path("/w/in.deck"), Path("/w/log.liggghts")
CORE = ["/bin/stdbuf", "-oL", "-eL", "/bin/liggghts", "-in", str(DECK), "-log", str(LOG), "-echo", "none"]


@pytest.fixture
def binaries(monkeypatch: pytest.MonkeyPatch) -> set[str]:
    """Fake ``shutil.which``: the names in the returned set are 'installed' under /bin."""
    installed = {"liggghts", "stdbuf", "mpirun", "srun"}
    monkeypatch.setattr(runner.shutil, "which", lambda name: f"/bin/{name}" if name in installed else None)
    return installed


def test_one_rank_runs_liggghts_directly_with_either_launcher(binaries):
    assert liggghts_command(DECK, LOG) == CORE
    assert liggghts_command(DECK, LOG, 1, "srun") == CORE


def test_default_launcher_is_mpirun_as_before(binaries):
    expected = [
        "/bin/mpirun",
        "--allow-run-as-root",
        "--oversubscribe",
        "--bind-to",
        "none",
        "-np",
        "3",
        *CORE,
    ]
    assert liggghts_command(DECK, LOG, 3) == expected
    assert liggghts_command(DECK, LOG, 3, "mpirun") == expected


def test_srun_launches_n_tasks(binaries):
    assert liggghts_command(DECK, LOG, 4, "srun") == ["/bin/srun", "-n", "4", *CORE]


def test_missing_launcher_binary_is_a_clear_error(binaries):
    binaries.discard("srun")
    with pytest.raises(LiggghtsError, match=r"srun is not on PATH.*SLURM allocation"):
        liggghts_command(DECK, LOG, 2, "srun")
    binaries.discard("mpirun")
    with pytest.raises(LiggghtsError, match="mpirun is not on PATH"):
        liggghts_command(DECK, LOG, 2)


@pytest.mark.parametrize("launcher", ["mpiexec", "srun --mpi=pmix", "srun; rm -rf /", "", None, 2])
def test_only_the_fixed_launchers_are_accepted(binaries, launcher):
    with pytest.raises(ValueError, match="MPI launcher must be one of mpirun, srun, got"):
        liggghts_command(DECK, LOG, 2, launcher)
    with pytest.raises(ValueError, match="MPI launcher must be one of"):
        liggghts_command(DECK, LOG, 1, launcher)  # refused even where it would not be used


@pytest.mark.parametrize("ranks", [0, -1, 1.5, True, "2"])
def test_ranks_must_be_a_positive_integer(binaries, ranks):
    with pytest.raises(ValueError, match="ranks must be a positive integer"):
        liggghts_command(DECK, LOG, ranks)


def test_launchers_are_the_two_documented_ones():
    assert LAUNCHERS == ("mpirun", "srun")


# -- run_liggghts picks the launcher: explicit, else the mpi_launcher block, else mpirun -------------


@pytest.fixture
def recorded(monkeypatch: pytest.MonkeyPatch) -> list[tuple[int, str]]:
    """run_liggghts with the command replaced by `true`; returns the (ranks, launcher) it asked for."""
    calls: list[tuple[int, str]] = []

    def fake_command(deck: Path, log_path: Path, ranks: int = 1, launcher: str = "mpirun") -> list[str]:
        calls.append((ranks, launcher))
        return ["true"]

    monkeypatch.setattr(runner, "liggghts_command", fake_command)
    return calls


def test_run_liggghts_uses_the_launcher_of_the_block(recorded, tmp_path):
    run_liggghts(tmp_path / "in.deck", tmp_path, tmp_path / "a.log", ranks=2)
    with mpi_launcher("srun"):
        run_liggghts(tmp_path / "in.deck", tmp_path, tmp_path / "b.log", ranks=2)
        run_liggghts(tmp_path / "in.deck", tmp_path, tmp_path / "c.log", ranks=2, launcher="mpirun")
    run_liggghts(tmp_path / "in.deck", tmp_path, tmp_path / "d.log", ranks=2)
    assert recorded == [(2, "mpirun"), (2, "srun"), (2, "mpirun"), (2, "mpirun")]


def test_the_launcher_block_is_left_on_error_and_validated(recorded, tmp_path):
    with pytest.raises(RuntimeError), mpi_launcher("srun"):
        raise RuntimeError("run failed")
    run_liggghts(tmp_path / "in.deck", tmp_path, tmp_path / "a.log", ranks=2)
    assert recorded == [(2, "mpirun")]
    with pytest.raises(ValueError, match="MPI launcher must be one of"), mpi_launcher("mpiexec"):
        pass


# -- job_launch: a workflow job's ranks and launcher from its threads and resources ---------------


@pytest.mark.parametrize(
    ("threads", "tasks", "mpi", "expected"),
    [
        (3, 3, "mpirun", (3, "mpirun")),  # local: ranks = threads
        (2, 8, "mpirun", (2, "mpirun")),  # local --cores 2 caps the threads, so the ranks
        (1, 1, None, (1, "mpirun")),  # a 1-rank rule has no mpi resource
        (1, None, None, (1, "mpirun")),
        (2, 8, "srun", (8, "srun")),  # SLURM: ranks = the allocation's tasks, whatever the threads
        (8, 8, "srun", (8, "srun")),
    ],
)
def test_job_launch(threads, tasks, mpi, expected):
    assert job_launch(threads, tasks, mpi) == expected


def test_job_launch_refuses_what_would_run_wrong():
    with pytest.raises(ValueError, match="tasks = 4 but no mpi launcher"):
        job_launch(1, 4, None)  # one rank of a four-task allocation
    with pytest.raises(ValueError, match=r"needs resources\.tasks"):
        job_launch(2, None, "srun")
    with pytest.raises(ValueError, match="MPI launcher must be one of"):
        job_launch(2, 2, "mpiexec")
    with pytest.raises(ValueError, match="ranks must be a positive integer"):
        job_launch(2, 0, "srun")


def test_a_job_runs_on_the_rank_count_its_results_are_keyed_by():
    assert job_launch(2, 2, "mpirun", keyed=("cave.dem.ranks", 2)) == (2, "mpirun")
    assert job_launch(4, 4, "srun", keyed=("cave.dem.ranks", 4)) == (4, "srun")
    # --cores 1 caps a 2-rank job at 1 thread: refused instead of filing a 1-rank run under 2 ranks
    with pytest.raises(ValueError, match=r"'cave\.dem\.ranks' = 2, but this job got 1 MPI rank"):
        job_launch(1, 2, "mpirun", keyed=("cave.dem.ranks", 2))


@pytest.mark.liggghts
def test_a_run_stopped_by_sigterm_is_an_error(tmp_path):
    """LIGGGHTS answers SIGTERM with a forced restart and exit code 0 ("Loop time … for N steps" with
    the planned N): a cluster's time limit must not pass for a finished run."""
    import signal
    import threading

    deck = tmp_path / "long.in"
    deck.write_text(
        "atom_style granular\natom_modify map array sort 0 0\nboundary p p p\nnewton off\n"
        "communicate single vel yes\nregion box block 0 1 0 1 0 1 units box\ncreate_box 1 box\n"
        "neighbor 0.1 bin\nrestart 100000 long.restart\nrun 1000000000\n"
    )

    def stop_when_started() -> None:
        for _ in range(200):
            found = [p for p in Path("/proc").iterdir() if p.name.isdigit() and _is_liggghts(p, deck)]
            if found:
                time.sleep(0.5)
                os.kill(int(found[0].name), signal.SIGTERM)
                return
            time.sleep(0.05)

    killer = threading.Thread(target=stop_when_started)
    killer.start()
    with pytest.raises(LiggghtsError, match=r"failed: stopped by SIGINT/SIGTERM .*run is incomplete"):
        run_liggghts(deck, tmp_path, tmp_path / "long.log")
    killer.join()


def _is_liggghts(proc: Path, deck: Path) -> bool:
    try:
        cmdline = (proc / "cmdline").read_bytes().split(b"\0")
    except OSError:
        return False
    return bool(cmdline) and cmdline[0].endswith(b"liggghts") and str(deck).encode() in cmdline


def test_a_launch_reads_the_job_resources_and_refuses_ranks_other_than_the_keyed_ones():
    launch = Launch.of(2, {"tasks": 2, "mpi": "mpirun"})
    assert launch == Launch(2, 2, "mpirun")
    assert launch.keyed_by("cave.dem.ranks", 2) == (2, "mpirun")
    assert Launch.of(1, {}).keyed_by("shear_cell.ranks", 1)[0] == 1
    with pytest.raises(ValueError, match=r"'cave\.dem\.ranks' = 1, but this job got 3 MPI rank"):
        Launch(3).keyed_by("cave.dem.ranks", 1)
