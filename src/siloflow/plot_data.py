"""What the figures read from the analysis products: seed means of a case Dataset's scalars and
outlet profiles, the constants' values, the finite rows of the per-run table.  Nothing is
fitted here (siloflow.constants holds every fitted number)."""
from __future__ import annotations

import math

import numpy as np

from .constants import seed_mean_profile, select
from .estimators import seed_mean


def seed_mean_and_error(values, errors):
    """(mean, error) over the last axis (seeds), siloflow.estimators.seed_mean."""
    m, e, _ = seed_mean(values, errors)
    return m, e


def seed_last(ds, name, **sel):
    """ds[name] selected and ordered with 'seed' last, as a numpy array (NaN if absent)."""
    if name not in ds:
        return None
    da = ds[name]
    sel = {k: v for k, v in sel.items() if k in da.dims}
    da = da.sel(**sel) if sel else da
    dims = [d for d in da.dims if d != "seed"] + (["seed"] if "seed" in da.dims else [])
    return da.transpose(*dims).values.astype(float)


def scalar_vs_R(ds, name, chi):
    """(R [m], seed-mean, error) of the scalar ``name`` at chi_f = chi."""
    R = ds.R.values.astype(float)
    v, e = seed_last(ds, name, chi_f=chi), seed_last(ds, name + "_err", chi_f=chi)
    if v is None:
        return R, np.full(R.size, np.nan), np.full(R.size, np.nan)
    if v.ndim == 1:
        v = v[:, None]
        e = None if e is None else e[:, None]
    m, err = seed_mean_and_error(v, e)
    return R, m, err


def radii_with_data(ds, chi):
    """Orifice radii [m] where chi_f = chi has at least one steady run, ascending."""
    R, w, _ = scalar_vs_R(ds, "W", chi)
    return np.sort(R[np.isfinite(w)])


def largest_radius(ds, chi):
    R = radii_with_data(ds, chi)
    return float(R[-1]) if R.size else None


def profile(ds, name, chi, R, species="all"):
    """(r_center [m], seed-mean, error) of an outlet profile at (chi, R, species); finite, r < R,
    over the annuli with enough crossings (siloflow.constants.seed_mean_profile, the profiles
    the constants are fitted to)."""
    if name not in ds:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    return seed_mean_profile(ds, name, chi, R, species)


def constant_value(constants, quantity, case=None, chi_f=None):
    """(value, error) of the constant of ``quantity`` at (case, chi_f), or None when it is
    missing or not finite."""
    c = select(constants, quantity, case, chi_f)
    if not c:
        return None
    try:
        v = float(c["value"])
    except (KeyError, TypeError, ValueError):
        return None
    if not math.isfinite(v):
        return None
    try:
        e = float(c.get("error", math.nan))
    except (TypeError, ValueError):
        e = math.nan
    return v, e


def finite_rows(df, cols):
    """Rows of per_run with finite values in cols (and a case and chi_f), or None / empty."""
    if df is None:
        return None
    if len(df) == 0 or any(c not in df for c in list(cols) + ["case", "chi_f"]):
        return df.iloc[0:0]
    ok = np.ones(len(df), dtype=bool)
    for c in cols:
        ok &= np.isfinite(df[c].to_numpy(dtype=float))
    return df[ok]


def case_names(obj):
    return list(obj.keys()) if obj else []


def column(df, name):
    return df[name].to_numpy(dtype=float) if name in df else np.full(len(df), np.nan)
