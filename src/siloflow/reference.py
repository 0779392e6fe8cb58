"""Regression references of one campaign run over several seeds (README: Constants CI can trust).

From the case datasets of a campaign with seeds s_1..s_n: every constant fitted on each seed
alone (``seed_constants``), and per constant and per run (case, chi_f, R) the mean and the
standard deviation over the seeds (``constant_reference``, ``flow_rate_reference``).  A check
band is mean +- k SD sqrt(1 + 1/n) (``band``): the spread of one new seed around the mean of
n, so that a rerun of the campaign passes and a change of the physics by a few SD fails; the
paper's value is carried beside, for comparison, never used for the band.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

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


def band(mean, sd, n, k):
    """(low, high) = mean -+ k sd sqrt(1 + 1/n)."""
    half = k * sd * math.sqrt(1 + 1 / n)
    return mean - half, mean + half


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
    n_seeds, and the mean block error W_err of one run.  Raises ValueError naming a run with
    fewer than three seeds."""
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
    """Per case: the mean over its runs of W / W_mean - 1 for each seed, and its sd over the
    seeds (the statistic of check_flow_rates that catches a shift of every run of a case)."""
    merged = per_run.merge(flow_ref, on=["case", "chi_f", "R"])
    merged["ratio"] = merged.W / merged.W_mean - 1
    rows = []
    for case, s in merged.groupby("case", sort=True):
        per_seed = s.groupby("seed").ratio.mean()
        rows.append(dict(case=case, mean=float(per_seed.mean()), sd=float(per_seed.std(ddof=1)),
                         n_seeds=len(per_seed)))
    return pd.DataFrame(rows)
