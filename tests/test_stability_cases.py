"""The table of the tests that pin the stability cases (tests.stability_cases) matches the tests.

Its files are collected by pytest in a subprocess (``--collect-only``: nothing runs, no LIGGGHTS), and each
test must have exactly the node ids the table gives it, so a renamed test, a new parametrize id or a
moved file fails here rather than leaving ``benchmarks/stability_table.py`` citing a node that is gone.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests import stability_cases
from tests.stability_cases import NO_DECAY, PINNED_TESTS, TIMESTEP_REFUSED, PinnedTest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def collected() -> set[str]:
    """The node ids pytest collects from the files of the table."""
    files = sorted({test.path for test in PINNED_TESTS})
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider", *files],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return {line for line in result.stdout.splitlines() if "::" in line}


@pytest.mark.slow  # one pytest --collect-only of the table's files (a few seconds)
@pytest.mark.parametrize("test", PINNED_TESTS, ids=lambda t: t.function)
def test_every_pinned_test_has_exactly_the_nodes_of_the_table(test: PinnedTest, collected: set[str]) -> None:
    prefix = f"{test.path}::{test.function}"
    found = {node for node in collected if node == prefix or node.startswith(prefix + "[")}
    assert found == set(test.nodes())


def test_the_table_lists_every_pinned_test_once() -> None:
    defined = [value for value in vars(stability_cases).values() if isinstance(value, PinnedTest)]
    assert sorted(defined, key=repr) == sorted(PINNED_TESTS, key=repr)
    assert len({(t.path, t.function) for t in PINNED_TESTS}) == len(PINNED_TESTS)


def test_a_node_is_built_from_one_id_of_each_axis_and_an_unknown_id_is_refused() -> None:
    assert TIMESTEP_REFUSED.node("infinite-limit") == (
        "tests/liggghts/test_timestep.py::test_a_timestep_no_finite_critical_time_vouches_for_is_refused"
        "[infinite-limit]"
    )
    assert stability_cases.IMPACT_EXTREMES.node("jk", "no_t1_knot").endswith("[jk-no_t1_knot]")
    assert stability_cases.HANG_UP.node() == stability_cases.HANG_UP.nodes()[0]
    for ids in (("tiny-xi",), ("tiny-xi-round-off", "no-slip-work"), ()):
        with pytest.raises(ValueError, match="has no case"):
            NO_DECAY.node(*ids)


def test_no_node_id_is_written_by_hand_in_the_benchmarks() -> None:
    """The benchmarks name the tests they cite through the table, never as a ``tests/…py::…`` string."""
    written = re.compile(r"tests/[\w/]+\.py::")
    hand = [
        f"{path.relative_to(REPO)}:{number}"
        for path in sorted((REPO / "benchmarks").glob("*.py"))
        for number, line in enumerate(path.read_text().splitlines(), start=1)
        if written.search(line)
    ]
    assert hand == []
