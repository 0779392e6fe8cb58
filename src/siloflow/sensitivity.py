"""One factor at a time: what each engine or protocol choice does to the flow rate and the
outlet profiles, against a base point (config/sensitivity.yaml, docs/results.md: Sensitivity).

Per run: the quantities of siloflow.run_quantities.  Per level (``level_table``): the weighted
mean over seeds (siloflow.estimators.weighted_mean, the rule of every constant) and the
relative change against the base point, level / base - 1, with the errors of both combined.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import xarray as xr

from .estimators import weighted_mean
from .paper_points import fill_overlaps
from .run_quantities import EXTRA, QUANTITIES, run_quantities


def level_table(runs: list[dict], factors: dict, dr_fraction: float = 1.0, blocks: int = 10) -> xr.Dataset:
    """Dataset on dims (level, seed) from the runs of a sensitivity campaign.

    runs: dicts of factor, level, seed, path (siloflow.studies.sensitivity_table plus the run
    file) and optionally fill (its fill file, for the settled fill's largest pair overlap over
    the smaller radius, ``fill_overlap_max``; NaN without it); factors: the config's factors ({name: {label, base, levels}}).  Levels are the base
    point ('base') then every factor's levels in config order.  Variables: each quantity
    q (QUANTITIES, EXTRA) and q_err (seed mean), q_rel and q_rel_err (level / base - 1),
    q_run and q_run_err (per seed); n_particles, wall_clock_s (per run, fill included), status.
    """
    per = {(r["factor"], r["level"], r["seed"]): run_quantities(r["path"], dr_fraction, blocks) for r in runs}
    overlaps = {f: fill_overlaps(f)["fill_overlap_max"] for f in {r["fill"] for r in runs if r.get("fill")}}
    for r in runs:
        per[(r["factor"], r["level"], r["seed"])]["meta"]["fill_overlap_max"] = overlaps.get(r.get("fill"), math.nan)
    seeds = sorted({r["seed"] for r in runs})
    keys = [("base", "base")] + [(f, str(lv)) for f, spec in factors.items() for lv in spec["levels"]]
    names = ["base" if f == "base" else f"{f}: {lv}" for f, lv in keys]

    def grid(get, fill=np.nan, dtype=float):
        """(level, seed) array of get(run's quantities); ``fill`` where a run is missing."""
        return np.array([[get(per[(f, lv, s)]) if (f, lv, s) in per else fill for s in seeds]
                         for f, lv in keys], dtype=dtype)

    data = {}
    for q in (*QUANTITIES, *EXTRA):
        val, err = grid(lambda p: p[q][0]), grid(lambda p: p[q][1])
        mean = np.array([weighted_mean(val[i], err[i])[:2] for i in range(len(keys))])
        m, e = mean[:, 0], mean[:, 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            rel = m / m[0] - 1
            rel_err = (m / m[0]) * np.hypot(e / m, e[0] / m[0])
        rel_err[0] = 0.0
        label, units = {**QUANTITIES, **EXTRA}[q]
        data[q] = ("level", m, {"units": units, "long_name": f"{label}, weighted mean over seeds"})
        data[q + "_err"] = ("level", e, {"units": units, "long_name": f"standard error of {label}"})
        data[q + "_rel"] = ("level", rel, {"units": "1", "long_name": f"{label}: level / base - 1"})
        data[q + "_rel_err"] = ("level", rel_err, {"units": "1", "long_name": f"standard error of {q}_rel"})
        data[q + "_run"] = (("level", "seed"), val, {"units": units, "long_name": f"{label} per run"})
        data[q + "_run_err"] = (("level", "seed"), err, {"units": units, "long_name": f"standard error of {q}_run"})
    for key, units in (("n_particles", "1"), ("wall_clock_s", "s"), ("fill_bulk_volume_fraction", "1"),
                       ("fill_overlap_max", "1")):
        data[key] = (("level", "seed"), grid(lambda p: p["meta"][key]), {"units": units, "long_name": key.replace("_", " ")})
    data["status"] = (("level", "seed"), grid(lambda p: p["meta"]["status"], "", str), {"long_name": "run status"})
    ds = xr.Dataset(data, coords={
        "level": names, "seed": seeds,
        "factor": ("level", [f for f, _ in keys]), "level_value": ("level", [lv for _, lv in keys]),
        "factor_label": ("level", ["base point" if f == "base" else factors[f]["label"] for f, _ in keys]),
        "base_value": ("level", ["" if f == "base" else str(factors[f]["base"]) for f, _ in keys]),
    })
    ds.attrs.update(title="silodem sensitivity study: one factor at a time around a base point",
                    base_spec_yaml=per[("base", "base", seeds[0])]["meta"]["spec_yaml"],
                    runs=json.dumps([{**{k: r[k] for k in ("factor", "level", "seed")}, "path": str(r["path"]),
                                      "git_revision": per[(r["factor"], r["level"], r["seed"])]["meta"]["git_revision"]}
                                     for r in runs]),
                    annulus_width_over_r_fine=dr_fraction, blocks=blocks, Conventions="CF-1.10")
    return ds


def level_frame(ds: xr.Dataset) -> pd.DataFrame:
    """One row per level: factor, level, its base value, each quantity with error and
    relative change, n_particles and the cost (wall-clock seconds summed over seeds)."""
    cols = {"factor": ds.factor.values, "factor_label": ds.factor_label.values, "level": ds.level_value.values,
            "base_level": ds.base_value.values}
    for q in (*QUANTITIES, *EXTRA):
        for suffix in ("", "_err", "_rel", "_rel_err"):
            cols[q + suffix] = ds[q + suffix].values
    cols["n_particles"] = ds.n_particles.max("seed").values
    cols["fill_bulk_volume_fraction"] = ds.fill_bulk_volume_fraction.mean("seed").values
    cols["fill_overlap_max"] = ds.fill_overlap_max.max("seed").values
    cols["wall_clock_s"] = ds.wall_clock_s.sum("seed").values
    return pd.DataFrame(cols)


def run_frame(ds: xr.Dataset) -> pd.DataFrame:
    """One row per run (level, seed) with every quantity and its error."""
    rows = []
    for i, name in enumerate(ds.level.values):
        for j, seed in enumerate(ds.seed.values):
            row = dict(level=name, factor=str(ds.factor.values[i]), level_value=str(ds.level_value.values[i]),
                       seed=int(seed), status=str(ds.status.values[i, j]),
                       n_particles=ds.n_particles.values[i, j], wall_clock_s=ds.wall_clock_s.values[i, j],
                       fill_bulk_volume_fraction=ds.fill_bulk_volume_fraction.values[i, j],
                       fill_overlap_max=ds.fill_overlap_max.values[i, j])
            for q in (*QUANTITIES, *EXTRA):
                row[q], row[q + "_err"] = ds[q + "_run"].values[i, j], ds[q + "_run_err"].values[i, j]
            rows.append(row)
    return pd.DataFrame(rows)


def significant(ds: xr.Dataset, q: str, n_sigma: float = 2.0) -> np.ndarray:
    """True per level where |q_rel| exceeds n_sigma of its error (the base: False)."""
    rel, err = ds[q + "_rel"].values, ds[q + "_rel_err"].values
    out = np.abs(rel) > n_sigma * err
    out[0] = False
    return out


__all__ = ["QUANTITIES", "EXTRA", "run_quantities", "level_table", "level_frame", "run_frame", "significant"]
