"""The programs a test may start only under a marker, and how a command line names its program: the
marker guard of ``tests/conftest.py`` refuses them to a test without the marker, and
``tests/test_markers.py`` checks the guard."""

from __future__ import annotations

from pathlib import Path

PROGRAM_MARKERS = {"liggghts": "liggghts", "mpirun": "liggghts", "srun": "liggghts", "snakemake": "workflow"}
"""A program a test may start only under the marker that ``make test-fast`` leaves out."""


class UnmarkedProgramError(RuntimeError):
    """A test without the marker its program needs started that program."""


WRAPPERS = frozenset({"stdbuf", "env", "nice", "timeout", "time"})
"""Programs that start another one named later on their command line (``stdbuf -oL liggghts …``)."""


def program_of(args: object) -> str:
    """The program a Popen argument list starts, past wrappers (:data:`WRAPPERS`, their options and
    ``NAME=value`` words and a timeout's duration); ``python -m snakemake`` counts as snakemake."""
    words = args.split() if isinstance(args, str) else [str(a) for a in args]  # type: ignore[union-attr]
    while words and Path(words[0]).name in WRAPPERS:
        words = words[1:]
        while words and (words[0].startswith("-") or "=" in words[0] or words[0][:1].isdigit()):
            words = words[1:]
    if len(words) >= 3 and words[1] == "-m":
        return words[2]
    return Path(words[0]).name if words else ""
