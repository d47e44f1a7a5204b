"""Compaction of one shear-cell sample to σ_N (LIGGGHTS); writes the restart the shear run resumes."""

from pathlib import Path

from cavefrag.core.files import write_json
from cavefrag.core.logsetup import log_to
from cavefrag.liggghts.runner import job_launch, mpi_launcher
from cavefrag.shear_cell.runs import run_compaction
from cavefrag.shear_cell.setup import ShearCellSetup

log = log_to(snakemake.log[0])
setup = ShearCellSetup.from_config(snakemake.params.dem)
sigma_n_pa = float(snakemake.wildcards.sigma)
workdir = Path(snakemake.output.restart).parent
log.info(
    "compacting %d particles at sigma_N = %.0f Pa, dt = %.3g s", setup.particles, sigma_n_pa, setup.timestep_s
)
ranks, launcher = job_launch(
    snakemake.threads,
    snakemake.resources.get("tasks"),
    snakemake.resources.get("mpi"),
    keyed=("shear_cell.ranks", snakemake.params.dem["shear_cell"]["ranks"]),
)
log.info("LIGGGHTS on %d MPI rank(s) (launcher %s)", ranks, launcher)
with mpi_launcher(launcher):
    summary = run_compaction(setup, sigma_n_pa, workdir, workdir / "compact.liggghts.log", ranks=ranks)
log.info("compacted: %s", summary)
write_json(snakemake.output.summary, summary)
