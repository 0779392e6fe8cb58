"""The fit stage: every fitted constant of the paper from the case datasets, with errors.

``fit_all(datasets)`` takes {case: Dataset} (siloflow.datasets) and returns
(constants, per_run, profile_fits), in four stages: the per-run profile fits (``run_fits``),
the derived per-run columns (``derive_columns``), the global fits over every run
(``global_constants``) and the fits per case and chi_f (``case_constants``).

* constants: {name: {quantity, case, chi_f, R, value, error, n_runs, published, units,
  description}}: ``quantity`` is what was measured (e.g. 'phi_B_slope'), ``case`` and
  ``chi_f`` (None for global constants) and ``R`` [m] (None unless the constant is of one
  orifice) where it was measured; ``name`` = ``constant_name(quantity, case, chi_f)``.
  Figures select rows with ``select``; every number a figure prints is one of them.
* per_run: a pandas table, one row per (case, chi_f, R, seed) with W, Omega phi_c, the
  Eq. 8 prediction and its deviation, and the profile fits;
* profile_fits: {case: Dataset} of a, gamma, phi_c, nu, Omega (and errors) on (chi_f, R, seed),
  plus the per-species velocity fits.

Averages over seeds and runs follow one rule (siloflow.estimators.seed_mean).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import xarray as xr

from . import fits, models
from .datasets import counted_annuli, inside_coarse_free_edge
from .estimators import seed_mean, weighted_mean


def profile_fit(ds_run, inside_edge, species="all"):
    """(velocity fit, volume-fraction fit) of one run's profiles, or (None, None).

    Both are fitted over the annuli with enough crossings (datasets.counted_annuli); phi(r)
    only where ``inside_edge`` too (datasets.inside_coarse_free_edge): beyond, the
    centre-based volume fraction counts the smaller grains only and falls by geometry.
    """
    p = ds_run.sel(species=species)
    r, R = p.r_center.values, float(ds_run.R)
    ok = counted_annuli(p, "V").values & np.isfinite(p.V.values) & (p.V_err.values > 0) \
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


PROFILE_NAMES = ("a", "gamma", "phi_c", "nu", "Omega", "a_fine", "gamma_fine", "a_coarse", "gamma_coarse")
#: nu of the fixed-exponent fits of phi(r) drawn in Fig. 6b (the paper's)
FIG6_NU = 4.0


def constant_name(quantity: str, case=None, chi_f=None) -> str:
    """Key of a constant: quantity, then _case, then _chi{chi_f:g} where given."""
    return quantity + (f"_{case}" if case is not None else "") + (f"_chi{float(chi_f):g}" if chi_f is not None else "")


def select(constants: dict, quantity: str, case=None, chi_f=None):
    """The constant (dict) of ``quantity`` at ``case`` and ``chi_f`` (None: a global one), or
    None.  chi_f matches within 1e-9."""
    for c in (constants or {}).values():
        if c.get("quantity") != quantity or c.get("case") != case:
            continue
        if (chi_f is None) != (c.get("chi_f") is None):
            continue
        if chi_f is None or abs(float(c["chi_f"]) - float(chi_f)) < 1e-9:
            return c
    return None


class Constants(dict):
    """{name: constant} with ``put``, which builds the structured row (module doc)."""

    def put(self, quantity, value, error, n_runs, units, description, published=None, case=None, chi_f=None, R=None):
        name = constant_name(quantity, case, chi_f)
        self[name] = dict(quantity=quantity, case=case, chi_f=None if chi_f is None else float(chi_f),
                          R=None if R is None else float(R), value=float(value), error=float(error),
                          n_runs=int(n_runs), units=units, published=published, description=description)


def run_fits(datasets: dict):
    """Stage 1: per-run rows (W, bulk probes, profile fits) and the profile_fits Datasets."""
    rows, profile_fits = [], {}
    for case, ds in datasets.items():
        shape = (ds.sizes["chi_f"], ds.sizes["R"], ds.sizes["seed"])
        out = {n: np.full(shape, np.nan) for n in PROFILE_NAMES}
        err = {n: np.full(shape, np.nan) for n in PROFILE_NAMES}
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
        data = {}
        for n in PROFILE_NAMES:
            data[n] = (dims, out[n], {"units": "1", "long_name": f"fitted {n}"})
            data[n + "_err"] = (dims, err[n], {"units": "1", "long_name": f"standard error of {n}"})
        profile_fits[case] = xr.Dataset(data, coords={c: ds[c] for c in dims})
    per_run = pd.DataFrame(rows)
    if per_run.empty:
        raise ValueError("no run reached a steady flow: nothing to fit")
    return per_run, profile_fits


def derive_columns(per_run: pd.DataFrame, g: float = models.G) -> pd.DataFrame:
    """Stage 2: Omega phi_c, Eq. 8 with the paper's constants and the bulk mass balance."""
    per_run = per_run.copy()
    per_run["omega_phi_c"] = models.omega_phi_c(per_run.W, per_run.rho, per_run.R, g)
    per_run["omega_phi_c_err"] = per_run.omega_phi_c * per_run.W_err / per_run.W
    per_run["W_eq8_published"] = models.flow_rate_eq8(per_run.R_prime, per_run.rho, per_run.r_e, g=g)
    per_run["eq8_published_deviation"] = per_run.W / per_run.W_eq8_published - 1
    # mass conservation through the bulk slab: W = rho phi_B pi R_S^2 v_S
    per_run["W_bulk"] = per_run.rho * per_run.phi_B * math.pi * per_run.silo_radius**2 * per_run.v_S
    per_run["bulk_check"] = per_run.W_bulk / per_run.W - 1
    return per_run


def correlation(fit, a: str, b: str) -> float:
    """Correlation coefficient of the fitted parameters a and b (from the fit covariance)."""
    i, j = fit.names.index(a), fit.names.index(b)
    cov = fit.covariance
    return float(cov[i, j] / math.sqrt(cov[i, i] * cov[j, j]))


def global_constants(per_run: pd.DataFrame, constants: Constants, g: float = models.G) -> pd.DataFrame:
    """Stage 3: Eq. 7 collapse, Eq. 8 deviations, Beverloo, bulk balance, weighted means of the
    profile fits over every run; returns per_run with the fitted Eq. 8 columns added."""
    put = constants.put
    good = per_run[np.isfinite(per_run.W) & (per_run.W_err > 0)]
    coll = fits.fit_collapse(good.R_prime, good.omega_phi_c, good.omega_phi_c_err)
    put("phi_inf", coll.value("phi_inf"), coll.error("phi_inf"), len(good), "1",
        "Eq. 7 collapse: asymptotic Omega phi_c", models.PUBLISHED["phi_inf"])
    put("alpha", coll.value("alpha"), coll.error("alpha"), len(good), "1",
        "Eq. 7 collapse: scale of R' = R/r_e", models.PUBLISHED["alpha"])
    put("phi_inf_alpha_correlation", correlation(coll, "phi_inf", "alpha"), math.nan, len(good), "1",
        "correlation of the fitted phi_inf and alpha (Eq. 7), for error propagation")
    per_run = per_run.copy()
    per_run["W_eq8_fitted"] = models.flow_rate_eq8(per_run.R_prime, per_run.rho, per_run.r_e,
                                                   coll.value("phi_inf"), coll.value("alpha"), g)
    per_run["eq8_deviation"] = per_run.W / per_run.W_eq8_fitted - 1
    put("eq8_rms_deviation", np.sqrt(np.mean(per_run.eq8_deviation**2)), math.nan, len(per_run), "1",
        "rms relative deviation of the runs from Eq. 8 with the fitted phi_inf, alpha")
    put("eq8_max_deviation", np.max(np.abs(per_run.eq8_deviation)), math.nan, len(per_run), "1",
        "largest relative deviation of a run from Eq. 8 with the fitted phi_inf, alpha")
    put("R_prime_min", good.R_prime.min(), math.nan, len(good), "1", "smallest R' = R/r_e of the fitted runs")
    put("R_prime_max", good.R_prime.max(), math.nan, len(good), "1", "largest R' = R/r_e of the fitted runs")
    bulk = good[np.isfinite(good.phi_B)]
    put("bulk_check_rms", np.sqrt(np.mean(bulk.bulk_check**2)), math.nan, len(bulk), "1",
        "rms of rho phi_B pi R_S^2 v_S / W - 1 over the runs (mass conservation through the bulk slab)")
    bev = fits.fit_beverloo(2 * bulk.R, bulk.W, bulk.rho * bulk.phi_B, 2 * bulk.r_e, bulk.W_err)
    put("beverloo_C", bev.value("C"), bev.error("C"), len(bulk), "1", "Beverloo Eq. 3 with d = d_e (Fig. 4)")
    put("beverloo_k", bev.value("k"), bev.error("k"), len(bulk), "1", "Beverloo Eq. 3 with d = d_e (Fig. 4)")
    put("beverloo_C_k_correlation", correlation(bev, "C", "k"), math.nan, len(bulk), "1",
        "correlation of the fitted Beverloo C and k, for error propagation")
    m, e, n = weighted_mean(bulk.phi_B, bulk.phi_B_err)
    put("phi_B_mean", m, e, n, "1", "bulk volume fraction of the Beverloo runs (rho_B / rho of Fig. 8's Beverloo line)")
    for name, col, pub, desc in (("velocity_exponent", "a", models.PUBLISHED["velocity_exponent"],
                                  "exponent a of V(r) = sqrt(2 g gamma R)(1 - (r/R)^2)^a"),
                                 ("nu", "nu", models.PUBLISHED["nu"], "nu of phi(r) = phi_c (1 - (r/R)^2)^(1/nu)"),
                                 ("gamma", "gamma", models.PUBLISHED["gamma"], "gamma of V_c = sqrt(2 g gamma R)"),
                                 ("Omega", "Omega", None, "Omega = sqrt(2 gamma)/((2 + nu)/(2 nu) + 1)")):
        if col in per_run:
            m, e, n = weighted_mean(per_run[col], per_run[col + "_err"])
            put(name, m, e, n, "1", desc + " (weighted mean over runs)", pub)
    return per_run


def scaled_centre_velocities(per_run: pd.DataFrame) -> dict:
    """{chi_f: V_c / sqrt(2 g R) = sqrt(gamma)} at the largest R of ``per_run`` (one case's
    runs), gamma the weighted mean over seeds; empty without profile fits."""
    if "gamma" not in per_run or not len(per_run):
        return {}
    big = per_run[per_run.R == per_run.R.max()].dropna(subset=["gamma"])
    return {float(chi): math.sqrt(weighted_mean(t.gamma, t.gamma_err)[0]) for chi, t in big.groupby("chi_f")}


def largest_R(ds, chi):
    """Largest orifice radius [m] with a steady run at chi_f = chi, or None."""
    w = ds.W.sel(chi_f=chi).transpose("R", ...)
    finite = np.isfinite(w.values).reshape(w.sizes["R"], -1).any(axis=-1)
    R = ds.R.values[finite]
    return float(R.max()) if R.size else None


def seed_mean_profile(ds, name, chi, R, species="all"):
    """(r_center [m], seed mean, error) of an outlet profile at (chi, R, species) by the rule
    of estimators.seed_mean over the seeds whose annulus has enough crossings
    (datasets.counted_annuli); only annuli with a mean and r < R."""
    counted = counted_annuli(ds, name)
    da = ds[name].where(counted).sel(chi_f=chi, R=R)
    err = ds[name + "_err"].where(counted).sel(chi_f=chi, R=R)
    if "species" in da.dims:
        da = da.sel(species=species)
    if "species" in err.dims:
        err = err.sel(species=species)
    rname = "r_center_f" if "annulus_f" in da.dims else "r_center"
    rr = ds[rname].sel(chi_f=chi, R=R) if "chi_f" in ds[rname].dims else ds[rname]
    dims = [d for d in da.dims if d != "seed"] + ["seed"]
    m, e, _ = seed_mean(da.transpose(*dims).values, err.transpose(*dims).values)
    r = rr.transpose(*[d for d in dims if d in rr.dims]).values
    r = np.fmax.reduce(r, axis=-1) if r.ndim == 2 else r       # the same centres in every seed (NaN: padding)
    ok = np.isfinite(r) & np.isfinite(m) & (r < R)
    return r[ok], m[ok], e[ok]


def _phi_c_fixed_nu(ds, chi, R, nu=FIG6_NU):
    """(phi_c, error) of phi_c (1 - (r/R)^2)^(1/nu) fitted to the seed-mean phi(r) at (chi, R)
    inside the coarse-free edge, or None."""
    r, phi, err = seed_mean_profile(ds, "phi", chi, R)
    ok = inside_coarse_free_edge(ds, r, float(chi), R) & (phi > 0) & np.isfinite(err) & (err > 0) & (err < 0.5 * phi)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            f = fits.fit_volume_fraction_profile(r[ok], phi[ok], err[ok], R=R, nu=nu)
        return f.value("phi_c"), f.error("phi_c")
    except (ValueError, RuntimeError):
        return None


def case_constants(per_run: pd.DataFrame, datasets: dict, profile_fits: dict, constants: Constants) -> None:
    """Stage 4: per case and chi_f: bulk phi_B (probe mean, Fig. 3a slope), the Fig. 7a
    saturation, phi_c at nu = 4 (Fig. 6b) and the per-species velocity fits (Fig. 5a) at the
    largest R, W(chi_f = 1) / W(chi_f = 0) and the velocity spread across chi_f."""
    put = constants.put
    for case in datasets:
        sub = per_run[per_run.case == case]
        ds, pf = datasets[case], profile_fits[case]
        for chi in sorted(sub.chi_f.unique()):
            s = sub[sub.chi_f == chi]
            where = f"case {case}, chi_f = {chi:g}"
            m, e, n = weighted_mean(s.phi_B, s.phi_B_err)
            put("phi_B_probe", m, e, n, "1", f"bulk volume fraction from the slab probe, {where}", case=case, chi_f=chi)
            sb = s[np.isfinite(s.v_S) & (s.v_S > 0)]
            if len(sb) >= 2:
                fb = fits.fit_bulk_volume_fraction(sb.v_S, sb.W, sb.W_err, float(sb.rho.iloc[0]),
                                                   float(sb.silo_radius.iloc[0]))
                put("phi_B_slope", fb.value("phi_B"), fb.error("phi_B"), len(sb), "1",
                    f"bulk volume fraction from the slope of W against v_S (Fig. 3a), {where}", case=case, chi_f=chi)
            if len(s) >= 3:
                try:
                    sat = fits.fit_saturation(s.R, s.omega_phi_c, s.omega_phi_c_err)
                    put("saturation_phi_inf", sat.value("phi_inf"), sat.error("phi_inf"), len(s), "1",
                        f"per-chi_f saturation of Omega phi_c against R (Fig. 7a), {where}", case=case, chi_f=chi)
                    put("saturation_alpha", sat.value("alpha"), sat.error("alpha"), len(s), "m",
                        f"per-chi_f saturation length (Fig. 7a), {where}", case=case, chi_f=chi)
                except (ValueError, RuntimeError):
                    pass
            R = largest_R(ds, chi)
            if R is None:
                continue
            pc = _phi_c_fixed_nu(ds, chi, R)
            n_seeds = int(np.isfinite(ds.W.sel(chi_f=chi, R=R).values).sum())
            if pc is not None:
                put("phi_c_nu4", pc[0], pc[1], n_seeds, "1",
                    f"phi_c of phi_c (1 - (r/R)^2)^(1/4) fitted to the seed-mean phi(r) inside r = R - r_c "
                    f"(Fig. 6b), {where}, R = {R:g} m", case=case, chi_f=chi, R=R)
            for sp in ("fine", "coarse"):
                for par in ("gamma", "a"):
                    v = pf[f"{par}_{sp}"].sel(chi_f=chi, R=R).values
                    e = pf[f"{par}_{sp}_err"].sel(chi_f=chi, R=R).values
                    m, me, n = weighted_mean(v, e)
                    if n:
                        put(f"{par}_{sp}", m, me, n, "1",
                            f"{par} of the {sp} grains' V(r) = sqrt(2 g gamma R)(1 - (r/R)^2)^a (Fig. 5a), "
                            f"{where}, R = {R:g} m", case=case, chi_f=chi, R=R)
        rmax = sub.R.max()
        big = sub[sub.R == rmax]
        c0, c1 = big[big.chi_f == 0], big[big.chi_f == 1]
        if len(c0) and len(c1):
            (w0, e0, _), (w1, e1, _) = weighted_mean(c0.W, c0.W_err), weighted_mean(c1.W, c1.W_err)
            ratio = w1 / w0
            put("W_ratio_fine_over_coarse", ratio, ratio * math.hypot(e1 / w1, e0 / w0), len(c0) + len(c1), "1",
                f"W(chi_f = 1) / W(chi_f = 0) at the largest R = {rmax:g} m, case {case} (paper: experiment)",
                models.PUBLISHED["W_ratio_fine_over_coarse"], case=case, R=rmax)
        g_big = big.dropna(subset=["gamma"]) if "gamma" in big else big.iloc[0:0]
        if len(g_big) >= 2:
            scaled = np.array([v for v in scaled_centre_velocities(sub).values() if np.isfinite(v)])
            if scaled.size >= 2:
                put("velocity_spread", (scaled.max() - scaled.min()) / scaled.mean(), math.nan, len(g_big), "1",
                    f"relative spread of the scaled centre velocity sqrt(gamma) across chi_f at R = {rmax:g} m, "
                    f"case {case} (paper: < 1 %, 7 % for case B chi_f = 0)", case=case, R=rmax)


def fit_all(datasets: dict, g: float = models.G):
    """(constants, per_run, profile_fits) of the case datasets: the four stages (module doc)."""
    per_run, profile_fits = run_fits(datasets)
    per_run = derive_columns(per_run, g)
    constants = Constants()
    per_run = global_constants(per_run, constants, g)
    case_constants(per_run, datasets, profile_fits, constants)
    return dict(constants), per_run, profile_fits
