"""Small synthetic inputs for the figure tests, with the schema of siloflow.datasets.

Two case Datasets (chi_f, R, seed, species, annulus, annulus_f) built from the paper's models:
W from Eq. 8 with phi_inf = 0.638, alpha = 8.524 (times a small seed-dependent factor), outlet
profiles V = sqrt(2 g R)(1 - (r/R)^2)^(1/2) and phi = phi_c (1 - (r/R)^2)^(1/4) with
Omega phi_c = Eq. 7, the bulk probe v_S = W / (rho phi_B pi R_S^2).  Two runs are NaN (no
steady flow).  ``fill_snapshot`` is a random non-overlapping slab of case B grains.
"""
from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

from siloflow import models

SPECIES = ("all", "fine", "coarse")
CASES = {
    "A": dict(rho=2400.0, r_f=1.0e-3, r_c=1.5e-3, silo_radius=0.015, chi_f=(0.0, 0.5, 1.0),
              R=(4.5e-3, 5.5e-3, 6.5e-3), phi_B=(0.60, 0.605, 0.61), nan=[(0.0, 4.5e-3, 1)]),
    "B": dict(rho=10000.0, r_f=5.0e-3, r_c=12.5e-3, silo_radius=0.15, chi_f=(0.0, 0.16, 1.0),
              R=(62.5e-3, 75e-3, 87.5e-3), phi_B=(0.60, 0.66, 0.61), nan=[(0.16, 62.5e-3, 2)]),
}
SEEDS = (1, 2)
OMEGA = float(models.omega(1.0, 4.0))


def _annuli(R, dr, n):
    """Annulus centres (NaN padded to n); the partial outer annulus at its mid radius."""
    k = int(math.ceil(R / dr - 1e-9))
    inner = np.arange(k) * dr
    outer = np.minimum(inner + dr, R)
    out = np.full(n, np.nan)
    out[:k] = 0.5 * (inner + outer)
    return out


def case_dataset(case: str) -> xr.Dataset:
    p = CASES[case]
    chis, Rs = np.array(p["chi_f"]), np.array(p["R"])
    n_ann = int(math.ceil(Rs.max() / p["r_f"] - 1e-9))
    shape = (chis.size, Rs.size, len(SEEDS))
    pshape = shape + (len(SPECIES), n_ann)
    sc = {k: np.full(shape, np.nan) for k in ("W", "W_err", "v_S", "v_S_err", "phi_B", "phi_B_err", "r_e",
                                             "R_prime", "rho", "silo_radius", "n_particles", "n_fine",
                                             "n_coarse", "steady_crossings", "clogged", "fine_number_fraction")}
    prof = {k: np.full(pshape, np.nan) for k in ("J", "phi", "V", "v_mean_arithmetic")}
    perr = {k: np.full(pshape, np.nan) for k in prof}
    counts = np.zeros(pshape, dtype=np.int64)
    r_center = np.full(shape + (n_ann,), np.nan)
    ff, ff_err, r_f_c = (np.full(shape + (n_ann,), np.nan) for _ in range(3))
    ff_n = np.zeros(shape + (n_ann,), dtype=np.int64)
    for i, chi in enumerate(chis):
        r_e = float(models.effective_radius(chi, p["r_f"], p["r_c"]))
        nf = chi / p["r_f"] ** 3
        nc = (1 - chi) / p["r_c"] ** 3
        number_fraction = nf / (nf + nc)
        for j, R in enumerate(Rs):
            for k, seed in enumerate(SEEDS):
                centres = _annuli(R, p["r_f"], n_ann)
                r_center[i, j, k] = centres
                r_f_c[i, j, k] = centres
                sc["r_e"][i, j, k], sc["R_prime"][i, j, k] = r_e, R / r_e
                sc["rho"][i, j, k], sc["silo_radius"][i, j, k] = p["rho"], p["silo_radius"]
                sc["n_particles"][i, j, k] = 2000
                sc["n_fine"][i, j, k] = round(2000 * number_fraction)
                sc["n_coarse"][i, j, k] = 2000 - sc["n_fine"][i, j, k]
                sc["fine_number_fraction"][i, j, k] = number_fraction
                steady = (float(chi), float(R), seed) not in [(float(a), float(b), c) for a, b, c in p["nan"]]
                sc["clogged"][i, j, k] = 0 if steady else 1
                sc["steady_crossings"][i, j, k] = 300 if steady else 12
                if not steady:
                    continue
                wobble = 1 + 0.01 * (seed - 1.5) + 0.005 * math.sin(7 * R / r_e)
                W = float(models.flow_rate_eq8(R / r_e, p["rho"], r_e)) * wobble
                phi_B = p["phi_B"][i] + 0.003 * (seed - 1.5)
                v_S = W / (p["rho"] * phi_B * math.pi * p["silo_radius"] ** 2)
                for name, val, rel in (("W", W, 0.01), ("v_S", v_S, 0.02), ("phi_B", phi_B, 0.005)):
                    sc[name][i, j, k], sc[name + "_err"][i, j, k] = val, rel * val
                phi_c = float(models.collapse_eq7(R / r_e)) * wobble / OMEGA
                ok = np.isfinite(centres)
                r = centres[ok]
                V = models.velocity_profile(r, R, 1.0 + 0.01 * (seed - 1.5), 0.5)
                phi = models.volume_fraction_profile(r, R, phi_c, 4.0)
                for s, share in enumerate((1.0, chi, 1.0 - chi)):
                    if share <= 0:
                        continue
                    ph = phi * share
                    vals = {"V": V, "phi": ph, "J": p["rho"] * ph * V, "v_mean_arithmetic": 1.02 * V}
                    for name, v in vals.items():
                        prof[name][i, j, k, s, ok] = v
                        perr[name][i, j, k, s, ok] = 0.02 * v + 1e-6
                    counts[i, j, k, s, ok] = 100
                wig = 0.02 * np.sin(3 * r / p["r_f"] + seed)
                frac = np.clip(number_fraction + (wig if 0 < chi < 1 else 0), 0, 1)
                ff[i, j, k, ok] = frac
                ff_err[i, j, k, ok] = np.sqrt(np.maximum(frac * (1 - frac), 0.01) / 200)
                ff_n[i, j, k, ok] = 200
    dims = ("chi_f", "R", "seed")
    data = {name: (dims, v) for name, v in sc.items()}
    for name in prof:
        data[name] = (dims + ("species", "annulus"), prof[name])
        data[name + "_err"] = (dims + ("species", "annulus"), perr[name])
    data["n_crossings"] = (dims + ("species", "annulus"), counts)
    data["r_center"] = (dims + ("annulus",), r_center)
    data["fine_fraction"] = (dims + ("annulus_f",), ff)
    data["fine_fraction_err"] = (dims + ("annulus_f",), ff_err)
    data["r_center_f"] = (dims + ("annulus_f",), r_f_c)
    data["n_crossings_f"] = (dims + ("annulus_f",), ff_n)
    ds = xr.Dataset(data, coords={"chi_f": chis, "R": Rs, "seed": list(SEEDS), "species": list(SPECIES)})
    ds.attrs.update(case=case, annulus_width_over_r_fine=1.0, r_fine_m=p["r_f"], r_coarse_m=p["r_c"],
                    density_kg_m3=p["rho"], runs=json.dumps([{"case": case}]))
    return ds


def datasets() -> dict:
    return {case: case_dataset(case) for case in CASES}


def fill_snapshot(seed: int = 3, n_try: int = 4000):
    """(positions (N, 3), radii, species, silo_radius) of a random non-overlapping slab of
    case B grains (|y| < 2 r_c) in a silo of radius 0.15 m, 0.12 m high."""
    rng = np.random.default_rng(seed)
    p = CASES["B"]
    Rs = p["silo_radius"]
    pos, rad, spc = [], [], []
    for _ in range(n_try):
        s = int(rng.random() < 0.5)
        r = p["r_c"] if s else p["r_f"]
        c = np.array([rng.uniform(-Rs + r, Rs - r), rng.uniform(-2 * p["r_c"], 2 * p["r_c"]), rng.uniform(r, 0.12)])
        if pos:
            P = np.asarray(pos)
            if np.any(np.linalg.norm(P - c, axis=1) < np.asarray(rad) + r):
                continue
        pos.append(c)
        rad.append(r)
        spc.append(s)
    return np.asarray(pos), np.asarray(rad), np.asarray(spc, dtype=np.int8), Rs
