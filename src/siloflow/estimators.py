"""Outlet and bulk estimators from a crossing log (plain numpy arrays in, dicts of arrays out).

Definitions, for downward crossings of z = 0 inside r < R during a steady
window of length T [s], in an annulus of area A [m^2]:

* mass flux        J   = sum(m_i) / (T A)                        [kg m^-2 s^-1]
* volume fraction  phi = sum(V_i / |vz_i|) / (T A)               [1], V_i = 4/3 pi r_i^3
* velocity         V   = J / (rho phi)                           [m s^-1]
  (the mass-weighted harmonic mean of |vz|), so that sum_annuli rho phi V A = sum(m_i) / T = W
  exactly.  The plain mean of |vz| over crossings is flux-weighted and biased high; it is
  reported only as ``v_mean_arithmetic``.

Standard errors come from block averages: the window is split into ``blocks`` (>= 5) equal
sub-windows, each estimator is computed per block, error = std(ddof=1) / sqrt(blocks).  The
block rates are computed with :func:`silodem.summary.flow_rate` (the same code that gives W).
They measure the flow's fluctuations in time, the count's included, which independent
crossings would overstate (dense outflow arrives more regularly than at random).

* J and phi are sums over all blocks, the empty ones included: their block error holds at
  any count (n crossings in n < blocks blocks give at least sqrt((blocks - n) / (blocks - 1))
  of the independent-crossing error sqrt(sum f_i^2) / (T A), 0.82 of it at n = 4 of 10).
* V and ``v_mean_arithmetic`` are ratios of sums; their block error rests on the blocks holding
  crossings, and collapses where those are few (4 crossings in 2 blocks: 1 degree of
  freedom).  Their error is the larger of the block error and the crossing error, the
  delta-method error of the ratio from the scatter of its n crossings, in which the count
  cancels: V sqrt(sum d_i^2 / (n (n - 1))), d_i = m_i/mean(m) - w_i/mean(w) with
  w_i = V_i/|vz_i|, i.e. V CV(d) / sqrt(n), for one grain size V CV(1/|vz|) / sqrt(n)
  (NaN for n < 2); the arithmetic mean's is std(|vz|, ddof=1) / sqrt(n).

An annulus with fewer than :data:`MIN_ANNULUS_CROSSINGS` crossings is reported with its
count, and neither drawn nor fitted (siloflow.datasets.counted_annuli).

Profile results are dicts whose values are 1-D numpy arrays of one length (one entry per
annulus), so ``pandas.DataFrame(result)`` or ``xarray.Dataset({k: ("r", v) ...})`` work as is.
"""
from __future__ import annotations

import math

import numpy as np

from silodem.summary import flow_rate

MIN_BLOCKS = 5

#: fewest steady crossings an annulus needs for its profile point to be drawn or fitted.  The
#: fits weight the points by 1/error^2 taken as exact, and an error estimated from n crossings
#: is itself uncertain by about 1/sqrt(2 (n - 1)): 16 % at n = 20 (32 % in the weight), 41 %
#: at n = 4.  With the datasets' 10 blocks, 20 crossings are 2 per block on average, so the
#: block error is estimated over most blocks (1 - e^-2 = 86 % of them hold a crossing).
MIN_ANNULUS_CROSSINGS = 20


# ------------------------------------------------------------------------------- helpers
def _as_1d(name, a, dtype=float):
    arr = np.asarray(a, dtype=dtype)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
    return arr


def _same_length(**arrays):
    lengths = {k: len(v) for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"mismatched lengths: {lengths}")


def _check_window(t_start, t_end):
    if not (np.isfinite(t_start) and np.isfinite(t_end)):
        raise ValueError(f"steady window [{t_start}, {t_end}] s is not finite "
                         "(steady_start_s is NaN when no steady state was reached)")
    if not t_end > t_start:
        raise ValueError(f"empty steady window [{t_start}, {t_end}] s")


def _check_blocks(blocks):
    if int(blocks) != blocks or blocks < MIN_BLOCKS:
        raise ValueError(f"blocks={blocks}: need an integer >= {MIN_BLOCKS} for block errors")
    return int(blocks)


def _check_positive(name, value):
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be positive and finite, got {value}")


def annulus_edges(orifice_radius, dr):
    """Annulus edges [m] from 0 to R in steps of dr, and a flag per annulus marking a partial one.

    The last annulus is [n dr, R] with n = floor(R/dr) when R is not a multiple of dr (to
    1e-9 relative); it is flagged partial and its real area pi (R^2 - r_in^2) is used.
    Returns (edges, partial) with len(edges) = len(partial) + 1.
    """
    _check_positive("orifice_radius", orifice_radius)
    _check_positive("dr", dr)
    ratio = orifice_radius / dr
    n_full = int(round(ratio)) if abs(ratio - round(ratio)) <= 1e-9 * max(ratio, 1.0) else int(math.floor(ratio))
    edges = dr * np.arange(n_full + 1, dtype=float)
    if n_full == 0 or edges[-1] < orifice_radius * (1.0 - 1e-12):
        edges = np.append(edges, orifice_radius)
    edges[-1] = orifice_radius
    widths = np.diff(edges)
    partial = widths < dr * (1.0 - 1e-9)
    return edges, partial


def _geometry(edges, partial):
    r_in, r_out = edges[:-1], edges[1:]
    return {
        "r_inner": r_in.copy(),
        "r_outer": r_out.copy(),
        "r_center": 0.5 * (r_in + r_out),
        "area": math.pi * (r_out**2 - r_in**2),
        "partial": partial.copy(),
    }


def _block_ratio_error(num_blocks, den_blocks, scale=1.0):
    """Standard error of the per-block ratio scale * num/den over blocks with den > 0."""
    ok = den_blocks > 0
    if ok.sum() < 2:
        return math.nan
    ratio = scale * num_blocks[ok] / den_blocks[ok]
    return float(ratio.std(ddof=1) / math.sqrt(ok.sum()))


# ---------------------------------------------------------------------------- selection
def steady_selection(t, direction, t_start, t_end):
    """Boolean mask of downward crossings (direction == -1) with t_start <= t < t_end [s].

    The half-open window is the one :func:`silodem.summary.flow_rate` uses.
    """
    t = _as_1d("t", t)
    direction = _as_1d("direction", direction)
    _same_length(t=t, direction=direction)
    _check_window(t_start, t_end)
    return (direction == -1) & (t >= t_start) & (t < t_end)


# ------------------------------------------------------------------------------ profiles
def radial_profiles(x, y, vz, mass, radius, density, orifice_radius, window, dr, species=None,
                    *, t, only_species=None, direction=None, blocks=MIN_BLOCKS):
    """Radial profiles of mass flux, volume fraction and velocity at the orifice.

    Parameters
    ----------
    x, y : crossing positions [m] (orifice axis at x = y = 0).
    vz : vertical velocities at the crossing [m/s] (sign ignored; must be non-zero).
    mass : grain masses [kg].  radius : grain radii [m] (sphere volume 4/3 pi r^3).
    density : grain material density rho [kg/m^3], used in V = J / (rho phi).
    orifice_radius : R [m]; crossings with r >= R are ignored.
    window : (t_start, t_end) [s], the steady window (half-open, as in flow_rate).
    dr : annulus width [m]; the outermost annulus may be partial (flagged, real area used).
    species : optional per-crossing species (0 fine, 1 coarse), needed with ``only_species``.
    t : crossing times [s] (keyword, required: the window and the blocks need it).
    only_species : keep only crossings of this species (0 or 1) when given.
    direction : optional per-crossing direction; only -1 (downward) crossings are kept.
    blocks : number of equal sub-windows for the block errors (>= 5).

    Returns a dict of arrays, one entry per annulus: r_inner, r_outer, r_center, area [m^2],
    partial (bool), n (crossings), J and J_err [kg m^-2 s^-1], phi and phi_err [1], V and V_err
    [m/s] (NaN where phi = 0), v_mean_arithmetic and v_mean_arithmetic_err [m/s]
    (flux-weighted plain mean of |vz|, for comparison only), mass_rate = J A [kg/s].  The
    errors are the module doc's; every annulus is returned, whatever its count n (the
    readers hold it to :data:`MIN_ANNULUS_CROSSINGS`, siloflow.datasets.counted_annuli).
    """
    x, y, vz = _as_1d("x", x), _as_1d("y", y), _as_1d("vz", vz)
    mass, radius, t = _as_1d("mass", mass), _as_1d("radius", radius), _as_1d("t", t)
    arrays = dict(x=x, y=y, vz=vz, mass=mass, radius=radius, t=t)
    if species is not None:
        species = _as_1d("species", species)
        arrays["species"] = species
    if direction is not None:
        direction = _as_1d("direction", direction)
        arrays["direction"] = direction
    _same_length(**arrays)
    _check_positive("density", density)
    try:
        t_start, t_end = (float(w) for w in window)
    except (TypeError, ValueError):
        raise ValueError(f"window must be a pair (t_start, t_end) in s, got {window!r}") from None
    _check_window(t_start, t_end)
    blocks = _check_blocks(blocks)
    edges, partial = annulus_edges(orifice_radius, dr)

    r = np.hypot(x, y)
    sel = _profile_selection(r, t, (t_start, t_end), orifice_radius, species, only_species, direction)
    if np.any(mass[sel] < 0) or np.any(radius[sel] <= 0):
        raise ValueError("mass must be >= 0 and radius > 0 for every selected crossing")
    speed = np.abs(vz[sel])
    if np.any(~np.isfinite(speed)) or np.any(speed == 0):
        raise ValueError("vz must be finite and non-zero for every selected crossing "
                         "(phi uses V_i/|vz_i|)")
    out = _geometry(edges, partial)
    out.update(_annulus_rates(np.searchsorted(edges, r[sel], side="right") - 1, len(partial), out["area"],
                              t[sel], mass[sel], radius[sel], speed, density, (t_start, t_end), blocks))
    return out


def _profile_selection(r, t, window, orifice_radius, species, only_species, direction):
    """The crossings radial_profiles keeps: inside the window and the orifice, downward if
    ``direction`` is given, of ``only_species`` if given."""
    sel = (t >= window[0]) & (t < window[1]) & (r < orifice_radius)
    if direction is not None:
        sel &= direction == -1
    if only_species is not None:
        if species is None:
            raise ValueError("only_species given but no species array")
        if only_species not in (0, 1):
            raise ValueError(f"only_species must be 0 (fine) or 1 (coarse), got {only_species}")
        sel &= species == only_species
    return sel


def _ratio_error(num, den):
    """Delta-method crossing error of sum(num) / sum(den) relative to it:
    sqrt(sum d^2 / (n (n - 1))), d = num/mean(num) - den/mean(den) (NaN for n < 2)."""
    n = num.size
    if n < 2:
        return math.nan
    d = num / num.mean() - den / den.mean()
    return float(math.sqrt(np.sum(d**2) / (n * (n - 1))))


def _annulus_rates(idx, n_ann, area, t, mass, radius, speed, density, window, blocks) -> dict:
    """Per annulus (``idx``: each selected crossing's annulus; ``area`` [m^2]): n, J, phi, V,
    the arithmetic mean speed and the mass rate, with their errors (module doc;
    radial_profiles)."""
    volume_per_speed = 4.0 / 3.0 * math.pi * radius**3 / speed
    keys = ("n", "J", "J_err", "phi", "phi_err", "V", "V_err",
            "v_mean_arithmetic", "v_mean_arithmetic_err", "mass_rate")
    res = {k: np.full(n_ann, np.nan) for k in keys}
    res["n"] = np.bincount(idx, minlength=n_ann).astype(np.int64)
    for k in range(n_ann):
        inside = idx == k
        tk = t[inside]
        m_rate, m_err, m_blocks = flow_rate(tk, mass[inside], *window, blocks)
        v_rate, v_err, v_blocks = flow_rate(tk, volume_per_speed[inside], *window, blocks)
        c_rate, _, c_blocks = flow_rate(tk, np.ones(tk.size), *window, blocks)
        s_rate, _, s_blocks = flow_rate(tk, speed[inside], *window, blocks)
        res["mass_rate"][k] = m_rate
        res["J"][k], res["J_err"][k] = m_rate / area[k], m_err / area[k]
        res["phi"][k], res["phi_err"][k] = v_rate / area[k], v_err / area[k]
        if v_rate > 0:
            V = m_rate / (density * v_rate)
            res["V"][k] = V
            res["V_err"][k] = np.fmax(_block_ratio_error(m_blocks, v_blocks, 1.0 / density),
                                      V * _ratio_error(mass[inside], volume_per_speed[inside]))
        if c_rate > 0:
            v_mean = s_rate / c_rate
            res["v_mean_arithmetic"][k] = v_mean
            res["v_mean_arithmetic_err"][k] = np.fmax(_block_ratio_error(s_blocks, c_blocks),
                                                      v_mean * _ratio_error(speed[inside], np.ones(tk.size)))
    return res


def fine_fraction_profile(x, y, species, orifice_radius, dr):
    """Fraction of fine crossings (species 0) among all crossings per annulus (Fig. 6a).

    x, y [m]; species 0 fine, 1 coarse; R and dr [m] as in :func:`radial_profiles` (pass
    crossings already selected, e.g. with :func:`steady_selection`).  Crossings with r >= R
    are ignored.  Returns a dict of arrays: r_inner, r_outer, r_center, area, partial, n,
    n_fine, fine_fraction, fine_fraction_err = sqrt(f (1 - f) / n) (binomial; NaN where
    n = 0, zero where f is 0 or 1).
    """
    x, y, species = _as_1d("x", x), _as_1d("y", y), _as_1d("species", species)
    _same_length(x=x, y=y, species=species)
    if np.any((species != 0) & (species != 1)):
        raise ValueError("species must be 0 (fine) or 1 (coarse)")
    edges, partial = annulus_edges(orifice_radius, dr)
    r = np.hypot(x, y)
    sel = r < orifice_radius
    idx = np.searchsorted(edges, r[sel], side="right") - 1
    n_ann = len(partial)
    n = np.bincount(idx, minlength=n_ann).astype(np.int64)
    n_fine = np.bincount(idx, weights=(species[sel] == 0), minlength=n_ann).round().astype(np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(n > 0, n_fine / np.maximum(n, 1), np.nan)
        err = np.where(n > 0, np.sqrt(f * (1.0 - f) / np.maximum(n, 1)), np.nan)
    out = _geometry(edges, partial)
    out.update(n=n, n_fine=n_fine, fine_fraction=f, fine_fraction_err=err)
    return out


# ------------------------------------------------------------------------------- probes
def bulk_probe(probe_time, slab_velocity, slab_volume_fraction, t_start, t_end, blocks=MIN_BLOCKS):
    """Window means of the bulk-slab probes (Fig. 3): v_S [m/s, downward] and phi_B [1].

    Samples with t_start <= probe_time < t_end [s] are kept; the window is split into
    ``blocks`` (>= 5) equal sub-windows, each must hold at least one sample; the error is
    std(ddof=1) of the block means / sqrt(blocks).  The value is the mean of all samples.
    Returns a dict of floats: v_S, v_S_err, phi_B, phi_B_err, n_samples.
    """
    pt = _as_1d("probe_time", probe_time)
    vs = _as_1d("slab_velocity", slab_velocity)
    ph = _as_1d("slab_volume_fraction", slab_volume_fraction)
    _same_length(probe_time=pt, slab_velocity=vs, slab_volume_fraction=ph)
    _check_window(t_start, t_end)
    blocks = _check_blocks(blocks)
    sel = (pt >= t_start) & (pt < t_end)
    pt, vs, ph = pt[sel], vs[sel], ph[sel]
    edges = np.linspace(t_start, t_end, blocks + 1)
    counts = np.histogram(pt, bins=edges)[0]
    if np.any(counts == 0):
        raise ValueError(f"{int((counts == 0).sum())} of {blocks} blocks hold no probe sample "
                         f"in [{t_start}, {t_end}] s: use fewer blocks or a denser probe")
    out = {"n_samples": int(sel.sum())}
    for name, values in (("v_S", vs), ("phi_B", ph)):
        block_means = np.histogram(pt, bins=edges, weights=values)[0] / counts
        out[name] = float(values.mean())
        out[name + "_err"] = float(block_means.std(ddof=1) / math.sqrt(blocks))
    return out


# ------------------------------------------------------------------ averaging over runs
def seed_mean(values, errors=None, axis=-1):
    """(mean, error, n) over ``axis`` (seeds, or runs): the rule of every averaged number.

    Weighted by 1/error^2 over the finite values with finite errors > 0; the error is the
    larger of the formal one, 1/sqrt(sum 1/error^2), and the scatter std(ddof=1)/sqrt(n) (runs
    differ more than their errors).  With ``errors`` None: the plain mean of the finite values
    and the scatter (NaN for n = 1).  NaN mean and error where n = 0.
    """
    v = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    if errors is None:
        e = np.ones_like(v)
        ok = np.isfinite(v)
    else:
        e = np.moveaxis(np.asarray(errors, dtype=float), axis, -1)
        ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    w = np.where(ok, 1.0 / np.where(ok, e, 1.0) ** 2, 0.0)
    n = ok.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.sum(w * np.where(ok, v, 0.0), axis=-1) / w.sum(axis=-1)
        formal = 1.0 / np.sqrt(w.sum(axis=-1)) if errors is not None else np.full(n.shape, np.nan)
        dev = np.where(ok, v - mean[..., None], 0.0)
        scatter = np.where(n > 1, np.sqrt(np.sum(dev**2, axis=-1) / np.maximum(n - 1, 1) / np.maximum(n, 1)),
                           np.nan)
    err = np.fmax(formal, scatter)
    if errors is not None:
        err = np.where(n > 1, err, formal)
    return np.where(n > 0, mean, np.nan), np.where(n > 0, err, np.nan), n


def weighted_mean(values, errors):
    """(mean, error, n) of 1-D ``values`` with ``errors`` by the rule of ``seed_mean``;
    (NaN, NaN, 0) when no value has a finite error > 0."""
    m, e, n = seed_mean(values, errors)
    return float(m), float(e), int(n)
