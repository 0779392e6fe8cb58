"""One factor at a time: what each engine or protocol choice does to the flow rate and the
outlet profiles, against a base point (config/sensitivity.yaml, README: Sensitivity).

Per run (``run_quantities``): W, Omega phi_c = W / (rho pi sqrt(g) R^(5/2)), phi_c and the
exponent 1/nu of phi(r) (fitted inside r = R - r_c, as the constants), V_c / sqrt(2 g R) =
sqrt(gamma) and the exponent a of V(r), phi_B (bulk slab probe in the steady window), the fine
number fraction of the crossings inside r = R - r_c over the bulk's, W over Eq. 8 with the
paper's constants; each with its standard error.  Per level (``level_table``): the weighted
mean over seeds (siloflow.estimators.weighted_mean, the rule of every constant) and the
relative change against the base point, level / base - 1, with the errors of both combined.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import xarray as xr

from . import models
from .constants import profile_fit
from .datasets import case_dataset, grain_radii, inside_coarse_free_edge
from .estimators import weighted_mean

#: name: (label, units), in the figure's panel order
QUANTITIES = {
    "W": ("W", "kg s-1"),
    "omega_phi_c": ("Omega phi_c", "1"),
    "phi_c": ("phi_c", "1"),
    "vc_scaled": ("V_c / sqrt(2 g R)", "1"),
    "velocity_exponent": ("a of V(r)", "1"),
    "phi_exponent": ("1/nu of phi(r)", "1"),
    "phi_B": ("phi_B", "1"),
    "fine_fraction_ratio": ("outlet / bulk fine fraction", "1"),
}
EXTRA = {
    "W_over_eq8": ("W / Eq. 8 (paper's phi_inf, alpha)", "1"),
}


def run_quantities(path, dr_fraction: float = 1.0, blocks: int = 10) -> dict:
    """{name: (value, error)} of one run file for QUANTITIES and EXTRA, plus 'meta': spec
    values, grain count, status, fill packing, wall time (NaN where the run had no steady
    flow or a profile fit failed)."""
    with xr.open_dataset(path) as raw:
        attrs = dict(raw.attrs)
    ds = case_dataset([path], "run", dr_fraction, blocks)
    run = ds.isel(chi_f=0, R=0, seed=0)
    chi, R, rho = float(run.chi_f), float(run.R), float(run.rho)
    nan = (math.nan, math.nan)
    out = {k: nan for k in (*QUANTITIES, *EXTRA)}
    W, W_err = float(run.W), float(run.W_err)
    if np.isfinite(W):
        out["W"] = (W, W_err)
        om = float(models.omega_phi_c(W, rho, R))
        out["omega_phi_c"] = (om, om * W_err / W)
        eq8 = float(models.flow_rate_eq8(float(run.R_prime), rho, float(run.r_e)))
        out["W_over_eq8"] = (W / eq8, W_err / eq8)
        out["phi_B"] = (float(run.phi_B), float(run.phi_B_err))
        vfit, pfit = profile_fit(run, inside_coarse_free_edge(ds, run.r_center.values, chi, R))
        if vfit is not None:
            g, g_err = vfit.value("gamma"), vfit.error("gamma")
            out["vc_scaled"] = (math.sqrt(g), 0.5 * g_err / math.sqrt(g))
            out["velocity_exponent"] = (vfit.value("a"), vfit.error("a"))
            nu, nu_err = pfit.value("nu"), pfit.error("nu")
            out["phi_c"] = (pfit.value("phi_c"), pfit.error("phi_c"))
            out["phi_exponent"] = (1.0 / nu, nu_err / nu**2)
        out["fine_fraction_ratio"] = _fine_fraction_ratio(ds, run, chi, R)
    spec = json.loads(ds.attrs["runs"])[0]
    out["meta"] = dict(status=attrs["status"], n_particles=int(attrs["n_particles"]),
                       r_e=float(run.r_e), R_prime=float(run.R_prime), rho=rho,
                       steady_crossings=int(attrs["steady_crossings"]),
                       fill_bulk_volume_fraction=float(attrs.get("fill_bulk_volume_fraction", math.nan)),
                       fill_protocol=attrs.get("fill_protocol", ""),
                       wall_clock_s=float(attrs["wall_clock_s"]) + float(attrs["fill_wall_clock_s"]),
                       git_revision=attrs["git_revision"], spec_yaml=spec["spec_yaml"])
    return out


def _fine_fraction_ratio(ds, run, chi, R):
    """Fine number fraction of the steady crossings inside r = R - r_c, over the bulk's
    (1: no radial segregation at the outlet); binomial error.  NaN for one species."""
    if not 0 < chi < 1:
        return math.nan, math.nan
    r_f, r_c = grain_radii(ds)
    centres, n = run.r_center_f.values, run.n_crossings_f.values
    inside = centres + 0.5 * r_f <= R - r_c + 1e-12
    total = float(np.sum(n[inside]))
    if total == 0:
        return math.nan, math.nan
    n_fine = float(np.nansum(run.fine_fraction.values[inside] * n[inside]))
    f = n_fine / total
    bulk = float(run.fine_number_fraction)
    return f / bulk, math.sqrt(f * (1 - f) / total) / bulk


def level_table(runs: list[dict], factors: dict, dr_fraction: float = 1.0, blocks: int = 10) -> xr.Dataset:
    """Dataset on dims (level, seed) from the runs of a sensitivity campaign.

    runs: dicts of factor, level, seed, path (silodem.campaign.sensitivity_table plus the run
    file); factors: the config's factors ({name: {label, base, levels}}).  Levels are the base
    point ('base') then every factor's levels in config order.  Variables: each quantity
    q (QUANTITIES, EXTRA) and q_err (seed mean), q_rel and q_rel_err (level / base - 1),
    q_run and q_run_err (per seed); n_particles, wall_clock_s (per run, fill included), status.
    """
    per = {(r["factor"], r["level"], r["seed"]): run_quantities(r["path"], dr_fraction, blocks) for r in runs}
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
    for key, units in (("n_particles", "1"), ("wall_clock_s", "s"), ("fill_bulk_volume_fraction", "1")):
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
                       fill_bulk_volume_fraction=ds.fill_bulk_volume_fraction.values[i, j])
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
