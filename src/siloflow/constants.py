"""The fit stage: every fitted constant of the paper from the case datasets, with errors.

``fit_all(datasets)`` takes {case: Dataset} (siloflow.datasets) and returns
(constants, per_run, profile_fits):
* constants: {name: {value, error, n_runs, published, units, description}};
* per_run: a pandas table, one row per (case, chi_f, R, seed) with W, Omega phi_c, the
  Eq. 8 prediction and its deviation, and the profile fits;
* profile_fits: {case: Dataset} of a, gamma, phi_c, nu, Omega (and errors) on (chi_f, R, seed),
  plus the per-species velocity fits, for the figures.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import xarray as xr

from . import fits, models
from .datasets import inside_coarse_free_edge

MIN_ANNULUS_CROSSINGS = 20


def profile_fit(ds_run, inside_edge, species="all"):
    """(velocity fit, volume-fraction fit) of one run's profiles, or (None, None).

    phi(r) is fitted over the annuli where ``inside_edge`` (datasets.inside_coarse_free_edge):
    beyond, the centre-based volume fraction counts the smaller grains only and falls by
    geometry.
    """
    p = ds_run.sel(species=species)
    r, R = p.r_center.values, float(ds_run.R)
    ok = (p.n_crossings.values >= MIN_ANNULUS_CROSSINGS) & np.isfinite(p.V.values) & (p.V_err.values > 0) \
        & (p.phi_err.values > 0) & (p.phi_err.values < 0.5 * p.phi.values) & (r < R)
    inside = ok & inside_edge
    if ok.sum() < 3 or inside.sum() < 3:
        return None, None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            vfit = fits.fit_velocity_profile(r[ok], p.V.values[ok], p.V_err.values[ok], R=R)
            pfit = fits.fit_volume_fraction_profile(r[inside], p.phi.values[inside], p.phi_err.values[inside], R=R)
        except (ValueError, RuntimeError):
            return None, None
    return vfit, pfit


def weighted_mean(values, errors):
    """(mean, error, n) of the finite values with errors > 0, weighted by 1/error^2; the error
    is the larger of the formal one and the scatter std/sqrt(n) (the averaging rule over seeds
    and runs of every constant)."""
    v, e = np.asarray(values, float), np.asarray(errors, float)
    ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    if not ok.any():
        return math.nan, math.nan, 0
    w = 1.0 / e[ok] ** 2
    mean = float(np.sum(w * v[ok]) / w.sum())
    # error: the larger of the formal error and the scatter (runs differ more than their errors)
    formal = float(1.0 / math.sqrt(w.sum()))
    scatter = float(np.std(v[ok], ddof=1) / math.sqrt(ok.sum())) if ok.sum() > 1 else formal
    return mean, max(formal, scatter), int(ok.sum())


def fit_all(datasets: dict, g: float = models.G):
    rows, profile_fits = [], {}
    for case, ds in datasets.items():
        names = ("a", "gamma", "phi_c", "nu", "Omega", "a_fine", "gamma_fine", "a_coarse", "gamma_coarse")
        shape = (ds.sizes["chi_f"], ds.sizes["R"], ds.sizes["seed"])
        out = {n: np.full(shape, np.nan) for n in names}
        err = {n: np.full(shape, np.nan) for n in names}
        for i, chi in enumerate(ds.chi_f.values):
            for j, R in enumerate(ds.R.values):
                for k, seed in enumerate(ds.seed.values):
                    run = ds.sel(chi_f=chi, R=R, seed=seed)
                    if not np.isfinite(float(run.W)):
                        continue
                    inside = inside_coarse_free_edge(ds, run.r_center.values, float(chi), float(R))
                    vfit, pfit = profile_fit(run, inside)
                    row = dict(case=case, chi_f=float(chi), R=float(R), seed=int(seed),
                               W=float(run.W), W_err=float(run.W_err), r_e=float(run.r_e),
                               R_prime=float(run.R_prime), rho=float(run.rho), phi_B=float(run.phi_B),
                               phi_B_err=float(run.phi_B_err), v_S=float(run.v_S), v_S_err=float(run.v_S_err),
                               silo_radius=float(run.silo_radius))
                    if vfit is not None:
                        om, om_err = fits.omega_from_fit(vfit, pfit)
                        for n, fr, key in (("a", vfit, "a"), ("gamma", vfit, "gamma"), ("phi_c", pfit, "phi_c"),
                                           ("nu", pfit, "nu")):
                            out[n][i, j, k], err[n][i, j, k] = fr.value(key), fr.error(key)
                            row[n], row[n + "_err"] = fr.value(key), fr.error(key)
                        out["Omega"][i, j, k], err["Omega"][i, j, k] = om, om_err
                        row["Omega"], row["Omega_err"] = om, om_err
                    for sp in ("fine", "coarse"):
                        sv, _ = profile_fit(run, inside, sp)
                        if sv is not None:
                            for n in ("a", "gamma"):
                                out[f"{n}_{sp}"][i, j, k], err[f"{n}_{sp}"][i, j, k] = sv.value(n), sv.error(n)
                    rows.append(row)
        dims = ("chi_f", "R", "seed")
        units = {"a": "1", "gamma": "1", "phi_c": "1", "nu": "1", "Omega": "1"}
        data = {}
        for n in names:
            base = n.split("_")[0] if n not in ("phi_c",) else n
            data[n] = (dims, out[n], {"units": units.get(base, "1"), "long_name": f"fitted {n}"})
            data[n + "_err"] = (dims, err[n], {"units": units.get(base, "1"), "long_name": f"standard error of {n}"})
        profile_fits[case] = xr.Dataset(data, coords={c: ds[c] for c in dims})
    per_run = pd.DataFrame(rows)
    if per_run.empty:
        raise ValueError("no run reached a steady flow: nothing to fit")
    per_run["omega_phi_c"] = models.omega_phi_c(per_run.W, per_run.rho, per_run.R, g)
    per_run["omega_phi_c_err"] = per_run.omega_phi_c * per_run.W_err / per_run.W
    per_run["W_eq8_published"] = models.flow_rate_eq8(per_run.R_prime, per_run.rho, per_run.r_e, g=g)
    # mass conservation through the bulk slab: W = rho phi_B pi R_S^2 v_S
    per_run["W_bulk"] = per_run.rho * per_run.phi_B * math.pi * per_run.silo_radius**2 * per_run.v_S
    per_run["bulk_check"] = per_run.W_bulk / per_run.W - 1
    constants = {}

    def put(name, value, error, n_runs, units, description, published=None):
        constants[name] = dict(value=float(value), error=float(error), n_runs=int(n_runs), units=units,
                               published=published, description=description)

    good = per_run[np.isfinite(per_run.W) & (per_run.W_err > 0)]
    coll = fits.fit_collapse(good.R_prime, good.omega_phi_c, good.omega_phi_c_err)
    put("phi_inf", coll.value("phi_inf"), coll.error("phi_inf"), len(good), "1",
        "Eq. 7 collapse: asymptotic Omega phi_c", models.PUBLISHED["phi_inf"])
    put("alpha", coll.value("alpha"), coll.error("alpha"), len(good), "1",
        "Eq. 7 collapse: scale of R' = R/r_e", models.PUBLISHED["alpha"])
    per_run["W_eq8_fitted"] = models.flow_rate_eq8(per_run.R_prime, per_run.rho, per_run.r_e,
                                                   coll.value("phi_inf"), coll.value("alpha"), g)
    per_run["eq8_deviation"] = per_run.W / per_run.W_eq8_fitted - 1
    per_run["eq8_published_deviation"] = per_run.W / per_run.W_eq8_published - 1
    put("eq8_rms_deviation", np.sqrt(np.mean(per_run.eq8_deviation**2)), math.nan, len(per_run), "1",
        "rms relative deviation of the runs from Eq. 8 with the fitted phi_inf, alpha")
    put("eq8_max_deviation", np.max(np.abs(per_run.eq8_deviation)), math.nan, len(per_run), "1",
        "largest relative deviation of a run from Eq. 8 with the fitted phi_inf, alpha")
    bulk = good[np.isfinite(good.phi_B)]
    put("bulk_check_rms", np.sqrt(np.mean(bulk.bulk_check**2)), math.nan, len(bulk), "1",
        "rms of rho phi_B pi R_S^2 v_S / W - 1 over the runs (mass conservation through the bulk slab)")
    bev = fits.fit_beverloo(2 * bulk.R, bulk.W, bulk.rho * bulk.phi_B, 2 * bulk.r_e, bulk.W_err)
    put("beverloo_C", bev.value("C"), bev.error("C"), len(bulk), "1", "Beverloo Eq. 3 with d = d_e (Fig. 4)")
    put("beverloo_k", bev.value("k"), bev.error("k"), len(bulk), "1", "Beverloo Eq. 3 with d = d_e (Fig. 4)")
    for name, col, pub, desc in (("velocity_exponent", "a", models.PUBLISHED["velocity_exponent"],
                                  "exponent a of V(r) = sqrt(2 g gamma R)(1 - (r/R)^2)^a"),
                                 ("nu", "nu", models.PUBLISHED["nu"], "nu of phi(r) = phi_c (1 - (r/R)^2)^(1/nu)"),
                                 ("gamma", "gamma", None, "gamma of V_c = sqrt(2 g gamma R)"),
                                 ("Omega", "Omega", None, "Omega = sqrt(2 gamma)/((2 + nu)/(2 nu) + 1)")):
        if col in per_run:
            m, e, n = weighted_mean(per_run[col], per_run[col + "_err"])
            put(name, m, e, n, "1", desc + " (weighted mean over runs)", pub)
    for case in datasets:
        sub = per_run[per_run.case == case]
        for chi in sorted(sub.chi_f.unique()):
            s = sub[sub.chi_f == chi]
            tag = f"{case}_chi{chi:g}"
            m, e, n = weighted_mean(s.phi_B, s.phi_B_err)
            put(f"phi_B_probe_{tag}", m, e, n, "1", f"bulk volume fraction from the slab probe, case {case}, chi_f = {chi:g}")
            sb = s[np.isfinite(s.v_S) & (s.v_S > 0)]
            if len(sb) >= 2:
                fb = fits.fit_bulk_volume_fraction(sb.v_S, sb.W, sb.W_err, float(sb.rho.iloc[0]),
                                                   float(sb.silo_radius.iloc[0]))
                put(f"phi_B_slope_{tag}", fb.value("phi_B"), fb.error("phi_B"), len(sb), "1",
                    f"bulk volume fraction from the slope of W against v_S (Fig. 3a), case {case}, chi_f = {chi:g}")
            if len(s) >= 3:
                try:
                    sat = fits.fit_saturation(s.R, s.omega_phi_c, s.omega_phi_c_err)
                    put(f"saturation_phi_inf_{tag}", sat.value("phi_inf"), sat.error("phi_inf"), len(s), "1",
                        f"per-chi_f saturation of Omega phi_c against R (Fig. 7a), case {case}, chi_f = {chi:g}")
                    put(f"saturation_alpha_{tag}", sat.value("alpha"), sat.error("alpha"), len(s), "m",
                        f"per-chi_f saturation length (Fig. 7a), case {case}, chi_f = {chi:g}")
                except (ValueError, RuntimeError):
                    pass
        rmax = sub.R.max()
        big = sub[sub.R == rmax]
        w0, w1 = big[big.chi_f == 0].W, big[big.chi_f == 1].W
        if len(w0) and len(w1):
            e0, e1 = big[big.chi_f == 0].W_err, big[big.chi_f == 1].W_err
            ratio = w1.mean() / w0.mean()
            rerr = ratio * math.hypot(e1.mean() / w1.mean(), e0.mean() / w0.mean())
            put(f"W_ratio_fine_over_coarse_{case}", ratio, rerr, len(w0) + len(w1), "1",
                f"W(chi_f = 1) / W(chi_f = 0) at the largest R = {rmax:g} m, case {case} (paper, experiment: 1.2)")
        g_big = big.dropna(subset=["gamma"]) if "gamma" in big else big.iloc[0:0]
        if len(g_big) >= 2:
            scaled = np.sqrt(g_big.groupby("chi_f").gamma.mean())      # V_c / sqrt(2 g R)
            put(f"velocity_spread_{case}", (scaled.max() - scaled.min()) / scaled.mean(), math.nan, len(g_big), "1",
                f"relative spread of the scaled centre velocity sqrt(gamma) across chi_f at R = {rmax:g} m, "
                f"case {case} (paper: < 1 %, 7 % for case B chi_f = 0)")
    return constants, per_run, profile_fits
