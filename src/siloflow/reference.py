"""Regression references of one campaign run over several seeds (docs/workflow.md:
Regression reference of the CI campaign).

From the case datasets of a campaign with seeds s_1..s_n: every constant fitted on each seed
alone (``seed_constants``), and per constant and per run (case, chi_f, R) the mean and the
standard deviation over the seeds (``constant_reference``, ``flow_rate_reference``).  A check
band is mean +- k SD sqrt(1 + 1/n) (``checks.band``; for flow rates SD no smaller than the runs' block
errors give): the spread of one new seed around the mean of n, so that a rerun of the
campaign passes and a change of the physics by a few SD fails; the paper's value is carried
beside, for comparison, never used for the band.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .checks import ALL_RUNS, check_reference
from .constants import fit_all


def seed_constants(datasets: dict) -> pd.DataFrame:
    """Rows (seed, name, quantity, case, chi_f, value, error, published): fit_all on each seed's
    runs alone (seeds: those of the datasets)."""
    seeds = sorted({int(s) for ds in datasets.values() for s in ds.seed.values})
    rows = []
    for seed in seeds:
        one = {case: ds.sel(seed=[seed]) for case, ds in datasets.items() if seed in ds.seed.values}
        constants, _, _ = fit_all(one)
        rows += [dict(seed=seed, name=name, quantity=c["quantity"], case=c["case"], chi_f=c["chi_f"],
                      value=c["value"], error=c["error"], published=c["published"]) for name, c in constants.items()]
    return pd.DataFrame(rows)


def constant_reference(per_seed: pd.DataFrame, names) -> pd.DataFrame:
    """Per constant of ``names``: mean and sd (ddof=1) of its finite per-seed values, n_seeds,
    the paper's value.  Raises ValueError naming a constant with fewer than three seeds."""
    rows = []
    for name in names:
        s = per_seed[(per_seed.name == name) & np.isfinite(per_seed.value)]
        if len(s) < 3:
            raise ValueError(f"constant {name!r}: finite in {len(s)} seeds, a reference needs at least 3")
        pub = s.published.iloc[0]
        rows.append(dict(name=name, mean=float(s.value.mean()), sd=float(s.value.std(ddof=1)), n_seeds=len(s),
                         published=None if pub is None or (isinstance(pub, float) and math.isnan(pub)) else pub))
    return pd.DataFrame(rows)


def flow_rate_reference(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per run (case, chi_f, R): W mean and sd [kg/s] over the seeds with a steady flow,
    n_seeds, and the mean block error W_err of one run (a band uses the larger of sd and
    W_err_mean: a few seeds can give a small sd by chance).  Raises ValueError naming a run
    with fewer than three seeds."""
    rows = []
    for (case, chi, R), s in per_run.groupby(["case", "chi_f", "R"], sort=True):
        s = s[np.isfinite(s.W)]
        if len(s) < 3:
            raise ValueError(f"run case {case} chi_f = {chi:g} R = {R:g} m: steady in {len(s)} seeds, "
                             "a reference needs at least 3")
        rows.append(dict(case=case, chi_f=float(chi), R=float(R), W_mean=float(s.W.mean()),
                         W_sd=float(s.W.std(ddof=1)), n_seeds=len(s), W_err_mean=float(s.W_err.mean())))
    return pd.DataFrame(rows)


def mean_ratio_reference(per_run: pd.DataFrame, flow_ref: pd.DataFrame) -> pd.DataFrame:
    """Per case, and over all runs (case ALL_RUNS): the mean over the runs of W / W_mean - 1
    for each seed, its sd over the seeds (the statistic of checks.check_reference that
    catches a shift of every run of a case), and sd_floor, the sd the runs' own block errors
    alone give it (independent runs): a few seeds can underestimate the sd by chance, the
    block errors cannot be beaten, so a band uses the larger."""
    merged = per_run.merge(flow_ref, on=["case", "chi_f", "R"])
    merged["ratio"] = merged.W / merged.W_mean - 1
    groups = [(case, s) for case, s in merged.groupby("case", sort=True)] + [(ALL_RUNS, merged)]
    rows = []
    for case, s in groups:
        per_seed = s.groupby("seed").ratio.mean()
        runs = flow_ref[(flow_ref.case == case) | (case == ALL_RUNS)]
        rows.append(dict(case=case, mean=float(per_seed.mean()), sd=float(per_seed.std(ddof=1)),
                         sd_floor=float(np.sqrt(np.sum((runs.W_err_mean / runs.W_mean) ** 2)) / len(runs)),
                         n_seeds=len(per_seed)))
    return pd.DataFrame(rows)


def reference_tables(per_seed: pd.DataFrame, per_run: pd.DataFrame, names) -> dict:
    """{'constants', 'flow_rates', 'mean_ratio'}: the reference of these seeds' constants
    (``per_seed``, rows of seed_constants) and runs (``per_run``, the fit stage's table)."""
    flows = flow_rate_reference(per_run)
    return dict(constants=constant_reference(per_seed, names), flow_rates=flows,
                mean_ratio=mean_ratio_reference(per_run, flows))


def seed_scatter(constants: pd.DataFrame, flow_rates: pd.DataFrame) -> dict:
    """{quantity: relative SD of one seed} of a seed reference (its constants.csv and
    flow_rates.csv tables): each constant's sd / |mean|, and 'W' the median over the runs of
    W_sd / W_mean."""
    out = {r.name: abs(r.sd / r.mean) for r in constants.itertuples() if r.mean != 0 and np.isfinite(r.sd)}
    rel = (flow_rates.W_sd / flow_rates.W_mean).to_numpy(float)
    rel = rel[np.isfinite(rel)]
    if rel.size:
        out["W"] = float(np.median(rel))
    return out


def leave_one_out(per_seed: pd.DataFrame, per_run: pd.DataFrame, names, k: float) -> pd.DataFrame:
    """The bands' false alarms, measured: for each seed, the reference of the other seeds and
    checks.check_reference of this seed's constants and runs against it.  Rows (seed, n_checks,
    n_failed, failed: the failing lines' subjects joined by '; ')."""
    rows = []
    for seed in sorted(per_seed.seed.unique()):
        ref = reference_tables(per_seed[per_seed.seed != seed], per_run[per_run.seed != seed], names)
        own = per_seed[per_seed.seed == seed]
        constants = {r.name: dict(value=r.value, error=r.error) for r in own.itertuples()}
        checks = check_reference(constants, per_run[per_run.seed == seed], ref, k)
        failed = [c.subject for c in checks if not c.passed]
        rows.append(dict(seed=int(seed), n_checks=len(checks), n_failed=len(failed), failed="; ".join(failed)))
    return pd.DataFrame(rows)
