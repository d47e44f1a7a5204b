"""The marker guard of ``tests/conftest.py`` works: an unmarked test cannot start LIGGGHTS or Snakemake."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.program_markers import UnmarkedProgramError, program_of


def test_program_of_an_argument_list() -> None:
    assert program_of(["/usr/bin/liggghts", "-in", "x.in"]) == "liggghts"
    assert program_of([sys.executable, "-m", "snakemake", "-n"]) == "snakemake"
    assert program_of("mpirun -np 2 liggghts") == "mpirun"
    assert program_of(["/bin/stdbuf", "-oL", "-eL", "/bin/liggghts", "-in", "d.in"]) == "liggghts"
    assert program_of(["timeout", "60", "env", "A=1", "snakemake", "-n"]) == "snakemake"


@pytest.mark.parametrize(
    "command",
    [["liggghts", "-h"], ["mpirun", "-np", "1", "true"], [sys.executable, "-m", "snakemake", "--version"]],
)
def test_an_unmarked_test_cannot_start_a_marked_program(command: list[str]) -> None:
    with pytest.raises(UnmarkedProgramError, match=r"without @pytest\.mark"):
        subprocess.run(command, capture_output=True, check=False, timeout=30)


def test_other_programs_run_unmarked() -> None:
    assert subprocess.run(["true"], check=False).returncode == 0
