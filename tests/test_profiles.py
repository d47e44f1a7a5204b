"""Profiles and MPI resources: every LIGGGHTS rule carries threads + resources (tasks, mpi) taken
from the mine config's ranks, locally (mpirun) and under profiles/slurm (srun), and the sbatch call
the SLURM plugin builds for each such job is the intended one.

Dry runs (`-n`, marked `workflow`) only, in a copy of the repository: no cluster is needed (there is
none here); the plugin's own sbatch-command builder is called with the planned jobs' resources.
"""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parent.parent
RULES = REPO / "workflow" / "rules"
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
RUN_FUNCTIONS = {
    "run_compaction": "shear_cell",
    "run_shear": "shear_cell",
    "run_settle": "cave",
    "run_draw": "cave",
}
"""The cavefrag functions that run LIGGGHTS, and whose ranks they use (the config's shear_cell.ranks
or cave.dem.ranks)."""
MAIN_RULES = {"shear_compact", "shear_run", "cave_settle", "cave_draw", "cave_imz"}
"""The LIGGGHTS rules of the default target."""
SLURM_PROFILE = REPO / "profiles" / "slurm" / "config.yaml"


def rule_bodies() -> dict[str, str]:
    """Every rule of workflow/rules/*.smk: name -> the text of its body; a rule made by
    `use rule <parent> as <name> with:` has its parent's body followed by what it overrides."""
    bodies, derived = {}, []
    head = r"^\s*(?:rule (\w+)|use rule (\w+) as (\w+) with):\n"
    for smk in sorted(RULES.glob("*.smk")):
        text = smk.read_text()
        for rule, parent, name, body in re.findall(
            rf"{head}(.*?)(?=^\s*(?:use )?rule \w+|\Z)", text, re.M | re.S
        ):
            if rule:
                bodies[rule] = body
            else:
                derived.append((parent, name, body))
    for parent, name, body in derived:
        bodies[name] = bodies[parent] + body
    return bodies


def script_code(script: str) -> str:
    """A workflow script's text followed by the source of every ``cavefrag`` function or class it
    imports and uses, and of the functions of the same module those call in turn (a thin script hands
    the job to the package: what runs is read there too)."""
    text = (REPO / "workflow" / "scripts" / script).read_text()
    tree = ast.parse(text)
    imported = {
        alias.asname or alias.name: node.module
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("cavefrag")
        for alias in node.names
    }
    used = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and n.id in imported}
    sources = [text]
    for name in sorted(used):
        module = REPO / Path(*imported[name].split("."))
        path = module / "__init__.py" if module.is_dir() else module.with_suffix(".py")
        source = path.read_text()
        defined = {
            node.name: node
            for node in ast.parse(source).body
            if isinstance(node, ast.FunctionDef | ast.ClassDef)
        }
        wanted, seen = [name], set()
        while wanted:
            current = wanted.pop()
            if current in seen or current not in defined:
                continue
            seen.add(current)
            sources.append(ast.get_source_segment(source, defined[current]) or "")
            calls = (c.func for c in ast.walk(defined[current]) if isinstance(c, ast.Call))
            wanted += [f.id for f in calls if isinstance(f, ast.Name)]
    return "\n".join(sources)


def liggghts_rules() -> dict[str, str]:
    """Rule -> scene, for every rule whose script calls a function that runs LIGGGHTS (itself or
    through the package function it calls)."""
    found = {}
    for rule, body in rule_bodies().items():
        script = re.search(r'script:\s*\n\s*"\.\./scripts/(\w+\.py)"', body)
        if script:
            text = script_code(script[1])
            scenes = {scene for f, scene in RUN_FUNCTIONS.items() if re.search(rf"\b{f}\(", text)}
            assert len(scenes) <= 1, (rule, scenes)
            if scenes:
                found[rule] = scenes.pop()
    return found


LIGGGHTS_RULES = liggghts_rules()


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the repository's sources (no outputs): dry runs there plan every job."""
    dest = tmp_path_factory.mktemp("profiles") / "repo"
    ignored = shutil.ignore_patterns(
        ".git", ".venv", ".snakemake", "results", "logs", "__pycache__", "*.egg-info", "report.html"
    )
    shutil.copytree(REPO, dest, ignore=ignored)
    (dest / "ranks.yaml").write_text(
        yaml.safe_dump({"base": "config/ci.yaml", "shear_cell": {"ranks": 3}, "cave": {"dem": {"ranks": 5}}})
    )
    (dest / "ranks_one.yaml").write_text(
        yaml.safe_dump({"base": "config/ci.yaml", "shear_cell": {"ranks": 1}, "cave": {"dem": {"ranks": 6}}})
    )
    return dest


def dry_run(root: Path, *args: str) -> str:
    done = subprocess.run(
        [*SNAKEMAKE, "-n", *args], cwd=root, capture_output=True, text=True, check=False, timeout=300
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout + done.stderr


def planned(text: str) -> list[dict]:
    """The jobs of a dry run: rule, threads (1 unless printed), resources, outputs."""
    jobs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:\n)", text):
        head = re.match(r"(?:local)?rule (\w+):\n", block)
        if not head:
            continue
        fields = dict(re.findall(r"^    (\w+): (.*)$", block, re.M))
        resources = dict(item.split("=", 1) for item in fields.get("resources", "").split(", ") if item)
        jobs.append(
            {
                "rule": head[1],
                "threads": int(fields.get("threads", 1)),
                "resources": resources,
                "output": fields.get("output", ""),
            }
        )
    return jobs


def job_counts(text: str) -> dict[str, int]:
    table = text[text.index("Job stats:") :]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M) if m[1] != "total"}


def ranks_of(rule: str, shear: int, cave: int) -> int:
    return shear if LIGGGHTS_RULES[rule] == "shear_cell" else cave


# -- locally: threads = tasks = the config's ranks, mpi = mpirun --------------------------------------


@pytest.mark.workflow
def test_every_liggghts_rule_takes_threads_and_tasks_from_the_config_ranks(root):
    jobs = planned(dry_run(root, "--cores", "64", "--configfile", "ranks.yaml"))
    assert {job["rule"] for job in jobs} >= MAIN_RULES
    for job in jobs:
        res = job["resources"]
        if job["rule"] in LIGGGHTS_RULES:
            ranks = ranks_of(job["rule"], 3, 5)
            assert (job["threads"], res.get("tasks"), res.get("mpi")) == (ranks, str(ranks), "mpirun"), job
        else:
            assert "tasks" not in res and "mpi" not in res and job["threads"] == 1, job


@pytest.mark.workflow
def test_a_one_rank_rule_has_no_launcher_and_cores_cap_the_local_threads(root):
    jobs = planned(dry_run(root, "--cores", "2", "--configfile", "ranks_one.yaml"))
    for job in (j for j in jobs if j["rule"] in LIGGGHTS_RULES):
        res = job["resources"]
        if LIGGGHTS_RULES[job["rule"]] == "shear_cell":
            assert job["threads"] == 1 and res.get("tasks") == "1" and "mpi" not in res, job
        else:  # 6 ranks asked, --cores 2 grants 2 threads (the local ranks), tasks keep the config's
            assert job["threads"] == 2 and res.get("tasks") == "6" and res.get("mpi") == "mpirun", job


def test_every_rule_running_liggghts_takes_threads_and_resources_from_the_one_place():
    """A rule whose script runs LIGGGHTS: threads and resources from LIGGGHTS_RANKS/mpi_resources
    of its scene (common.smk), and a script that launches by job_launch on the job's threads and
    resources (itself, or handing them to the job function that does)."""
    assert set(LIGGGHTS_RULES) >= MAIN_RULES
    bodies = rule_bodies()
    for rule, scene in LIGGGHTS_RULES.items():
        body = bodies[rule]
        assert re.search(rf'^\s*threads: LIGGGHTS_RANKS\["{scene}"\]$', body, re.M), f"{rule}: threads"
        assert re.search(rf'^\s*resources:\n(\s+.*\n)*?\s+\*\*mpi_resources\("{scene}"\),$', body, re.M), (
            f"{rule}: resources"
        )
        script = re.search(r'"\.\./scripts/(\w+\.py)"', body)[1]
        text = script_code(script)
        assert re.search(r"snakemake\.threads,\s*snakemake\.resources", text), script
        assert re.search(r"\bjob_launch\(", text) and "with mpi_launcher(launcher):" in text, script
        assert "ranks=snakemake.threads" not in text, script
    others = {rule: body for rule, body in bodies.items() if rule not in LIGGGHTS_RULES}
    for rule, body in others.items():
        assert "mpi_resources(" not in body and "LIGGGHTS_RANKS" not in body, rule
    common = (RULES / "common.smk").read_text()
    assert common.count("LIGGGHTS_RANKS = {") == 1
    block = common[common.index("LIGGGHTS_RANKS = {") :]
    assert set(re.findall(r'^    "(\w+)": config', block, re.M)) == set(RUN_FUNCTIONS.values())


# -- profiles/slurm ---------------------------------------------------------------------------------


def test_slurm_profile_names_the_liggghts_rules_but_not_their_ranks():
    profile = yaml.safe_load(SLURM_PROFILE.read_text())
    default = yaml.safe_load((REPO / "profiles" / "default" / "config.yaml").read_text())
    assert profile["executor"] == "slurm"
    assert profile["configfile"] == default["configfile"]  # the same default mine
    assert set(profile["set-resources"]) == set(LIGGGHTS_RULES)  # every LIGGGHTS rule, no other
    for rule, res in profile["set-resources"].items():
        assert "tasks" not in res and "tasks_per_node" not in res, rule  # ranks: the config only
        assert "srun" in res["mpi"] and res["cpus_per_task"] == 1, rule
    assert "tasks" not in profile["default-resources"] and "mpi" not in profile["default-resources"]


@pytest.mark.workflow
@pytest.mark.parametrize(
    "form",
    [
        ("--executor", "slurm", "--profile", "profiles/slurm"),  # the local workflow profile read too
        ("--workflow-profile", "profiles/slurm"),  # the slurm profile alone
    ],
    ids=["profile", "workflow-profile"],
)
def test_slurm_dry_run_plans_the_local_jobs_with_srun(root, form):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    text = dry_run(root, *form, "--configfile", "ranks_one.yaml")
    assert job_counts(text) == job_counts(dry_run(root, "--cores", "2", "--configfile", "ranks_one.yaml"))
    for job in planned(text):
        res = job["resources"]
        if job["rule"] in LIGGGHTS_RULES and LIGGGHTS_RULES[job["rule"]] == "cave":
            assert (res.get("tasks"), res.get("mpi"), res.get("cpus_per_task")) == ("6", "srun", "1"), job
        elif job["rule"] in LIGGGHTS_RULES:  # 1 rank: a plain job, no launcher
            assert res.get("tasks") == "1" and "mpi" not in res and res.get("cpus_per_task") == "1", job
        else:
            assert "mpi" not in res and "tasks" not in res, job


@pytest.mark.workflow
def test_slurm_profile_config_is_the_default_mine_unless_given(root):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    default_name = yaml.safe_load((root / "config" / "config.yaml").read_text())["mine"]["name"]
    other = sorted((root / "config" / "mines").glob("*.yaml"))[0]
    other_name = yaml.safe_load(other.read_text())["mine"]["name"]
    plain = " ".join(job["output"] for job in planned(dry_run(root, "--workflow-profile", "profiles/slurm")))
    assert f"results/{default_name}/" in plain
    given = dry_run(
        root, "--workflow-profile", "profiles/slurm", "--configfile", str(other.relative_to(root))
    )
    outputs = " ".join(job["output"] for job in planned(given))
    assert f"results/{other_name}/" in outputs and f"results/{default_name}/" not in outputs  # replaced


class _Resources(dict):
    def __getattr__(self, name: str):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _sbatch(job: dict) -> str:
    from snakemake_executor_plugin_slurm.submit_string import get_submit_command

    resources = _Resources({k: int(v) if v.isdigit() else v for k, v in job["resources"].items()})
    fake = type("Job", (), {"threads": job["threads"], "resources": resources})()
    params = {
        "run_uuid": "uuid",
        "slurm_logfile": "log",
        "comment_str": "rule",
        "account": "",
        "partition": "",
        "workdir": ".",
    }
    return get_submit_command(fake, params)


@pytest.mark.workflow
def test_the_plugin_submits_each_liggghts_job_with_its_tasks_on_one_cpu_each(root):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    text = dry_run(root, "--workflow-profile", "profiles/slurm", "--configfile", "ranks_one.yaml")
    seen = set()
    for job in (j for j in planned(text) if j["rule"] in LIGGGHTS_RULES):
        call = _sbatch(job)  # the plugin raises WorkflowError for an MPI job it would refuse
        ranks = 6 if LIGGGHTS_RULES[job["rule"]] == "cave" else 1
        assert f"--ntasks={ranks}" in call and "--cpus-per-task=1" in call and "--nodes=1" in call, call
        assert ("mpi" in job["resources"]) == (ranks > 1)  # the jobstep starts srun itself only if not
        seen.add(job["rule"])
    assert seen == MAIN_RULES


@pytest.mark.workflow
def test_the_fine_cluster_config_is_estimated_and_plans_its_dem_jobs_on_64_ranks(root):
    """config/cluster_fine.yaml: the validator prints its elements, memory and time; a SLURM dry run plans
    every cave DEM job on the config's 64 ranks with srun."""
    done = subprocess.run(
        [sys.executable, "-m", "cavefrag.validate", "config/cluster_fine.yaml"],
        cwd=root, capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    elements = float(re.search(r"for ([0-9.e+]+) elements", done.stdout)[1])
    assert 2.0e5 < elements < 3.5e5, done.stdout  # 2 x 2 cells of 15 x 18 x 212 m at R = 0.5 m
    hours = float(re.search(r"time ≈ ([0-9.]+) h of LIGGGHTS on 64 rank", done.stdout)[1])
    assert 1.0 < hours < 100.0, done.stdout
    pytest.importorskip("snakemake_executor_plugin_slurm")
    text = dry_run(root, "--workflow-profile", "profiles/slurm", "--configfile", "config/cluster_fine.yaml")
    cave = [j for j in planned(text) if LIGGGHTS_RULES.get(j["rule"]) == "cave"]
    assert {j["rule"] for j in cave} == {"cave_settle", "cave_draw", "cave_imz"}
    for job in cave:
        assert (job["resources"].get("tasks"), job["resources"].get("mpi")) == ("64", "srun"), job
