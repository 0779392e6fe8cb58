"""Check fitted constants against stated bands and the paper's qualitative claims (CI)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .datasets import inside_coarse_free_edge


#: Separates a band check's line from its last column, the paper's value ('-' where the paper
#: gives none): a regression band says whether our results changed, the paper's value how
#: they compare with the paper, which is reported, not checked.
PAPER_SEP = " | paper: "


def _paper(c) -> str:
    return "-" if c is None or c.get("published") is None else f"{c['published']:g}"


def check_constants(constants: dict, per_run: pd.DataFrame, datasets: dict, bands: dict, claims: dict) -> list:
    """Lines 'PASS ...' / 'FAIL ...', one per check; a band check's line ends with the paper's
    value after PAPER_SEP.

    bands: {constant name: [low, high]}; a missing or non-finite constant fails.
    claims: w_increases_with_chi_f (bool): at every R of every case, W does not decrease from
    one chi_f to the next by more than 2 combined standard errors; max_velocity_spread: the
    largest constant of quantity velocity_spread (one per case); fine_fraction_max_pull: the largest |f - n_f| / sigma of
    the fine fraction of any annulus with >= 20 crossings against the bulk number fraction,
    over the annuli inside r = R - r_c of the cases in fine_fraction_cases (default: all): a
    coarse grain's centre cannot cross within r_c of the rim (it would overlap it), so that band
    holds fines only by geometry, not by segregation, and the interior is depleted in turn
    where the band is a large part of the orifice (case B); every case's largest pulls, inside
    and in the rim band, are reported.  A claim without data to check fails.
    """
    out = []
    for name, (low, high) in bands.items():
        c = constants.get(name)
        value = float(c["value"]) if c is not None and c["value"] is not None else float("nan")
        ok = np.isfinite(value) and low <= value <= high
        err = f" +- {c['error']:.3g}" if c is not None and c.get("error") == c.get("error") and c.get("error") is not None else ""
        out.append(f"{'PASS' if ok else 'FAIL'} {name} = {value:.4g}{err}, band [{low}, {high}]"
                   + ("" if c is not None else " (constant missing)") + PAPER_SEP + _paper(c))
    if claims.get("w_increases_with_chi_f"):
        worst = None
        for (case, R), g in per_run.groupby(["case", "R"]):
            g = g.groupby("chi_f").agg(W=("W", "mean"), W_err=("W_err", "mean")).sort_index()
            g = g[np.isfinite(g.W) & np.isfinite(g.W_err)]
            drop = g.W.diff().values[1:] / np.hypot(g.W_err.values[1:], g.W_err.values[:-1])
            if drop.size and (worst is None or drop.min() < worst[0]):
                worst = (float(drop.min()), case, R)
        if worst is None:
            out.append("FAIL W increases with chi_f: not checked, no orifice radius has steady runs at two chi_f")
        else:
            out.append(f"{'PASS' if worst[0] > -2 else 'FAIL'} W increases with chi_f: smallest step "
                       f"{worst[0]:.2f} sigma (case {worst[1]}, R = {worst[2]:g} m), must be > -2")
    if "max_velocity_spread" in claims:
        spreads = {v["case"]: v["value"] for v in constants.values() if v.get("quantity") == "velocity_spread"}
        worst = max(spreads.values()) if spreads else float("nan")
        ok = np.isfinite(worst) and worst <= claims["max_velocity_spread"]
        out.append(f"{'PASS' if ok else 'FAIL'} scaled velocity profiles collapse: spreads {spreads}, "
                   f"must be <= {claims['max_velocity_spread']}")
    if "fine_fraction_max_pull" in claims:
        checked = claims.get("fine_fraction_cases", sorted(datasets))
        worst, shown = {}, []
        for case, ds in sorted(datasets.items()):
            nf, f, n = ds.fine_number_fraction, ds.fine_fraction, ds.n_crossings_f
            with np.errstate(invalid="ignore", divide="ignore"):
                pull = np.abs(f - nf) / np.sqrt(nf * (1 - nf) / n)
            pull = pull.where((nf > 0) & (nf < 1) & (n >= 20))
            inside = inside_coarse_free_edge(ds, ds.r_center_f, ds.chi_f, ds.R)
            for band, where in (("inside", inside), ("rim", ~inside)):
                if np.isfinite(pull.where(where)).any():
                    worst[case, band] = float(pull.where(where).max())
                    shown.append(f"{case} {band} {worst[case, band]:.2f}")
        inner = [worst[c, "inside"] for c in checked if (c, "inside") in worst]
        unchecked = [c for c in checked if (c, "inside") not in worst]
        ok = not unchecked and max(inner) <= claims["fine_fraction_max_pull"]
        out.append(f"{'PASS' if ok else 'FAIL'} fine fraction uniform across the orifice: largest pull "
                   f"{max(inner) if inner else float('nan'):.2f} sigma inside r = R - r_c of case(s) "
                   f"{', '.join(checked)}, must be <= {claims['fine_fraction_max_pull']} "
                   f"(all: {'; '.join(shown) or '-'})"
                   + (f"; no annulus with >= 20 crossings inside r = R - r_c in case(s) {', '.join(unchecked)}"
                      if unchecked else ""))
    return out


def check_reference(constants: dict, per_run: pd.DataFrame, reference: dict, k: float) -> list:
    """Regression checks against a campaign's seed reference (siloflow.reference): lines
    'PASS ...' / 'FAIL ...' for every constant of reference['constants'], every run of
    reference['flow_rates'] (W of each run in per_run, by case, chi_f, R; a run of the
    reference missing from per_run fails) and the mean of W / W_mean - 1 over the runs of each
    case and over all runs (reference['mean_ratio']); bands mean +- k SD sqrt(1 + 1/n)
    (reference.band), the flow rates' SD no smaller than their block errors give.
    Constant lines end with the paper's value after PAPER_SEP."""
    from .reference import ALL_RUNS, band
    out = []
    for r in reference["constants"].itertuples():
        c = constants.get(r.name)
        value = float(c["value"]) if c is not None and c["value"] is not None else float("nan")
        lo, hi = band(r.mean, r.sd, r.n_seeds, k)
        ok = np.isfinite(value) and lo <= value <= hi
        err = f" +- {c['error']:.3g}" if c is not None and np.isfinite(c.get("error") or np.nan) else ""
        paper = "-" if r.published is None or r.published != r.published else f"{r.published:g}"
        out.append(f"{'PASS' if ok else 'FAIL'} {r.name} = {value:.4g}{err}, band [{lo:.4g}, {hi:.4g}] "
                   f"(seeds {r.mean:.4g} +- {r.sd:.2g} SD, n = {r.n_seeds})"
                   + ("" if c is not None else " (constant missing)") + PAPER_SEP + paper)
    flows = reference["flow_rates"]
    merged = flows.merge(per_run[["case", "chi_f", "R", "seed", "W"]], on=["case", "chi_f", "R"], how="left")
    for r in merged.itertuples():
        lo, hi = band(r.W_mean, max(r.W_sd, r.W_err_mean), r.n_seeds, k)
        ok = np.isfinite(r.W) and lo <= r.W <= hi
        seed = "" if r.seed != r.seed else f" seed {int(r.seed)}"
        out.append(f"{'PASS' if ok else 'FAIL'} W of case {r.case} chi_f = {r.chi_f:g} R = {r.R:g} m{seed} = "
                   f"{r.W:.4g} kg/s, band [{lo:.4g}, {hi:.4g}] (seeds {r.W_mean:.4g} +- {r.W_sd:.2g} SD, "
                   f"block error {r.W_err_mean:.2g}, n = {r.n_seeds})" + (" (run missing)" if r.W != r.W else ""))
    for r in reference["mean_ratio"].itertuples():
        m = merged[((merged.case == r.case) | (r.case == ALL_RUNS)) & np.isfinite(merged.W)]
        value = float(np.mean(m.W / m.W_mean - 1)) if len(m) else float("nan")
        lo, hi = band(r.mean, max(r.sd, r.sd_floor), r.n_seeds, k)
        ok = np.isfinite(value) and lo <= value <= hi
        which = "all cases" if r.case == ALL_RUNS else f"case {r.case}"
        out.append(f"{'PASS' if ok else 'FAIL'} mean W / reference - 1 over the {len(m)} runs of {which} = "
                   f"{100 * value:+.2f} %, band [{100 * lo:+.2f}, {100 * hi:+.2f}] % (seeds SD {100 * r.sd:.2f} %, "
                   f"block errors {100 * r.sd_floor:.2f} %, "
                   f"n = {r.n_seeds})")
    return out
