"""From run files to one xarray Dataset per case: W, bulk probes and outlet profiles with
their errors on dims (chi_f, R, seed[, species, annulus]), with every run's provenance.

Opening a dataset and plotting one variable is the first step::

    ds = xarray.open_dataset("results/datasets/case_A.nc")
    ds.W.sel(seed=1).plot.line(x="R", hue="chi_f")
"""
from __future__ import annotations

import json

import numpy as np
import xarray as xr
from silodem.output import DERIVED_ATTRS, RUN_ATTRS
from silodem.summary import flow_rate

from .estimators import (MIN_ANNULUS_CROSSINGS, bulk_probe, fine_fraction_profile, radial_profiles,
                         steady_selection)

SPECIES = ("all", "fine", "coarse")
PROFILE_VARS = {
    "J": ("kg m-2 s-1", "mass flux through the orifice annulus"),
    "phi": ("1", "volume fraction at the orifice, sum(V_i/|vz_i|)/(T A)"),
    "V": ("m s-1", "downward velocity at the orifice, J/(rho phi) (mass-weighted harmonic mean)"),
    "v_mean_arithmetic": ("m s-1", "plain mean of |vz| of the crossings (flux-weighted, biased high)"),
}
SCALARS = {
    "W": ("kg s-1", "mass flow rate (downward crossings in the steady window)"),
    "v_S": ("m s-1", "bulk downward velocity in the slab probe"),
    "phi_B": ("1", "bulk volume fraction in the slab probe"),
}


#: First silodem results version whose run files describe themselves (silodem.output.RUN_ATTRS).
MIN_RESULTS_VERSION = 7
#: Material attributes every run of a case dataset shares, copied to the dataset's attributes.
CASE_ATTRS = ("r_fine_m", "r_coarse_m", "density_kg_m3")


def grain_radii(ds: xr.Dataset) -> tuple[float, float]:
    """(r_fine, r_coarse) [m] of a case dataset."""
    return float(ds.attrs["r_fine_m"]), float(ds.attrs["r_coarse_m"])


def run_attrs(attrs: dict, path) -> dict:
    """The self-description of a run file (silodem.output.RUN_ATTRS, DERIVED_ATTRS) from its
    attributes; raises ValueError naming the file if it predates them (results version < 7)."""
    version = int(attrs.get("results_version", 0))
    missing = [k for k in (*RUN_ATTRS, *DERIVED_ATTRS) if k not in attrs]
    if version < MIN_RESULTS_VERSION or missing:
        raise ValueError(f"run file {path} (silodem results version {version}) lacks the attributes "
                         f"{', '.join(missing) or '-'}: siloflow reads run files of results version >= "
                         f"{MIN_RESULTS_VERSION}; rerun the simulation (snakemake reruns it by itself)")
    return {k: attrs[k].item() if isinstance(attrs[k], np.generic) else attrs[k] for k in (*RUN_ATTRS, *DERIVED_ATTRS)}


def inside_coarse_free_edge(ds: xr.Dataset, r_center, chi_f, R):
    """True for the annuli (centres r_center [m]) lying wholly inside the radius beyond which
    the largest grains of the mixture cannot cross the orifice (their centres stay one radius
    inside the rim): R - r_coarse, or R - r_fine for fines only (chi_f = 1).  Outlet profiles
    beyond it hold the smaller grains only, by geometry.  Scalars, arrays or DataArrays."""
    r_f, r_c = grain_radii(ds)
    half_width = 0.5 * ds.attrs["annulus_width_over_r_fine"] * r_f
    largest = r_c + (r_f - r_c) * (chi_f >= 1.0)
    return r_center + half_width <= R - largest + 1e-12


def counted_annuli(ds: xr.Dataset, name: str) -> xr.DataArray:
    """True for the annuli whose profile point ``name`` rests on at least
    estimators.MIN_ANNULUS_CROSSINGS steady crossings (``n_crossings`` of its species, or
    ``n_crossings_f`` for a variable on ``annulus_f``, the fine fraction): the annuli that are
    drawn and fitted.  A DataArray on the count's dims, from any dataset of this module's
    schema (a case dataset or one run of it); NaN counts (padding) are False."""
    count = "n_crossings_f" if "annulus_f" in ds[name].dims else "n_crossings"
    if count not in ds:
        raise ValueError(f"the dataset has no {count}: the annuli of {name} cannot be held to "
                         f"the minimum count of {MIN_ANNULUS_CROSSINGS} crossings")
    return ds[count] >= MIN_ANNULUS_CROSSINGS


def _attrs(units, long_name):
    return {"units": units, "long_name": long_name}


def _bulk(run, t0, t1, blocks):
    """v_S and phi_B with block errors; fewer blocks (>= 5) where the probes are sparse."""
    pt = run.probe_time.values
    n = int(np.sum((pt >= t0) & (pt < t1)))
    nb = min(blocks, n // 2)
    if nb < 5:
        return {"v_S": (np.nan, np.nan), "phi_B": (np.nan, np.nan)}
    bulk = bulk_probe(pt, run.slab_velocity.values, run.slab_volume_fraction.values, t0, t1, nb)
    return {"v_S": (bulk["v_S"], bulk["v_S_err"]), "phi_B": (bulk["phi_B"], bulk["phi_B_err"])}


def summarize_run(path, dr_fraction: float = 1.0, blocks: int = 10) -> xr.Dataset:
    """One run file -> a Dataset with length-1 dims chi_f, R, seed: W, v_S, phi_B (each with
    a standard error from ``blocks`` block averages), r_e, R' = R/r_e, particle numbers, and
    the outlet profiles (annuli of width dr_fraction x r_f, per species) and the fine fraction
    per annulus of width r_f."""
    with xr.open_dataset(path) as run:
        run = run.load()
    a = run.attrs
    me = run_attrs(a, path)
    R, r_f = float(me["orifice_radius_m"]), float(me["r_fine_m"])
    chi_f, seed = float(me["chi_f"]), int(me["seed"])
    steady = np.isfinite(a["steady_start_s"]) and a["steady_end_s"] > a["steady_start_s"] \
        and a["steady_crossings"] >= 4 * blocks
    data = _run_scalars(run, me, steady, blocks)
    n_ann = _add_outlet_profiles(data, run, me, steady, dr_fraction * r_f, blocks)
    n_ann_f = _add_fine_fraction(data, run, R, r_f, steady)
    data["fine_number_fraction"] = ((), float(me["fine_number_fraction"]), _attrs("1", "fine number fraction of the bulk"))
    ds = xr.Dataset(data, coords={"species": list(SPECIES), "annulus": np.arange(n_ann),
                                  "annulus_f": np.arange(n_ann_f)})
    ds.coords["annulus"].attrs.update(_attrs("1", "annulus index from the axis (width dr_fraction x r_f)"))
    ds.coords["annulus_f"].attrs.update(_attrs("1", "annulus index from the axis (width r_f)"))
    ds = ds.expand_dims(chi_f=[chi_f], R=[R], seed=[seed])
    ds.coords["chi_f"].attrs.update(_attrs("1", "fine mass fraction"))
    ds.coords["R"].attrs.update(_attrs("m", "orifice radius"))
    ds.coords["seed"].attrs.update(_attrs("1", "random seed of the run"))
    ds.attrs["run"] = json.dumps({"path": str(path), **{k: me[k] for k in ("case", *CASE_ATTRS)},
                                  "chi_f": chi_f, "R": R, "seed": seed, "status": a["status"], "silodem_version": a["silodem_version"],
                                  "results_version": int(a["results_version"]), "git_revision": a["git_revision"],
                                  "spec_yaml": a["spec_yaml"]})
    return ds


def _run_scalars(run, me: dict, steady: bool, blocks: int) -> dict:
    """The run's scalar variables (summarize_run): W, v_S, phi_B with errors (NaN without a
    steady flow), r_e, R', rho, R_S, grain counts, steady crossings, clogged."""
    a = run.attrs
    R, t0, t1 = float(me["orifice_radius_m"]), a["steady_start_s"], a["steady_end_s"]
    if steady:
        t = run.crossing_time.values
        sel = steady_selection(t, run.direction.values, t0, t1)
        w, w_err, _ = flow_rate(t[sel], run.mass.values[sel], t0, t1, blocks)
        values = {"W": (w, w_err), **_bulk(run, t0, t1, blocks)}
    else:
        values = {k: (np.nan, np.nan) for k in SCALARS}
    data = {}
    for name, (units, long_name) in SCALARS.items():
        data[name] = ((), values[name][0], _attrs(units, long_name))
        data[name + "_err"] = ((), values[name][1], _attrs(units, "standard error of " + name))
    data["r_e"] = ((), float(me["r_e_m"]), _attrs("m", "effective radius chi_f r_f + (1 - chi_f) r_c (Eq. 4)"))
    data["R_prime"] = ((), R / float(me["r_e_m"]), _attrs("1", "reduced orifice radius R / r_e"))
    data["rho"] = ((), float(me["density_kg_m3"]), _attrs("kg m-3", "grain density"))
    data["silo_radius"] = ((), float(me["silo_radius_m"]), _attrs("m", "silo radius R_S"))
    for key in ("n_particles", "n_fine", "n_coarse"):
        data[key] = ((), int(a[key]), _attrs("1", key.replace("_", " ")))
    data["steady_crossings"] = ((), a["steady_crossings"], _attrs("1", "downward crossings in the steady window"))
    data["clogged"] = ((), a["clogged"], _attrs("1", "1 if the run ended clogged"))
    return data


def _add_outlet_profiles(data: dict, run, me: dict, steady: bool, dr: float, blocks: int) -> int:
    """Add the outlet profiles per species (annuli of width ``dr`` [m]) to ``data``; returns
    the number of annuli."""
    a, R, rho = run.attrs, float(me["orifice_radius_m"]), float(me["density_kg_m3"])
    n_ann = int(np.ceil(R / dr - 1e-9))
    prof = {k: np.full((len(SPECIES), n_ann), np.nan) for k in PROFILE_VARS}
    errs = {k: np.full((len(SPECIES), n_ann), np.nan) for k in PROFILE_VARS}
    counts = np.zeros((len(SPECIES), n_ann), dtype=np.int64)
    centres = (np.arange(n_ann) + 0.5) * dr
    if steady:
        for s, name in enumerate(SPECIES):
            p = radial_profiles(run.x.values, run.y.values, run.vz.values, run.mass.values, run.radius.values,
                                rho, R, (a["steady_start_s"], a["steady_end_s"]), dr, run.species.values,
                                t=run.crossing_time.values, direction=run.direction.values,
                                only_species=None if name == "all" else SPECIES.index(name) - 1, blocks=blocks)
            for k in PROFILE_VARS:
                prof[k][s], errs[k][s] = p[k], p[k + "_err"]
            counts[s] = p["n"]
            centres = p["r_center"]
    for k, (units, long_name) in PROFILE_VARS.items():
        data[k] = (("species", "annulus"), prof[k], _attrs(units, long_name))
        data[k + "_err"] = (("species", "annulus"), errs[k], _attrs(units, "standard error of " + k))
    data["n_crossings"] = (("species", "annulus"), counts, _attrs("1", "steady downward crossings per annulus"))
    data["r_center"] = (("annulus",), centres, _attrs("m", "radius of the annulus centre (partial outer annulus: mid radius)"))
    return n_ann


def _add_fine_fraction(data: dict, run, R: float, r_f: float, steady: bool) -> int:
    """Add the fine fraction per annulus of width r_f [m] to ``data``; returns the number of
    annuli."""
    ff_centres = (np.arange(int(np.ceil(R / r_f - 1e-9))) + 0.5) * r_f
    ff, ff_err = np.full(ff_centres.size, np.nan), np.full(ff_centres.size, np.nan)
    ff_n = np.zeros(ff_centres.size, dtype=np.int64)
    if steady:
        a = run.attrs
        sel = steady_selection(run.crossing_time.values, run.direction.values, a["steady_start_s"], a["steady_end_s"])
        f = fine_fraction_profile(run.x.values[sel], run.y.values[sel], run.species.values[sel], R, r_f)
        ff, ff_err, ff_centres, ff_n = f["fine_fraction"], f["fine_fraction_err"], f["r_center"], f["n"]
    data["n_crossings_f"] = (("annulus_f",), ff_n, _attrs("1", "steady downward crossings per annulus of width r_f"))
    data["fine_fraction"] = (("annulus_f",), ff, _attrs("1", "fine crossings / all crossings per annulus of width r_f"))
    data["fine_fraction_err"] = (("annulus_f",), ff_err, _attrs("1", "binomial standard error of fine_fraction"))
    data["r_center_f"] = (("annulus_f",), ff_centres, _attrs("m", "annulus centre for fine_fraction"))
    return ff_centres.size


def case_dataset(paths, case: str, dr_fraction: float = 1.0, blocks: int = 10) -> xr.Dataset:
    """All runs of one case merged on (chi_f, R, seed); profiles padded with NaN to the
    largest number of annuli.  attrs['runs'] holds the provenance of every run (JSON)."""
    parts = [summarize_run(p, dr_fraction, blocks) for p in paths]
    if not parts:
        raise ValueError(f"case {case}: no run files given")
    runs = [json.loads(p.attrs.pop("run")) for p in parts]
    material = {k: {r[k] for r in runs} for k in CASE_ATTRS}
    mixed = {k: sorted(v) for k, v in material.items() if len(v) > 1}
    if mixed:
        raise ValueError(f"case {case}: runs of different materials in one dataset: {mixed}")
    ds = xr.merge(parts, join="outer", compat="no_conflicts", combine_attrs="drop")
    ds.attrs.update(title=f"silodem silo discharge, case {case}", case=case, runs=json.dumps(runs),
                    **{k: v.pop() for k, v in material.items()},
                    blocks=blocks, annulus_width_over_r_fine=dr_fraction,
                    Conventions="CF-1.10")
    return ds
