"""Synthetic crossing logs with known outlet profiles, for the siloflow estimator tests.

Crossings of the plane z = 0 are drawn from phi(r) = phi_c (1 - (r/R)^2)^(1/nu) and
V(r) = V_c (1 - (r/R)^2)^a over a window of length T [s].  For spheres of volume Vp the number
of crossings per area per time is phi(r) V(r) / Vp (number density phi/Vp times speed), so the
total count is Poisson with mean T phi_c V_c pi R^2 / ((a + 1/nu + 1) Vp), and s = (r/R)^2 has
density proportional to (1 - s)^(a + 1/nu) on [0, 1] (sampled exactly by inversion).  Angles
are uniform.  With a relative velocity spread eps, the speed of a grain in the plane is
uniform on V(r) (1 -+ eps); crossing grains are drawn flux-weighted (v^2 uniform), so that the
volume-mean speed is still V(r) and sum(Vp / |vz|) / (T A) still estimates phi exactly.
SI units throughout.
"""
from __future__ import annotations

import math

import numpy as np


def _draw_species(rng, n_mean, R, p, V_c, a, eps):
    n = rng.poisson(n_mean)
    s = 1.0 - rng.random(n) ** (1.0 / (p + 1.0))
    r = R * np.sqrt(s)
    theta = rng.uniform(0.0, 2.0 * math.pi, n)
    v_mean = V_c * (1.0 - s) ** a
    if eps > 0:
        lo, hi = v_mean * (1 - eps), v_mean * (1 + eps)
        speed = np.sqrt(lo**2 + rng.random(n) * (hi**2 - lo**2))
    else:
        speed = v_mean
    return r * np.cos(theta), r * np.sin(theta), speed


def synthetic_log(rng, *, R, T, phi_c, nu, V_c, a, rho, species=((1, 1.0e-3, 1.0),), eps=0.0,
                  t0=0.0, extra_before=0, extra_upward=0):
    """Crossing log as a dict of arrays with the names of the run file's ``crossing`` variables.

    species: tuples (species id, grain radius [m], share of phi); shares sum to 1.  Downward
    crossings fill [t0, t0 + T).  ``extra_before`` downward crossings at t < t0 (with the wrong,
    flat profile) and ``extra_upward`` upward crossings inside the window are added so that
    the selection can be tested.
    """
    p = a + 1.0 / nu
    cols = {k: [] for k in ("crossing_time", "species", "radius", "mass", "x", "y", "vz", "direction")}
    for sid, radius, share in species:
        vp = 4.0 / 3.0 * math.pi * radius**3
        n_mean = T * share * phi_c * V_c * math.pi * R**2 / ((p + 1.0) * vp)
        x, y, speed = _draw_species(rng, n_mean, R, p, V_c, a, eps)
        n = x.size
        cols["crossing_time"].append(rng.uniform(t0, t0 + T, n))
        cols["species"].append(np.full(n, sid, dtype=np.int8))
        cols["radius"].append(np.full(n, radius))
        cols["mass"].append(np.full(n, rho * vp))
        cols["x"].append(x)
        cols["y"].append(y)
        cols["vz"].append(-speed)
        cols["direction"].append(np.full(n, -1, dtype=np.int8))
    sid, radius, _ = species[0]
    vp = 4.0 / 3.0 * math.pi * radius**3
    for n, sign, (ta, tb) in ((extra_before, -1, (t0 - 0.5 * T, t0)), (extra_upward, +1, (t0, t0 + T))):
        r = R * np.sqrt(rng.random(n))
        th = rng.uniform(0, 2 * math.pi, n)
        cols["crossing_time"].append(rng.uniform(ta, tb, n))
        cols["species"].append(np.full(n, sid, dtype=np.int8))
        cols["radius"].append(np.full(n, radius))
        cols["mass"].append(np.full(n, rho * vp))
        cols["x"].append(r * np.cos(th))
        cols["y"].append(r * np.sin(th))
        cols["vz"].append(sign * rng.uniform(0.05, 0.5, n) * V_c)
        cols["direction"].append(np.full(n, sign, dtype=np.int8))
    out = {k: np.concatenate(v) for k, v in cols.items()}
    order = np.argsort(out["crossing_time"], kind="stable")
    out = {k: v[order] for k, v in out.items()}
    out["vx"] = np.zeros_like(out["vz"])
    out["vy"] = np.zeros_like(out["vz"])
    return out


def _disc_integral(r1, r2, R, q):
    """Integral of (1 - (r/R)^2)^q 2 pi r dr over r1..r2 [m^2]."""
    s1, s2 = (r1 / R) ** 2, (r2 / R) ** 2
    return math.pi * R**2 * ((1 - s1) ** (q + 1) - (1 - s2) ** (q + 1)) / (q + 1)


def expected_profiles(r_inner, r_outer, *, R, phi_c, nu, V_c, a, rho, eps=0.0):
    """Exact annulus averages of the estimators' targets: phi, J = rho phi V, V = J / (rho phi),
    and v_arith, the flux-weighted mean speed of the crossings (1 + eps^2/3) <phi V^2> / <phi V>."""
    area = math.pi * (np.asarray(r_outer) ** 2 - np.asarray(r_inner) ** 2)
    i_phi = np.array([_disc_integral(a1, a2, R, 1.0 / nu) for a1, a2 in zip(r_inner, r_outer)])
    i_flux = np.array([_disc_integral(a1, a2, R, a + 1.0 / nu) for a1, a2 in zip(r_inner, r_outer)])
    phi = phi_c * i_phi / area
    i_v2 = np.array([_disc_integral(a1, a2, R, 2 * a + 1.0 / nu) for a1, a2 in zip(r_inner, r_outer)])
    J = rho * phi_c * V_c * i_flux / area
    v_arith = (1.0 + eps**2 / 3.0) * V_c * i_v2 / i_flux
    return {"phi": phi, "J": J, "V": J / (rho * phi), "v_arith": v_arith}
