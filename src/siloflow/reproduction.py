"""Does the simulation reproduce the paper?  One row per claim of the paper (Figs. 2-8), the
default campaign's value and the paper's ten simulations' value beside the paper's, and a
verdict computed from the numbers (``reproduction_frame``; ``markdown_table`` writes the
README's copy).

Verdicts: a claim with a value agrees when the measured value lies within the paper's stated
tolerance plus two standard errors of it (the pull is reported); a qualitative claim agrees
when its test holds (each row says which).  Where a claim differs, the row's reason names the
measurement that explains it.  Eq. 7's phi_inf and alpha, and the ratio W(1) / W(0), are the
paper's fits to its *experiments* (its Fig. 2 inset: its own simulations differ from them by
the fill protocol), so their rows compare, they do not test the engine.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd

from . import fits, models
from .checks import fine_fraction_pulls, w_steps
from .constants import profile_fit, scaled_centre_velocities
from .datasets import grain_radii, inside_coarse_free_edge
from .estimators import weighted_mean
from .paper_points import comparison_frame

#: the fit windows r < w R over which the exponent 1/nu of phi(r) is refitted (besides the
#: default inside r = R - r_c): how far the exponent depends on the window
NU_WINDOWS = (0.6, 0.8, 0.9)

#: pulls up to this many standard errors count as agreement
MAX_PULL = 2.0

#: the largest pull of an annulus's fine fraction against the bulk's that counts as uniform
#: where the config's claims name none (config/config.yaml's ``fine_fraction_max_pull``)
FINE_PULL_LIMIT = 4.5

COLUMNS = ("claim", "figure", "paper", "tolerance", "campaign", "campaign_value", "campaign_error",
           "points", "points_value", "points_error", "verdict", "reason")


def _num(v, e=None, digits=3) -> str:
    if v is None or not np.isfinite(v):
        return "-"
    if e is None or not np.isfinite(e) or e <= 0:
        return f"{v:.{digits}g}"
    d = max(0, 1 - math.floor(math.log10(e)))
    return f"{v:.{d}f} +- {e:.{d}f}"


def _const(constants: dict, name: str):
    c = constants.get(name)
    if c is None or c.get("value") is None or not np.isfinite(c["value"]):
        return math.nan, math.nan
    err = c.get("error")
    return float(c["value"]), float(err) if err is not None and np.isfinite(err) else math.nan


def _pull(v, e, paper, tol=0.0):
    """(agrees, text) for value v +- e against paper +- tol."""
    if not np.isfinite(v):
        return None, "not measured"
    excess = max(abs(v - paper) - tol, 0.0)
    pull = excess / e if np.isfinite(e) and e > 0 else (math.inf if excess > 0 else 0.0)
    return bool(pull <= MAX_PULL), f"pull {math.copysign(pull, v - paper):+.1f}, ratio {v / paper:.3f}"


def _verdict(results) -> str:
    """'ten points: agrees (pull ...); campaign: differs (...)' from the (agrees, text) of the
    campaign and of the ten points (agrees None: not measured there); the ten points, at the
    paper's scale, first.  'not compared' where neither has a verdict."""
    parts = [f"{who}: {'agrees' if ok else 'differs'}" + (f" ({text})" if text else "")
             for who, (ok, text) in (("ten points", results[1]), ("campaign", results[0])) if ok is not None]
    return "; ".join(parts) if parts else "not compared"


def _differs(verdict: str) -> bool:
    return "differs" in verdict


def _ten_mean(points, column, mask=None):
    """Weighted mean and error of a points-table column over the ten points (or ``mask``)."""
    if points is None:
        return math.nan, math.nan
    t = points[points.group == points.point] if mask is None else points[mask]
    ok = np.isfinite(t[column]) & np.isfinite(t[column + "_err"]) & (t[column + "_err"] > 0)
    if not ok.any():
        return math.nan, math.nan
    m, e, _ = weighted_mean(t[column][ok], t[column + "_err"][ok])
    return float(m), float(e)


def _ten(points):
    return None if points is None else points[points.group == points.point]


def phi_exponent_windows(ds, windows=NU_WINDOWS) -> pd.DataFrame:
    """1/nu of phi(r) fitted per (chi_f, R, seed) of a case dataset inside r = R - r_c (window
    'edge', the constants' rule) and, instead of it, inside r < w R for every w of ``windows``
    (annuli wholly inside): columns chi_f, R, seed, window, inv_nu, inv_nu_err."""
    rows = []
    hw = 0.5 * ds.attrs["annulus_width_over_r_fine"] * float(ds.attrs["r_fine_m"])
    for chi in ds.chi_f.values:
        for R in ds.R.values:
            for seed in ds.seed.values:
                run = ds.sel(chi_f=chi, R=R, seed=seed)
                if not np.isfinite(float(run.W)):
                    continue
                r = run.r_center.values
                masks = {"edge": inside_coarse_free_edge(ds, r, float(chi), float(R))}
                masks.update({f"{w:g} R": r + hw <= w * float(R) for w in windows})
                for name, inside in masks.items():
                    _, pfit = profile_fit(run, inside)
                    if pfit is None:
                        continue
                    nu, nu_err = pfit.value("nu"), pfit.error("nu")
                    rows.append(dict(chi_f=float(chi), R=float(R), seed=int(seed), window=name,
                                     inv_nu=1.0 / nu, inv_nu_err=nu_err / nu**2))
    return pd.DataFrame(rows, columns=["chi_f", "R", "seed", "window", "inv_nu", "inv_nu_err"])


def _window_means(ds) -> str:
    """'r < 0.6 R: x, ...': the weighted mean over runs of 1/nu refitted in each window of
    ``phi_exponent_windows`` (the 'edge' window left out), '' without fits."""
    win = phi_exponent_windows(ds)
    if not len(win):
        return ""
    per = win.groupby("window").apply(lambda t: weighted_mean(t.inv_nu, t.inv_nu_err)[0], include_groups=False)
    return ", ".join(f"r < {w}: {per[w]:.2f}" for w in per.index if w != "edge")


def _spread(values):
    v = np.asarray([x for x in values if np.isfinite(x)], float)
    return float((v.max() - v.min()) / v.mean()) if v.size >= 2 else math.nan


def _collapse_eq7(table) -> tuple:
    ok = np.isfinite(table.omega_phi_c) & (table.omega_phi_c_err > 0)
    if ok.sum() < 3:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return fits.fit_collapse(table.R_prime[ok], table.omega_phi_c[ok], table.omega_phi_c_err[ok])
        except (ValueError, RuntimeError):
            return None


def reproduction_frame(constants: dict, per_run: pd.DataFrame, datasets: dict, effective=None,
                       points=None, point_datasets=None, seed_scatter=None,
                       max_fine_pull: float = FINE_PULL_LIMIT) -> pd.DataFrame:
    """One row per claim of the paper (COLUMNS).

    constants, per_run, datasets: the default campaign's fit outputs and case datasets;
    effective: its effective-size comparison (siloflow.effective_size.compare) or None;
    points, point_datasets: the ten points' table and their {group: dataset} (None: none);
    seed_scatter: {quantity: relative SD of one seed} measured over a seed reference, added in
    quadrature to a single seed's block error where a row says so (None: block errors only);
    max_fine_pull: the largest pull of an annulus's fine fraction against the bulk's that
    counts as uniform (the claim check's ``fine_fraction_max_pull``).
    """
    seed_scatter = seed_scatter or {}
    ten = _ten(points)
    rows = []

    def add(claim, figure, paper, tolerance, campaign, cv, ce, pts, pv, pe, verdict, reason=""):
        if _differs(verdict) and "ten points: agrees" in verdict and "campaign: differs" in verdict:
            reason = ("the ten points at the paper's scale agree: the default campaign's reduced silos and fills "
                      "(docs/results.md) move it")
        rows.append(dict(zip(COLUMNS, (claim, figure, paper, tolerance, campaign, cv, ce, pts, pv, pe, verdict,
                                       reason if _differs(verdict) else ""))))

    # Fig. 2: W rises with chi_f
    step = w_steps(per_run, seed_scatter.get("W", 0.0))
    pstep = w_steps(ten.assign(seed=1), seed_scatter.get("W", 0.0)) if ten is not None else None
    c_ok = None if step is None else step[0] > -MAX_PULL
    p_ok = None if pstep is None else pstep[0] > -MAX_PULL
    add("W rises with the fine fraction chi_f", "2", "qualitative",
        f"no step below -{MAX_PULL:g} sigma" + (" (errors with one seed's scatter)" if "W" in seed_scatter else ""),
        "-" if step is None else f"smallest step {step[0]:+.1f} sigma (case {step[1]}, R = {1e3 * step[2]:g} mm)",
        math.nan if step is None else step[0], math.nan,
        "-" if pstep is None else f"smallest step {pstep[0]:+.1f} sigma (case {pstep[1]})",
        math.nan if pstep is None else pstep[0], math.nan,
        _verdict([(c_ok, "" if step is None else f"{step[0]:+.1f} sigma"),
                  (p_ok, "" if pstep is None else f"{pstep[0]:+.1f} sigma")]),
        "a step of W against chi_f falls by more than its errors")

    # Fig. 2: W(1) / W(0) of case A: 1.2 in the experiments at R = 19.5 mm; Eq. 8 with the
    # paper's constants gives the ratio at any R, (1 - exp(-R / (r_f alpha))) / (1 - exp(-R / (r_c alpha)))
    radii = grain_radii(datasets["A"]) if "A" in datasets else None

    def eq8_ratio(R):
        return float(models.flow_rate_eq8(R / radii[0], 1.0, radii[0]) / models.flow_rate_eq8(R / radii[1], 1.0, radii[1]))

    v, e = _const(constants, "W_ratio_fine_over_coarse_A")
    e = math.hypot(e, v * seed_scatter.get("W_ratio_fine_over_coarse_A", 0.0))
    R_c = (constants.get("W_ratio_fine_over_coarse_A") or {}).get("R")
    pv, pe, R_p = math.nan, math.nan, None
    ratio = None if ten is None else comparison_frame(ten)
    ratio = None if ratio is None else ratio[(ratio.quantity == "W_ratio_fine_over_coarse") & (ratio.case == "A")]
    if ratio is not None and len(ratio):
        pv, pe, R_p = float(ratio.value.iloc[0]), float(ratio.error.iloc[0]), float(ratio.R.iloc[0])
        pe = math.hypot(pe, pv * seed_scatter.get("W_ratio_fine_over_coarse_A", 0.0))
    expect_c = eq8_ratio(R_c) if R_c and radii else math.nan
    expect_p = eq8_ratio(R_p) if R_p and radii else math.nan
    add("W(chi_f = 1) / W(chi_f = 0), case A", "2", "1.2 (experiments, R = 19.5 mm); Eq. 8 gives it at any R",
        "not stated: held to Eq. 8 at the same R",
        _num(v, e) + (f" (R = {1e3 * R_c:g} mm; Eq. 8: {expect_c:.3f})" if R_c else ""), v, e,
        _num(pv, pe) + f" (R = {1e3 * R_p:g} mm; Eq. 8: {expect_p:.3f})" if np.isfinite(pv) else "-", pv, pe,
        _verdict([_pull(v, e, expect_c) if np.isfinite(expect_c) else (None, ""),
                  _pull(pv, pe, expect_p) if np.isfinite(expect_p) else (None, "")]),
        "the fines' flow rate over the coarse grains' departs from Eq. 8's at the same orifice; errors include "
        "one seed's scatter")

    # Fig. 3: phi_B nearly constant in case A, over a larger range in case B
    def phib_range(case):
        vals = [(_const(constants, n)) for n, c in constants.items()
                if c.get("quantity") == "phi_B_probe" and c.get("case") == case]
        vals = [x for x in vals if np.isfinite(x[0])]
        if len(vals) < 2:
            return math.nan, math.nan, ""
        lo, hi = min(vals), max(vals)
        return hi[0] - lo[0], math.hypot(hi[1], lo[1]), f"{lo[0]:.3f}-{hi[0]:.3f}"

    def ten_phib_range(case):
        if ten is None:
            return math.nan, math.nan, ""
        t = ten[ten.case == case]
        if len(t) < 2:
            return math.nan, math.nan, ""
        lo, hi = t.loc[t.phi_B.idxmin()], t.loc[t.phi_B.idxmax()]
        return float(hi.phi_B - lo.phi_B), float(math.hypot(hi.phi_B_err, lo.phi_B_err)), \
            f"{lo.phi_B:.3f}-{hi.phi_B:.3f}"

    out = []
    for get in (phib_range, ten_phib_range):
        (ra, ea, ta), (rb, eb, tb) = get("A"), get("B")
        d, de = rb - ra, math.hypot(ea, eb)
        ok = None if not np.isfinite(d) else bool(d > MAX_PULL * de)
        out.append((d, de, f"A {ta}, B {tb}" if np.isfinite(d) else "-", ok))
    add("phi_B changes little with chi_f in case A, over a larger range in case B", "3b", "qualitative",
        f"range of B - range of A > {MAX_PULL:g} sigma", out[0][2], out[0][0], out[0][1], out[1][2], out[1][0],
        out[1][1], _verdict([(out[0][3], f"ranges differ by {_num(out[0][0], out[0][1])}"),
                             (out[1][3], f"ranges differ by {_num(out[1][0], out[1][1])}")]),
        "case B's bulk packing varies no more with chi_f than case A's")

    # Fig. 4: Beverloo with d_e
    C, k = _const(constants, "beverloo_C"), _const(constants, "beverloo_k")
    add("Beverloo (Eq. 3) with d = d_e: C, k", "4", "fitted to the experiments (Fig. 4's legend; not in the text)",
        "-", f"C = {_num(*C)}, k = {_num(*k)}", C[0], C[1], "-", math.nan, math.nan, "not compared")

    # Fig. 5: V(r) exponent 1/2, V_c = sqrt(2 g R), collapse across chi_f within 1 %
    a = _const(constants, "velocity_exponent")
    pa = _ten_mean(points, "velocity_exponent")
    add("exponent a of V(r) = V_c (1 - (r/R)^2)^a", "5", "1/2", "not stated", _num(*a), *a, _num(*pa), *pa,
        _verdict([_pull(*a, 0.5), _pull(*pa, 0.5)]), "the profiles are steeper than 1/2 beyond the errors")
    g = _const(constants, "gamma")
    vc = (math.sqrt(g[0]), 0.5 * g[1] / math.sqrt(g[0])) if np.isfinite(g[0]) and g[0] > 0 else (math.nan, math.nan)
    pvc = _ten_mean(points, "vc_scaled")
    add("centre velocity V_c / sqrt(2 g R)", "5b", "1", "not stated", _num(*vc), *vc, _num(*pvc), *pvc,
        _verdict([_pull(*vc, 1.0), _pull(*pvc, 1.0)]),
        "V_c = sqrt(2 g gamma R) with gamma different from 1 beyond its errors")
    def rise_text(case):
        """How V_c / sqrt(2 g R) of the pure fines compares with the pure coarse grains'."""
        if ten is None:
            return "the scaled centre velocity varies with chi_f beyond 1 %"
        t = ten[ten.case == case]
        v0, v1 = t[t.chi_f == 0].vc_scaled, t[t.chi_f == 1].vc_scaled
        if not (len(v0) and len(v1)):
            return "the scaled centre velocity varies with chi_f beyond 1 %"
        return (f"V_c / sqrt(2 g R) of the pure fines is {100 * (v1.iloc[0] / v0.iloc[0] - 1):+.1f} % against the pure "
                f"coarse grains' in the ten points (case {case}): the centre velocity depends on the grain size")

    campaign_vc = {case: scaled_centre_velocities(per_run[per_run.case == case]) for case in ("A", "B")}
    for case in ("A", "B"):
        keep = (lambda chi: chi > 0) if case == "B" else (lambda chi: True)
        s = _spread([v for chi, v in campaign_vc[case].items() if keep(chi)])
        se = s * seed_scatter.get(f"velocity_spread_{case}", math.nan)
        ps = math.nan
        if ten is not None:
            t = ten[(ten.case == case) & ten.chi_f.map(keep)]
            ps = _spread(t.vc_scaled)
        ok_c = None if not np.isfinite(s) else bool(s <= 0.01 + MAX_PULL * (se if np.isfinite(se) else 0.0))
        ok_p = None if not np.isfinite(ps) else bool(ps <= 0.01)
        add(f"V_c / sqrt(2 g R) the same for every chi_f, case {case}" + (" (chi_f > 0)" if case == "B" else ""),
            "5b", "< 1 % spread", "1 %" + (f" + {MAX_PULL:g} seed SD" if np.isfinite(se) else ""),
            f"{100 * s:.1f} %" + (f" (seed SD {100 * se:.1f} %)" if np.isfinite(se) else "") if np.isfinite(s) else "-",
            s, se, f"{100 * ps:.1f} %" if np.isfinite(ps) else "-", ps, math.nan,
            _verdict([(ok_c, f"{100 * s:.1f} %"), (ok_p, f"{100 * ps:.1f} %")]),
            rise_text(case))

    # case B at chi_f = 0: V_c / sqrt(2 g R) 7 % above the mixtures'
    def excess(values):
        v0 = values.get(0.0, math.nan)
        rest = [v for chi, v in values.items() if chi > 0]
        return v0 / np.mean(rest) - 1 if rest and np.isfinite(v0) else math.nan

    ce = excess(campaign_vc["B"])
    pe_ = excess({} if ten is None else dict(zip(ten[ten.case == "B"].chi_f, ten[ten.case == "B"].vc_scaled)))
    tol = 0.01
    add("V_c / sqrt(2 g R) of case B's pure coarse grains above the other chi_f", "5b", "+7 %",
        "1 % (the spread of the others)", f"{100 * ce:+.1f} %" if np.isfinite(ce) else "-", ce, math.nan,
        f"{100 * pe_:+.1f} %" if np.isfinite(pe_) else "-", pe_, math.nan,
        _verdict([(None if not np.isfinite(ce) else bool(abs(ce - 0.07) <= tol), f"{100 * ce:+.1f} %"),
                  (None if not np.isfinite(pe_) else bool(abs(pe_ - 0.07) <= tol), f"{100 * pe_:+.1f} %")]),
        "the pure coarse grains' scaled centre velocity stands as far from the other chi_f's as the values "
        "in this row, not 7 % above them")

    def fines_text(mask):
        if points is None or mask is None or not mask.any():
            return "the fine fraction across the orifice departs from the bulk's"
        r = points[mask].fine_fraction_ratio
        return (f"the outlet carries {100 * (r.min() - 1):+.1f} to {100 * (r.max() - 1):+.1f} % fines against the bulk "
                f"in the {len(r)} mixtures of the ten points: a small excess, not resolved by the paper's 'nearly the same'")

    # Fig. 6a: no radial segregation (case A)
    pulls = fine_fraction_pulls({"A": datasets["A"]}) if "A" in datasets else {}
    cp = pulls.get(("A", "inside"), math.nan)
    mix = None if points is None else (points.group == "A") & (points.chi_f > 0) & (points.chi_f < 1)
    pf = _ten_mean(points, "fine_fraction_ratio", mix) if mix is not None else (math.nan, math.nan)
    add("no radial segregation: the outlet's fine fraction is the bulk's (case A)", "6a", "1 (uniform)",
        f"not stated; largest pull of an annulus <= {max_fine_pull:g} (the claim check's)",
        f"largest pull {cp:.1f} sigma over the annuli inside r = R - r_c" if np.isfinite(cp) else "-",
        cp, math.nan, _num(*pf) + " (outlet / bulk)" if np.isfinite(pf[0]) else "-", *pf,
        _verdict([(None if not np.isfinite(cp) else bool(cp <= max_fine_pull), f"largest pull {cp:.1f} of the annuli"),
                  _pull(*pf, 1.0)]),
        fines_text(mix))

    # Fig. 6b: phi(r) exponent 1/nu = 1/4 and its window dependence; phi_c against chi_f
    nu = _const(constants, "nu")
    inv = (1 / nu[0], nu[1] / nu[0] ** 2) if np.isfinite(nu[0]) and nu[0] > 0 else (math.nan, math.nan)
    pinv = _ten_mean(points, "phi_exponent", None if points is None else points.group == "A")
    prange = _window_means(point_datasets["A"]) if point_datasets and "A" in point_datasets else ""
    crange = _window_means(datasets["A"]) if "A" in datasets else ""
    add("exponent 1/nu of phi(r) = phi_c (1 - (r/R)^2)^(1/nu), fitted inside r = R - r_c", "6b", "1/4", "not stated",
        _num(*inv) + (f" (case A by window: {crange})" if crange else ""), *inv,
        _num(*pinv) + (f" (case A; by window: {prange})" if prange else ""), *pinv,
        _verdict([_pull(*inv, 0.25), _pull(*pinv, 0.25)]) + "; depends on the fit window",
        "1/nu moves with the fit window far more than its error: the profile is not a single power law")

    def phic_range(values):
        vals = [x for x in values if np.isfinite(x[0])]
        if len(vals) < 2:
            return math.nan, math.nan
        lo, hi = min(vals), max(vals)
        return hi[0] - lo[0], math.hypot(hi[1], lo[1])

    cr = phic_range([_const(constants, n) for n, c in constants.items()
                     if c.get("quantity") == "phi_c_nu4" and c.get("case") == "A"])
    pr = phic_range([] if ten is None else list(zip(ten[ten.case == "A"].phi_c, ten[ten.case == "A"].phi_c_err)))
    add("phi_c depends on chi_f (case A)", "6b", "qualitative", f"range > {MAX_PULL:g} sigma",
        f"range {_num(*cr)}", *cr, f"range {_num(*pr)}" if np.isfinite(pr[0]) else "-", *pr,
        _verdict([(None if not np.isfinite(cr[0]) else bool(cr[0] > MAX_PULL * cr[1]), f"{cr[0] / cr[1]:.1f} sigma"),
                  (None if not np.isfinite(pr[0]) else bool(pr[0] > MAX_PULL * pr[1]), f"{pr[0] / pr[1]:.1f} sigma")]),
        "phi_c varies across chi_f within its errors only")

    # Fig. 7: saturation of Omega phi_c, phi_inf = 0.638, alpha = 8.524 (fitted to the experiments)
    coll = _collapse_eq7(ten) if ten is not None else None
    for name, paper in (("phi_inf", models.PUBLISHED["phi_inf"]), ("alpha", models.PUBLISHED["alpha"])):
        c = _const(constants, name)
        p = (coll.value(name), coll.error(name)) if coll is not None else (math.nan, math.nan)
        add(f"Eq. 7 saturation of Omega phi_c against R': {name}", "7b", f"{paper:g} (fitted to the experiments)",
            "not stated", _num(*c), *c, _num(*p), *p, _verdict([_pull(*c, paper), _pull(*p, paper)]),
            "Eq. 7's constants are fitted to the experiments, which the paper's own simulations lie below (its "
            "Fig. 2 inset); of the engine's and protocol's choices only the grain friction moves W by more than "
            "its errors (the sensitivity study, docs/results.md)")

    # Fig. 8: W against Eq. 8 with the paper's constants; the collapse with the fitted ones
    dev = per_run.eq8_published_deviation if "eq8_published_deviation" in per_run else pd.Series(dtype=float)
    dev = dev[np.isfinite(dev)]
    cv = (float(1 + dev.mean()), float(dev.std(ddof=1) / math.sqrt(len(dev)))) if len(dev) > 1 else (math.nan, math.nan)
    pw = _ten_mean(points, "W_over_eq8")
    spread_c = f" (runs {1 + dev.min():.2f}-{1 + dev.max():.2f})" if len(dev) else ""
    spread_p = "" if ten is None else f" (points {ten.W_over_eq8.min():.2f}-{ten.W_over_eq8.max():.2f})"
    add("W on Eq. 8 with the paper's phi_inf, alpha and r_e", "8", "1", "not stated", _num(*cv) + spread_c, *cv,
        _num(*pw) + spread_p, *pw, _verdict([_pull(*cv, 1.0), _pull(*pw, 1.0)]),
        "as for phi_inf: Eq. 8's constants are the experiments' (the paper's Fig. 2 inset puts its own "
        "simulations below them); the sensitivity study, docs/results.md, measures what moves the level")
    rms = _const(constants, "eq8_rms_deviation")[0]
    scatter = seed_scatter.get("W", math.nan)
    add("all mixtures collapse on one Eq. 8 curve with d_e (fitted phi_inf, alpha)", "8", "qualitative",
        f"rms deviation <= {MAX_PULL:g} x one run's seed scatter" if np.isfinite(scatter) else "-",
        f"rms {100 * rms:.1f} %" + (f" (one run's seed scatter {100 * scatter:.1f} %)" if np.isfinite(scatter) else ""),
        rms, math.nan, "-", math.nan, math.nan,
        _verdict([(None if not (np.isfinite(rms) and np.isfinite(scatter)) else bool(rms <= MAX_PULL * scatter),
                   f"rms / seed scatter {rms / scatter:.1f}" if np.isfinite(scatter) else ""), (None, "")]),
        "the runs deviate from the fitted master curve by more than a change of seed moves one run (Fig. 8)")

    # the effective size: is the mass-weighted mean the best?
    if effective is not None and len(effective):
        parts, oks, better = [], [], []
        for model, label in (("eq8", "Eq. 8"), ("beverloo", "Beverloo")):
            t = effective[(effective.model == model) & (effective.definition != "d43")]
            best = t.loc[t.rms_minus_d43.idxmin()]
            parts.append(f"{label}: best other {best.definition} {100 * best.rms_minus_d43:+.1f} +- "
                         f"{100 * best.rms_minus_d43_err:.1f} % rms")
            oks.append(bool(best.rms_minus_d43 > -MAX_PULL * best.rms_minus_d43_err))
            if not oks[-1]:
                better.append(f"{best.definition} in {label}'s form ({100 * best.rms_minus_d43:+.1f} +- "
                              f"{100 * best.rms_minus_d43_err:.1f} % rms against d_e)")
        add("the mass-weighted mean radius r_e is the best effective size", "4, 8", "qualitative",
            f"no other mean collapses the runs better by > {MAX_PULL:g} sigma", "; ".join(parts), math.nan, math.nan,
            "-", math.nan, math.nan, _verdict([(all(oks), "d_e unbeaten" if all(oks) else "another mean is better"),
                                               (None, "")]),
            "another mean size collapses the runs better than d_e: " + "; ".join(better)
            + " (d_32: the volume-weighted harmonic mean, Sauter's; effective_size.csv)")
    return pd.DataFrame(rows, columns=list(COLUMNS))


#: the table's text columns (the others are numbers)
TEXT_COLUMNS = ("claim", "figure", "paper", "tolerance", "campaign", "points", "verdict", "reason")


def read_frame(path) -> pd.DataFrame:
    """A reproduction.csv read back: provenance lines skipped, empty text cells as ''."""
    frame = pd.read_csv(path, comment="#", dtype={c: str for c in TEXT_COLUMNS}, keep_default_na=False,
                        na_values={c: ["", "nan", "NaN"] for c in COLUMNS if c not in TEXT_COLUMNS})
    return frame


def markdown_table(frame: pd.DataFrame) -> str:
    """The README's reproduction table: claim, figure, paper, ours (campaign), ours (ten
    points), verdict; the reasons as notes below it."""
    head = ["claim", "Fig.", "paper", "default campaign", "ten points", "verdict"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    notes = []
    for r in frame.itertuples():
        verdict = r.verdict
        if r.reason:
            notes.append(r.reason)
            verdict += f" [{len(notes)}]"
        lines.append("| " + " | ".join(str(x).replace("|", "/") for x in
                                       (r.claim, r.figure, r.paper, r.campaign, r.points, verdict)) + " |")
    text = "\n".join(lines) + "\n"
    if notes:
        text += "\n" + "".join(f"[{i}] {n}\n" for i, n in enumerate(notes, 1))
    return text


__all__ = ["NU_WINDOWS", "FINE_PULL_LIMIT", "COLUMNS", "TEXT_COLUMNS", "phi_exponent_windows", "reproduction_frame",
           "read_frame", "markdown_table"]
