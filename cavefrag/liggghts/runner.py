"""Run LIGGGHTS: serial, ``mpirun -np N`` or ``srun -n N``; line-buffered log, errors raised with their text.

The MPI launcher is one of :data:`LAUNCHERS`: ``mpirun`` (OpenMPI, the default: a workstation) or
``srun`` (inside a SLURM allocation: the snakemake-executor-plugin-slurm convention of a rule with
``resources: tasks=N, mpi="srun"``). A workflow job finds its ranks and launcher with
:func:`job_launch`; callers that cannot pass ``launcher=`` down to :func:`run_liggghts` set it for
a block with :func:`mpi_launcher`.

The log file is written by LIGGGHTS itself (``-log``); the screen output is streamed line by line
into ``<log>.screen`` so that an ERROR line reaches disk even when the run aborts. Wall time and
atom-steps per second come from LIGGGHTS's "Loop time" lines.
"""

from __future__ import annotations

import contextlib
import contextvars
import logging
import re
import shutil
import subprocess
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

LOG = logging.getLogger(__name__)
_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_MARK = re.compile(r"^CAVEFRAG (\w+) (.*)$")

LAUNCHERS = ("mpirun", "srun")
"""The MPI launchers a run may use; anything else is refused (never pasted into a command)."""
DEFAULT_LAUNCHER = "mpirun"
_LAUNCHER: contextvars.ContextVar[str] = contextvars.ContextVar("liggghts_launcher", default=DEFAULT_LAUNCHER)


SIGNAL_CAUGHT = "SIGINT/SIGTERM caught"
"""What LIGGGHTS prints when it is sent SIGINT or SIGTERM (Ctrl-C, a cluster's time limit, a killed
job): it then writes a forced restart and ends with a normal "Loop time" line and exit code 0, so
without this check a cut-short run would pass as finished."""


class LiggghtsError(RuntimeError):
    """LIGGGHTS exited with an error; the message carries the ERROR line and the log path."""


@dataclass(frozen=True)
class RunResult:
    """What a finished run reported."""

    log_path: Path
    wall_time_s: float
    loop_time_s: float
    steps: int
    atom_steps: int
    marks: dict[str, str]

    @property
    def atom_steps_per_s(self) -> float:
        """Atom-steps per second of LIGGGHTS's own loop time."""
        return self.atom_steps / self.loop_time_s if self.loop_time_s > 0 else float("nan")


def check_launcher(launcher: object) -> str:
    """``launcher`` if it is one of :data:`LAUNCHERS`, else ValueError naming the choices."""
    if not isinstance(launcher, str) or launcher not in LAUNCHERS:
        raise ValueError(f"MPI launcher must be one of {', '.join(LAUNCHERS)}, got {launcher!r}")
    return launcher


def check_ranks(ranks: object) -> int:
    """``ranks`` if it is a positive integer, else ValueError."""
    if not isinstance(ranks, int) or isinstance(ranks, bool) or ranks < 1:
        raise ValueError(f"ranks must be a positive integer, got {ranks!r}")
    return ranks


@contextlib.contextmanager
def mpi_launcher(launcher: str) -> Iterator[str]:
    """Within the block, :func:`run_liggghts` calls without ``launcher=`` use ``launcher``."""
    token = _LAUNCHER.set(check_launcher(launcher))
    try:
        yield launcher
    finally:
        _LAUNCHER.reset(token)


def job_launch(
    threads: int, tasks: int | None = None, mpi: str | None = None, keyed: tuple[str, int] | None = None
) -> tuple[int, str]:
    """MPI ranks and launcher of a workflow job from its ``threads`` and ``resources`` (tasks, mpi).

    With ``mpi = "srun"`` the ranks are ``tasks``: the SLURM allocation holds that many tasks, and
    the job's threads may be capped by the submitting host's ``--cores``. Otherwise (``mpirun``, or
    no ``mpi`` resource: a 1-rank run) the ranks are the job's threads, which Snakemake caps at
    ``--cores`` on a workstation. ``tasks`` > 1 without ``mpi`` is refused: the run would
    silently use one rank of a many-task allocation.

    ``keyed = (config key, ranks)``: the rank count the run's results are keyed by (a run differs
    in its last digits with the rank count, so the cache key holds it); a job that would run on
    another count is refused, naming the key.
    """
    ranks, launcher = _job_launch(threads, tasks, mpi)
    if keyed is not None and ranks != keyed[1]:
        key, wanted = keyed
        raise ValueError(
            f"config key '{key}' = {wanted}, but this job got {ranks} MPI rank(s) (--cores caps a "
            f"job's threads): its results are keyed by {wanted} ranks, because the DEM's floating-point "
            f"sums, and so its trajectories, change with the rank count; set {key}: {ranks} or give "
            f"--cores {wanted}"
        )
    return ranks, launcher


@dataclass(frozen=True)
class Launch:
    """A workflow job's share of the machine: its ``threads`` and its ``tasks`` and ``mpi`` resources
    (None where the rule's resources have none); see :func:`job_launch`."""

    threads: int
    tasks: int | None = None
    mpi: str | None = None

    @classmethod
    def of(cls, threads: int, resources: Any) -> Launch:
        """From a job's threads and its resources (anything with ``.get``, e.g. ``snakemake.resources``)."""
        return cls(threads, resources.get("tasks"), resources.get("mpi"))

    def keyed_by(self, key: str, ranks: int, log: logging.Logger | None = None) -> tuple[int, str]:
        """MPI ranks and launcher of the job (:func:`job_launch`), logged to ``log`` when given; refused
        unless they are the ``ranks`` of the config ``key`` (``cave.dem.ranks``, ``shear_cell.ranks``)
        its results are keyed by."""
        launched = job_launch(self.threads, self.tasks, self.mpi, keyed=(key, ranks))
        if log is not None:
            log.info("LIGGGHTS on %d MPI rank(s) (launcher %s)", *launched)
        return launched


def _job_launch(threads: int, tasks: int | None, mpi: str | None) -> tuple[int, str]:
    if mpi is None:
        if tasks is not None and check_ranks(tasks) > 1:  # profiles/slurm's mpi saw threads = 1
            raise ValueError(
                f"this LIGGGHTS job has resources.tasks = {tasks} but no mpi launcher (its threads were "
                "capped at 1, e.g. by --cores 1): give it at least 2 threads"
            )
        return check_ranks(threads), DEFAULT_LAUNCHER
    launcher = check_launcher(mpi)
    if launcher == "srun":
        if tasks is None:
            raise ValueError("an srun job needs resources.tasks (its MPI ranks); none was given")
        return check_ranks(tasks), launcher
    return check_ranks(threads), launcher


def liggghts_command(
    deck: Path, log_path: Path, ranks: int = 1, launcher: str = DEFAULT_LAUNCHER
) -> list[str]:
    """The command line: ``liggghts -in deck -log log``, under ``mpirun -np ranks`` or
    ``srun -n ranks`` (``launcher``, one of :data:`LAUNCHERS`) when ranks > 1."""
    check_ranks(ranks)
    check_launcher(launcher)
    binary = shutil.which("liggghts")
    if binary is None:
        raise LiggghtsError(
            "the 'liggghts' binary is not on PATH (Debian package liggghts; run `make setup`)"
        )
    core = [binary, "-in", str(deck), "-log", str(log_path), "-echo", "none"]
    stdbuf = shutil.which("stdbuf")
    core = [stdbuf, "-oL", "-eL", *core] if stdbuf else core
    if ranks == 1:
        return core
    if launcher == "srun":
        srun = shutil.which("srun")
        if srun is None:
            raise LiggghtsError("srun is not on PATH: the srun launcher runs inside a SLURM allocation")
        return [srun, "-n", str(ranks), *core]
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise LiggghtsError("mpirun is not on PATH (Debian package openmpi-bin)")
    return [mpirun, "--allow-run-as-root", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), *core]


def run_liggghts(
    deck: str | Path,
    workdir: str | Path,
    log_path: str | Path,
    ranks: int = 1,
    output_dirs: Sequence[str | Path] = (),
    timeout_s: float | None = None,
    launcher: str | None = None,
    on_line: Callable[[str], object] | None = None,
) -> RunResult:
    """Run ``deck`` in ``workdir``; raise :class:`LiggghtsError` with the ERROR line on failure.

    ``launcher`` (when ranks > 1): one of :data:`LAUNCHERS`; None takes the one set by
    :func:`mpi_launcher`, ``mpirun`` outside such a block. ``on_line`` is called with every
    screen line as it arrives (progress reports)."""
    workdir = Path(workdir).resolve()
    log_path = Path(log_path).resolve()
    log_path.parent.mkdir(parents=True, exist_ok=True)
    for folder in output_dirs:  # LIGGGHTS does not create output folders
        (workdir / folder).mkdir(parents=True, exist_ok=True)
    launcher = _LAUNCHER.get() if launcher is None else launcher
    command = liggghts_command(Path(deck).resolve(), log_path, ranks, launcher)
    screen_path = log_path.with_name(log_path.name + ".screen")
    LOG.info("running %s", " ".join(command))
    start = time.perf_counter()
    error_lines: list[str] = []
    with screen_path.open("w", buffering=1) as screen:
        process = subprocess.Popen(
            command,
            cwd=workdir,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
            bufsize=1,
        )
        assert process.stdout is not None
        continuation = 0
        for line in process.stdout:
            screen.write(line)
            if on_line is not None:
                on_line(line)
            if line.startswith(SIGNAL_CAUGHT):
                error_lines.append(
                    "stopped by SIGINT/SIGTERM (LIGGGHTS then writes a forced restart and exits as if done): "
                    "the run is incomplete"
                )
            elif "ERROR" in line:
                error_lines.append(line.strip())
                continuation = 3  # LIGGGHTS continues long messages on indented lines
            elif continuation and line.startswith(" "):
                error_lines[-1] += " " + line.strip()
                continuation -= 1
            elif line.startswith(("Step", "CAVEFRAG", "Loop time")) and not line.startswith(
                "CAVEFRAG progress"
            ):
                LOG.info("liggghts: %s", line.rstrip())
        try:
            returncode = process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            raise LiggghtsError(f"LIGGGHTS timed out after {timeout_s} s; log: {log_path}") from None
    wall = time.perf_counter() - start
    text = log_path.read_text(errors="replace") if log_path.exists() else ""
    if returncode != 0 or error_lines:
        error_lines += [ln.strip() for ln in text.splitlines() if ln.startswith("ERROR")]
        reason = error_lines[0] if error_lines else f"exit code {returncode} without an ERROR line"
        raise LiggghtsError(f"LIGGGHTS failed: {reason} (log: {log_path}, screen: {screen_path})")
    loops = [(float(t), int(s), int(a)) for t, _, s, a in _LOOP.findall(text)]
    marks = {m.group(1): m.group(2).strip() for m in map(_MARK.match, text.splitlines()) if m}
    return RunResult(
        log_path=log_path,
        wall_time_s=wall,
        loop_time_s=sum(t for t, _, _ in loops),
        steps=sum(s for _, s, _ in loops),
        atom_steps=sum(s * a for _, s, a in loops),
        marks=marks,
    )


def check_inserted(result: RunResult, requested: int, tolerance: float = 0.0) -> int:
    """Number inserted (from the deck's ``CAVEFRAG inserted N`` line); ValueError if short."""
    if "inserted" not in result.marks:
        raise LiggghtsError(f"no 'CAVEFRAG inserted' line in {result.log_path}")
    inserted = int(float(result.marks["inserted"]))
    if inserted < requested * (1.0 - tolerance):
        raise LiggghtsError(
            f"insert/pack inserted {inserted} of {requested} particles (tolerance {tolerance:.0%}); "
            f"enlarge the fill region or lower the count (log: {result.log_path})"
        )
    return inserted
