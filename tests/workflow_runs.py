"""Real Snakemake runs from a copy of the repository, as the README runs them: the helpers of the
workflow tests (``tests/test_workflow.py``, ``tests/test_speed_accuracy_workflow.py``). A copy of
the repository's files, ``snakemake … --configfile`` in it, the job counts of a dry run and an overlay
written next to the configs."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
BASE, CI = "config/config.yaml", "config/ci.yaml"


def repo_copy(dest: Path) -> Path:
    """The repository's files (tracked and new, not ignored) copied to ``dest``: a user's checkout."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO, capture_output=True, check=True,
    ).stdout.decode().split("\0")  # fmt: skip
    for name in filter(None, listed):
        if (REPO / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, dest / name)
    return dest


def snakemake(root: Path, *args: str, configfiles: tuple[str, ...] = (CI,)) -> subprocess.CompletedProcess:
    """``snakemake <args> --configfile <files>`` in ``root`` (targets must come before --configfile)."""
    command = [*SNAKEMAKE, *args]
    if configfiles:
        command += ["--configfile", *configfiles]
    return subprocess.run(command, cwd=root, capture_output=True, text=True, check=False, timeout=900)


def planned_jobs(done: subprocess.CompletedProcess) -> dict[str, int]:
    """Rule → job count of a dry run's "Job stats" table ({} when there is nothing to do)."""
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    text = done.stdout + done.stderr
    if "Nothing to be done" in text:
        return {}
    table = text[text.index("Job stats:") :]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M) if m[1] != "total"}


def write_overlay(root: Path, name: str, data: dict) -> str:
    (root / name).write_text(yaml.safe_dump(data))
    return name
