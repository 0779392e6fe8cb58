"""Wall time of the paper's points on a number of cores, from the job costs of a run already made.

Takes each run's fill and discharge seconds from a paper-points table (``points.csv``:
``fill_job_wall_s`` and ``run_job_wall_s``, Snakemake's benchmark wall seconds of each
1-thread job) and schedules them as ``snakemake --cores N`` does with the workflow's
priorities (``siloflow.studies.paper_points_priorities``; a run's discharge after its fill;
``siloflow.schedule.list_schedule``).  Prints per core count the bound (the job seconds over the
cores at full use, or the longest fill + discharge chain once there are enough cores), the
makespan in the workflow's priority order and in the reverse order, and, with every job's
cost drawn anew within +-``--jitter`` (a machine whose speed varies), the mean and the largest
makespan over its bound.  Numba's compilation in a fresh checkout (about a minute in each of
the first jobs) is not in the costs.

    python benchmarks/paper_points_schedule.py                         # the ten, 1-16 cores
    python benchmarks/paper_points_schedule.py --runs all --cores 2    # the fourteen
"""
import argparse
import pathlib
import sys

import numpy as np
import pandas as pd
import yaml

from siloflow.schedule import list_schedule
from siloflow.studies import paper_points_priorities, paper_points_table

REPO = pathlib.Path(__file__).resolve().parents[1]


def jobs_of(costs: pd.DataFrame, names, priority) -> dict:
    """list_schedule's jobs: each run's fill, then its discharge, at the run's priority."""
    jobs = {}
    for n in names:
        jobs[f"fill {n}"] = (costs.loc[n, "fill_job_wall_s"], priority[n], None)
        jobs[f"run {n}"] = (costs.loc[n, "run_job_wall_s"], priority[n], f"fill {n}")
    return jobs


def chain_seconds(costs: pd.DataFrame, names) -> pd.Series:
    """Each run's fill and discharge seconds together."""
    return costs.loc[names, "fill_job_wall_s"] + costs.loc[names, "run_job_wall_s"]


def bound(costs: pd.DataFrame, names, cores: int) -> float:
    """No schedule ends sooner [s]: the job seconds over the cores, or the longest chain."""
    chains = chain_seconds(costs, names)
    return max(chains.sum() / cores, chains.max())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=pathlib.Path, default=REPO / "reference/paper_points/points.csv",
                    help="paper-points table with the job costs (default: the shipped reduction)")
    ap.add_argument("--config", type=pathlib.Path, default=REPO / "config/paper_points.yaml",
                    help="paper-points config whose priorities order the jobs")
    ap.add_argument("--runs", choices=["ten", "all"], default="ten",
                    help="ten: the runs of `points:` (snakemake paper_points_ten); all: with the extras")
    ap.add_argument("--cores", type=int, nargs="+", default=[1, 2, 4, 8, 16])
    ap.add_argument("--jitter", type=float, default=0.1, help="relative spread of each job's cost")
    ap.add_argument("--samples", type=int, default=300)
    args = ap.parse_args()
    for path in (args.points, args.config):
        if not path.is_file():
            sys.exit(f"error: {path} not found")
    config = yaml.safe_load(args.config.read_text())
    rows = paper_points_table(config)
    priority = paper_points_priorities(rows)
    names = [r["name"] for r in rows if args.runs == "all" or r["group"] in config["points"]]
    costs = pd.read_csv(args.points, comment="#").set_index("name")
    missing = sorted(set(names) - set(costs.index))
    if missing:
        sys.exit(f"error: {args.points} has no costs for the runs {missing} of {args.config}")
    reverse = {n: -p for n, p in priority.items()}
    chains = chain_seconds(costs, names)
    print(f"{len(names)} runs, {chains.sum():.0f} s of job time, longest chain {chains.max() / 60:.1f} min; "
          f"costs from {args.points}")
    print(f"{'cores':>5s} {'bound':>9s} {'priority':>9s} {'reversed':>9s} "
          f"{'jitter: mean over bound':>27s} {'largest':>8s}   [min]")
    for cores in args.cores:
        rng = np.random.default_rng([1, cores])      # each row's draws independent of the others
        makespan, _ = list_schedule(jobs_of(costs, names, priority), cores)
        reversed_, _ = list_schedule(jobs_of(costs, names, reverse), cores)
        loss = []
        for _ in range(args.samples):
            drawn = costs.copy()
            for col in ("fill_job_wall_s", "run_job_wall_s"):
                drawn[col] = costs[col] * rng.uniform(1 - args.jitter, 1 + args.jitter, len(costs))
            loss.append(list_schedule(jobs_of(drawn, names, priority), cores)[0] - bound(drawn, names, cores))
        print(f"{cores:5d} {bound(costs, names, cores) / 60:9.1f} {makespan / 60:9.1f} {reversed_ / 60:9.1f} "
              f"{np.mean(loss) / 60:27.2f} {np.max(loss) / 60:8.2f}")


if __name__ == "__main__":
    main()
