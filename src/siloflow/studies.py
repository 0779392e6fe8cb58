"""The studies beside the default campaign, each from its own config file: the sensitivity
study (config/sensitivity.yaml) and the paper's ten points (config/paper_points.yaml); their
runs' specs and names, and the order in which the ten points' jobs should start."""
from __future__ import annotations

from silodem.spec import SpecError, load_spec

from .campaign import path_number, merged


def sensitivity_table(sconfig: dict) -> list[dict]:
    """Every run of a sensitivity config (config/sensitivity.yaml): the base point and, per
    factor, each level's overrides merged over it, for every seed.  Returns dicts of name
    (run path stem), factor, level (the base's runs carry factor 'base' and level 'base'),
    seed, spec (mapping) and fill (the name of the first run with the same settled fill, so
    that runs differing only in discharge rules share it).  Raises ValueError naming the
    factor and level of a bad spec, or of a level equal to the base point."""
    def checked(spec, where):
        try:
            return load_spec(spec)
        except (SpecError, ValueError) as err:
            raise ValueError(f"sensitivity {where}: {err}") from None

    rows, fills = [], {}
    for seed in sconfig["seeds"]:
        base = merged(sconfig["base"], {"seed": int(seed)})
        base_spec = checked(base, "base point")
        points = [("base", "base", base, base_spec)]
        for factor, f in sconfig["factors"].items():
            for level, over in f["levels"].items():
                spec = merged(base, over)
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
    extra's keys merged over it, at its one chi_f), for every seed (an extra's own ``seeds``,
    where it gives them, among the config's).  Returns dicts of name
    (run path stem, e.g. 'A_chi0.25_s1'), group (the point or extra's key), point (the case
    group it belongs to), chi_f, seed and spec (mapping).  Raises ValueError naming the group
    and chi_f of a bad spec, an extra whose point does not exist, or an extra's seed that is not
    one of the config's."""
    seeds = [int(s) for s in pconfig["seeds"]]
    groups = [(g, g, p["spec"], p["chi_f"], seeds) for g, p in pconfig["points"].items()]
    for g, x in (pconfig.get("extra") or {}).items():
        if x["point"] not in pconfig["points"]:
            raise ValueError(f"paper points: extra {g!r} names point {x['point']!r}; the points are "
                             f"{sorted(pconfig['points'])}")
        own = [int(s) for s in x.get("seeds", seeds)]
        if set(own) - set(seeds):
            raise ValueError(f"paper points: extra {g!r} has seeds {sorted(set(own) - set(seeds))} that are not "
                             f"among the config's seeds {seeds}")
        groups.append((g, x["point"], merged(pconfig["points"][x["point"]]["spec"], x["spec"]), [x["chi_f"]], own))
    rows = []
    for seed in seeds:
        for group, point, spec, chis, group_seeds in groups:
            if seed not in group_seeds:
                continue
            for chi in chis:
                full = merged(pconfig["run"], spec)
                full.update(chi_f=float(chi), seed=int(seed))
                try:
                    load_spec(full)
                except (SpecError, ValueError) as err:
                    raise ValueError(f"paper points {group!r}, chi_f = {chi}: {err}") from None
                rows.append(dict(name=f"{group}_chi{path_number(chi)}_s{seed}", group=group, point=point,
                                 chi_f=float(chi), seed=int(seed), spec=full))
    return rows


def paper_points_priorities(rows: list[dict]) -> dict[str, int]:
    """Snakemake priority of each paper-points run's fill and discharge (name -> int, higher
    first): the runs ranked by grains x time steps per simulated second of their discharge
    (spec.derived n_particles / dt_s, ties by name).  With few cores the longest chains then
    start first and the short runs fill the gaps at the end (longest processing time first);
    without priorities Snakemake may queue a 40-minute chain behind short jobs and leave one
    core idle while it ends.  ``rows``: paper_points_table."""
    weight = {}
    for r in rows:
        d = load_spec(r["spec"]).derived
        weight[r["name"]] = d["n_particles"] / d["dt_s"]
    ranked = sorted(weight, key=lambda name: (weight[name], name))
    return {name: rank for rank, name in enumerate(ranked)}
