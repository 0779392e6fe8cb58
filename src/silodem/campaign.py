"""Run specs of a campaign: the workflow's (case, chi_f, R, seed) -> a silodem run spec; the
priorities of the paper-points jobs and the wall time of a set of jobs on N cores."""
from __future__ import annotations

import copy
import itertools


def _merged(base: dict, over: dict) -> dict:
    """``base`` with ``over`` merged in, nested mappings key by key (copies)."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merged(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def run_spec(case: str, case_config: dict, run_config: dict, chi_f: float, orifice_radius: float, seed: int) -> dict:
    """Spec mapping of one run.  case_config holds silo_radius and n_particles or fill_height
    (and optional material overrides, and ``run``: spec keys for this case only, merged over
    run_config); run_config holds spec keys shared by every run."""
    spec = _merged(run_config, case_config.get("run") or {})
    spec.update(case=case, chi_f=float(chi_f), orifice_radius=float(orifice_radius), seed=int(seed))
    for key in ("silo_radius", "n_particles", "fill_height", "density", "r_fine", "r_coarse"):
        if case_config.get(key) is not None:
            spec[key] = case_config[key]
    return spec


def fill_spec(case: str, case_config: dict, run_config: dict, chi_f: float, seed: int) -> dict:
    """Spec of the settled fill shared by every R of (case, chi_f, seed): a run spec with the
    smallest R of the case (the fill does not depend on R)."""
    return run_spec(case, case_config, run_config, chi_f, min(case_config["orifice_radius"]), seed)


def fmt(x) -> str:
    """Number as it appears in run paths, exactly (0.16 -> '0.16', 1.0 -> '1', 0.0123456789 ->
    '0.0123456789'): float(fmt(x)) == x, so two values never share a path."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def check_specs(config: dict) -> None:
    """Validate every run's spec and its fill's (silodem.spec.load_spec) when the workflow is
    planned; raises SpecError naming the run (case, chi_f, R, seed) and the key."""
    from .spec import SpecError, load_spec
    for r in run_table(config):
        case = config["campaign"][r["case"]]
        specs = (("run", run_spec(r["case"], case, config["run"], float(r["chi"]), float(r["R"]), r["seed"])),
                 ("fill", fill_spec(r["case"], case, config["run"], float(r["chi"]), r["seed"])))
        for what, spec in specs:
            try:
                load_spec(spec)
            except SpecError as exc:
                raise SpecError(f"config: the {what} spec of case={r['case']} chi_f={r['chi']} R={r['R']} "
                                f"seed={r['seed']} is invalid: {exc}") from None


def run_table(config: dict) -> list[dict]:
    """Every run of a workflow config: dicts of case, chi, R (path strings) and seed (int)."""
    return [
        dict(case=case, chi=fmt(chi), R=fmt(R), seed=seed)
        for case, sweep in config["campaign"].items()
        for chi, R, seed in itertools.product(sweep["chi_f"], sweep["orifice_radius"], config["seeds"])
    ]


def sensitivity_table(sconfig: dict) -> list[dict]:
    """Every run of a sensitivity config (config/sensitivity.yaml): the base point and, per
    factor, each level's overrides merged over it, for every seed.  Returns dicts of name
    (run path stem), factor, level (the base's runs carry factor 'base' and level 'base'),
    seed, spec (mapping) and fill (the name of the first run with the same settled fill, so
    that runs differing only in discharge rules share it).  Raises ValueError naming the
    factor and level of a bad spec, or of a level equal to the base point."""
    from .spec import SpecError, load_spec

    def checked(spec, where):
        try:
            return load_spec(spec)
        except (SpecError, ValueError) as err:
            raise ValueError(f"sensitivity {where}: {err}") from None

    rows, fills = [], {}
    for seed in sconfig["seeds"]:
        base = _merged(sconfig["base"], {"seed": int(seed)})
        base_spec = checked(base, "base point")
        points = [("base", "base", base, base_spec)]
        for factor, f in sconfig["factors"].items():
            for level, over in f["levels"].items():
                spec = _merged(base, over)
                parsed = checked(spec, f"factor {factor!r}, level {level!r}")
                if parsed.digest() == base_spec.digest():
                    raise ValueError(f"sensitivity factor {factor!r}, level {level!r}: the same run as the base "
                                     f"point (the base level is {f['base']!r})")
                points.append((factor, str(level), spec, parsed))
        for factor, level, spec, parsed in points:
            name = "base" if factor == "base" else f"{factor}-{level}"
            name = f"{name}_s{seed}"
            fill = fills.setdefault(parsed.fill_digest(), name)
            rows.append(dict(name=name, factor=factor, level=level, seed=int(seed), spec=spec, fill=fill))
    return rows


def paper_points_table(pconfig: dict) -> list[dict]:
    """Every run of a paper-points config (config/paper_points.yaml): each point's spec at
    each of its chi_f, and each extra run (an entry of ``extra``: its point's spec with the
    extra's keys merged over it, at its one chi_f), for every seed.  Returns dicts of name
    (run path stem, e.g. 'A_chi0.25_s1'), group (the point or extra's key), point (the case
    group it belongs to), chi_f, seed and spec (mapping).  Raises ValueError naming the group
    and chi_f of a bad spec, or an extra whose point does not exist."""
    from .spec import SpecError, load_spec

    groups = [(g, g, p["spec"], p["chi_f"]) for g, p in pconfig["points"].items()]
    for g, x in (pconfig.get("extra") or {}).items():
        if x["point"] not in pconfig["points"]:
            raise ValueError(f"paper points: extra {g!r} names point {x['point']!r}; the points are "
                             f"{sorted(pconfig['points'])}")
        groups.append((g, x["point"], _merged(pconfig["points"][x["point"]]["spec"], x["spec"]), [x["chi_f"]]))
    rows = []
    for seed in pconfig["seeds"]:
        for group, point, spec, chis in groups:
            for chi in chis:
                full = _merged(pconfig["run"], spec)
                full.update(chi_f=float(chi), seed=int(seed))
                try:
                    load_spec(full)
                except (SpecError, ValueError) as err:
                    raise ValueError(f"paper points {group!r}, chi_f = {chi}: {err}") from None
                rows.append(dict(name=f"{group}_chi{fmt(chi)}_s{seed}", group=group, point=point,
                                 chi_f=float(chi), seed=int(seed), spec=full))
    return rows


def paper_points_priorities(rows: list[dict]) -> dict[str, int]:
    """Snakemake priority of each paper-points run's fill and discharge (name -> int, higher
    first): the runs ranked by grains x time steps per simulated second of their discharge
    (spec.derived n_particles / dt_s, ties by name).  With few cores the longest chains then
    start first and the short runs fill the gaps at the end (longest processing time first);
    without priorities Snakemake may queue a 40-minute chain behind short jobs and leave one
    core idle while it ends.  ``rows``: paper_points_table."""
    from .spec import load_spec

    weight = {}
    for r in rows:
        d = load_spec(r["spec"]).derived
        weight[r["name"]] = d["n_particles"] / d["dt_s"]
    ranked = sorted(weight, key=lambda name: (weight[name], name))
    return {name: rank for rank, name in enumerate(ranked)}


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
