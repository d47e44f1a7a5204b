"""The workflow is lint-clean (`snakemake --lint`) and formatted (`snakefmt --check`), for every
shipped config: CI enforces both (no LIGGGHTS, no job is run)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
CONFIGS = sorted(
    str(p.relative_to(REPO)) for p in [*REPO.glob("config/*.yaml"), *REPO.glob("config/mines/*.yaml")]
)


def run(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.run(
        [sys.executable, "-m", *args],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )


@pytest.mark.workflow
@pytest.mark.parametrize("configfile", CONFIGS)
def test_snakemake_lint_is_clean(configfile: str) -> None:
    done = run("snakemake", "--lint", "--configfile", configfile)
    text = done.stdout + done.stderr
    assert done.returncode == 0, text[-4000:]
    assert "Congratulations, your workflow is in a good condition!" in text, text[-4000:]


def test_snakefmt_check_is_clean() -> None:
    pytest.importorskip("snakefmt")
    done = run("snakefmt", "--check", "Snakefile", "workflow/")
    assert done.returncode == 0, (done.stdout + done.stderr)[-4000:]
