"""Check fitted constants against stated bands, the paper's qualitative claims (CI) and a
campaign's seed reference (siloflow.reference).  Every check gives one ``Check`` record; its
``line()`` is the text of the check report."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .datasets import counted_annuli, inside_coarse_free_edge
from .estimators import MIN_ANNULUS_CROSSINGS


#: Separates a band check's line from its last column, the paper's value ('-' where the paper
#: gives none): a regression band says whether our results changed, the paper's value how
#: they compare with the paper, which is reported, not checked.
PAPER_SEP = " | paper: "

#: The mean-ratio row over every run of the campaign (both cases): the most precise of the flow
#: rate statistics, which catches a change that moves every W by the same fraction.
ALL_RUNS = "all"


@dataclass(frozen=True)
class Check:
    """One check's outcome.  subject: what was checked and its value ('phi_inf = 0.41 +- 0.01',
    'W of case A ... = 0.012 kg/s'); detail: the band or rule it was held to, and why (text
    after the subject); paper: the paper's value for a constant ('-' where it gives none,
    None for checks that are not of a constant)."""
    passed: bool
    subject: str
    detail: str
    paper: str | None = None

    def line(self) -> str:
        """'PASS subject detail' or 'FAIL ...', the paper's value after PAPER_SEP."""
        tail = "" if self.paper is None else PAPER_SEP + self.paper
        return f"{'PASS' if self.passed else 'FAIL'} {self.subject}{self.detail}{tail}"


def band(mean, sd, n, k):
    """(low, high) = mean -+ k sd sqrt(1 + 1/n): the spread of one new seed around the mean of n."""
    half = k * sd * math.sqrt(1 + 1 / n)
    return mean - half, mean + half


def _finite(x) -> bool:
    return x is not None and np.isfinite(x)


def _paper(published) -> str:
    return f"{published:g}" if _finite(published) else "-"


def constant_check(name: str, c: dict | None, low: float, high: float, band_text: str, published) -> Check:
    """Constant ``name`` (its record ``c`` with value and error, None if missing) inside
    [low, high]; ``band_text`` describes the band; ``published`` is the paper's value."""
    value = float(c["value"]) if c is not None and c["value"] is not None else math.nan
    err = f" +- {c['error']:.3g}" if c is not None and _finite(c.get("error")) else ""
    return Check(bool(np.isfinite(value) and low <= value <= high), f"{name} = {value:.4g}{err}",
                 f", band {band_text}" + ("" if c is not None else " (constant missing)"), _paper(published))


def check_constants(constants: dict, per_run: pd.DataFrame, datasets: dict, bands: dict,
                    claims: dict, seed_scatter: float = 0.0) -> list[Check]:
    """One Check per band and per claim.

    bands: {constant name: [low, high]}; a missing or non-finite constant fails.
    seed_scatter: relative SD of one seed's W (siloflow.reference.seed_scatter), for the steps
    of W against chi_f.
    claims: w_increases_with_chi_f (bool, ``w_increases_with_chi_f``), max_velocity_spread
    (``velocity_profiles_collapse``), fine_fraction_max_pull and fine_fraction_cases
    (``fine_fraction_uniform``).  A claim without data to check fails.
    """
    out = [constant_check(name, constants.get(name), low, high, f"[{low}, {high}]",
                          (constants.get(name) or {}).get("published"))
           for name, (low, high) in bands.items()]
    if claims.get("w_increases_with_chi_f"):
        out.append(w_increases_with_chi_f(per_run, seed_scatter=seed_scatter))
    if "max_velocity_spread" in claims:
        out.append(velocity_profiles_collapse(constants, claims["max_velocity_spread"]))
    if "fine_fraction_max_pull" in claims:
        out.append(fine_fraction_uniform(datasets, claims["fine_fraction_max_pull"],
                                         claims.get("fine_fraction_cases", sorted(datasets))))
    return out


def w_steps(per_run: pd.DataFrame, seed_scatter: float = 0.0):
    """(smallest step, case, R) of W (seed mean) from one chi_f to the next at every R of every
    case, in combined standard errors (negative: W falls), or None where no R has two chi_f.
    seed_scatter: relative SD of one seed's W, added in quadrature to each block error over
    the square root of the number of seeds."""
    worst = None
    for (case, R), g in per_run.groupby(["case", "R"]):
        g = g.groupby("chi_f").agg(W=("W", "mean"), W_err=("W_err", "mean"), n=("W", "size")).sort_index()
        g = g[np.isfinite(g.W) & np.isfinite(g.W_err)]
        err = np.hypot(g.W_err.values, seed_scatter * g.W.values / np.sqrt(g.n.values))
        drop = g.W.diff().values[1:] / np.hypot(err[1:], err[:-1])
        if drop.size and (worst is None or drop.min() < worst[0]):
            worst = (float(drop.min()), case, float(R))
    return worst


def w_increases_with_chi_f(per_run: pd.DataFrame, max_drop: float = 2.0, seed_scatter: float = 0.0) -> Check:
    """At every R of every case, W (seed mean) does not decrease from one chi_f to the next by
    more than ``max_drop`` combined standard errors (block errors and ``seed_scatter``, the
    relative SD of one seed's W: ``w_steps``)."""
    worst = w_steps(per_run, seed_scatter)
    subject = "W increases with chi_f"
    if worst is None:
        return Check(False, subject, ": not checked, no orifice radius has steady runs at two chi_f")
    scatter = f", errors with a seed scatter of {100 * seed_scatter:.1f} %" if seed_scatter else ""
    return Check(worst[0] > -max_drop, subject, f": smallest step {worst[0]:.2f} sigma (case {worst[1]}, "
                                                 f"R = {worst[2]:g} m{scatter}), must be > {-max_drop:g}")


def velocity_profiles_collapse(constants: dict, max_spread) -> Check:
    """The constant of quantity velocity_spread of each case is at most ``max_spread``: one
    number for every case, or {case: number}; a case without a spread fails."""
    spreads = {v["case"]: v["value"] for v in constants.values() if v.get("quantity") == "velocity_spread"}
    limits = max_spread if isinstance(max_spread, dict) else {case: max_spread for case in spreads}
    ok = bool(limits) and all(case in spreads and np.isfinite(spreads[case]) and spreads[case] <= limit
                              for case, limit in limits.items())
    shown = ", ".join(f"{case} {spreads.get(case, math.nan):.4f} (<= {limit:g})" for case, limit in sorted(limits.items()))
    return Check(ok, "scaled velocity profiles collapse", f": spreads {shown or '-'}")


def fine_fraction_pulls(datasets: dict) -> dict:
    """{(case, 'inside' or 'rim'): largest |f - n_f| / sigma} of the fine fraction f of any
    annulus with enough crossings (datasets.counted_annuli) against the bulk number fraction
    n_f, inside r = R - r_c and in the rim band beyond it.  A coarse grain's centre cannot
    cross within r_c of the rim (it would overlap it), so that band holds fines only by
    geometry, not by segregation, and the interior is depleted in turn where the band is a
    large part of the orifice (case B)."""
    worst = {}
    for case, ds in sorted(datasets.items()):
        nf, f, n = ds.fine_number_fraction, ds.fine_fraction, ds.n_crossings_f
        with np.errstate(invalid="ignore", divide="ignore"):
            pull = np.abs(f - nf) / np.sqrt(nf * (1 - nf) / n)
        pull = pull.where((nf > 0) & (nf < 1) & counted_annuli(ds, "fine_fraction"))
        inside = inside_coarse_free_edge(ds, ds.r_center_f, ds.chi_f, ds.R)
        for where_name, where in (("inside", inside), ("rim", ~inside)):
            if np.isfinite(pull.where(where)).any():
                worst[case, where_name] = float(pull.where(where).max())
    return worst


def fine_fraction_uniform(datasets: dict, max_pull: float, cases: list) -> Check:
    """The largest pull of the fine fraction (``fine_fraction_pulls``) inside r = R - r_c of
    ``cases`` is at most ``max_pull``; every case's largest pulls, inside and in the rim band,
    are reported.  A case without an annulus to check fails."""
    worst = fine_fraction_pulls(datasets)
    shown = [f"{case} {where} {p:.2f}" for (case, where), p in worst.items()]
    inner = [worst[c, "inside"] for c in cases if (c, "inside") in worst]
    unchecked = [c for c in cases if (c, "inside") not in worst]
    missing = (f"; no annulus with >= {MIN_ANNULUS_CROSSINGS} crossings inside r = R - r_c in case(s) "
               f"{', '.join(unchecked)}" if unchecked else "")
    return Check(bool(inner) and not unchecked and max(inner) <= max_pull, "fine fraction uniform across the orifice",
                 f": largest pull {max(inner) if inner else math.nan:.2f} sigma inside r = R - r_c of case(s) "
                 f"{', '.join(cases)}, must be <= {max_pull} (all: {'; '.join(shown) or '-'}){missing}")


def check_reference(constants: dict, per_run: pd.DataFrame, reference: dict, k: float) -> list[Check]:
    """Regression checks against a campaign's seed reference (siloflow.reference): one Check
    for every constant of reference['constants'], every run of reference['flow_rates'] (W of
    each run in per_run, by case, chi_f, R; a run of the reference missing from per_run fails)
    and the mean of W / W_mean - 1 over the runs of each case and over all runs
    (reference['mean_ratio']); bands mean +- k SD sqrt(1 + 1/n) (``band``), the flow rates' SD
    no smaller than their block errors give."""
    out = []
    for r in reference["constants"].itertuples():
        lo, hi = band(r.mean, r.sd, r.n_seeds, k)
        out.append(constant_check(r.name, constants.get(r.name), lo, hi,
                                  f"[{lo:.4g}, {hi:.4g}] (seeds {r.mean:.4g} +- {r.sd:.2g} SD, n = {r.n_seeds})",
                                  r.published))
    flows = reference["flow_rates"]
    merged = flows.merge(per_run[["case", "chi_f", "R", "seed", "W"]], on=["case", "chi_f", "R"], how="left")
    for r in merged.itertuples():
        lo, hi = band(r.W_mean, max(r.W_sd, r.W_err_mean), r.n_seeds, k)
        seed = "" if math.isnan(r.seed) else f" seed {int(r.seed)}"
        out.append(Check(bool(np.isfinite(r.W) and lo <= r.W <= hi),
                         f"W of case {r.case} chi_f = {r.chi_f:g} R = {r.R:g} m{seed} = {r.W:.4g} kg/s",
                         f", band [{lo:.4g}, {hi:.4g}] (seeds {r.W_mean:.4g} +- {r.W_sd:.2g} SD, "
                         f"block error {r.W_err_mean:.2g}, n = {r.n_seeds})"
                         + (" (run missing)" if math.isnan(r.W) else "")))
    for r in reference["mean_ratio"].itertuples():
        m = merged[((merged.case == r.case) | (r.case == ALL_RUNS)) & np.isfinite(merged.W)]
        value = float(np.mean(m.W / m.W_mean - 1)) if len(m) else math.nan
        lo, hi = band(r.mean, max(r.sd, r.sd_floor), r.n_seeds, k)
        which = "all cases" if r.case == ALL_RUNS else f"case {r.case}"
        out.append(Check(bool(np.isfinite(value) and lo <= value <= hi),
                         f"mean W / reference - 1 over the {len(m)} runs of {which} = {100 * value:+.2f} %",
                         f", band [{100 * lo:+.2f}, {100 * hi:+.2f}] % (seeds SD {100 * r.sd:.2f} %, "
                         f"block errors {100 * r.sd_floor:.2f} %, n = {r.n_seeds})"))
    return out
