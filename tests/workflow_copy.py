"""Helpers of the workflow tests: a copy of the checkout to run Snakemake in, and the job
counts a dry run plans."""
import pathlib
import shutil
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[1]


def copy_checkout(tmp_path) -> pathlib.Path:
    """tmp_path / 'wf': the checkout without results, Snakemake's state, git or caches."""
    work = tmp_path / "wf"
    shutil.copytree(ROOT, work, ignore=shutil.ignore_patterns("results", ".snakemake", ".git", "__pycache__"))
    return work


def dry_run_jobs(work, target) -> dict:
    """{rule: jobs} of `snakemake -n --cores 2 target` in ``work`` (its 'Job stats' table);
    the dry run must succeed."""
    res = subprocess.run(["snakemake", "-n", "--cores", "2", target], cwd=work, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr + res.stdout
    lines = res.stdout.splitlines()
    start = lines.index("Job stats:") + 3                 # after the 'job count' header and its rule
    jobs = {}
    for line in lines[start:]:
        rule, count = line.split()
        if rule == "total":
            return jobs
        jobs[rule] = int(count)
    raise AssertionError(f"no job table in the dry run's output:\n{res.stdout}")
