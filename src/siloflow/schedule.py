"""The wall time of a set of jobs on N cores, as Snakemake's scheduler runs them."""
from __future__ import annotations


def list_schedule(jobs: dict, cores: int) -> tuple[float, dict]:
    """Wall time [s] of ``jobs`` run on ``cores`` identical cores by a greedy list scheduler,
    as Snakemake runs a workflow's jobs with priorities: whenever a core is free it starts the
    ready job of highest priority (ties by name).  ``jobs``: name -> (seconds, priority,
    prerequisite name or None); a job is ready once its prerequisite has ended.  Returns the
    makespan and name -> (start, end) [s].  Raises ValueError for a prerequisite that is not
    a job, jobs that wait for each other, or ``cores`` < 1."""
    if cores < 1:
        raise ValueError(f"cores = {cores!r}: need at least 1")
    for name, (_, _, before) in jobs.items():
        if before is not None and before not in jobs:
            raise ValueError(f"job {name!r} waits for {before!r}, which is not a job")
    times, running, waiting, now = {}, [], set(jobs), 0.0
    while waiting or running:
        ready = sorted((j for j in waiting if jobs[j][2] is None or jobs[j][2] in times
                        and times[jobs[j][2]][1] <= now), key=lambda j: (-jobs[j][1], j))
        for j in ready[:cores - len(running)]:
            waiting.discard(j)
            running.append(j)
            times[j] = (now, now + float(jobs[j][0]))
        if not running:
            raise ValueError(f"jobs {sorted(waiting)} wait for each other")
        now = min(times[j][1] for j in running)
        running = [j for j in running if times[j][1] > now]
    return now, times
