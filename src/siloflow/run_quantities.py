"""The quantities of one run file that the studies compare (the sensitivity study's levels,
the paper's ten points): W, Omega phi_c = W / (rho pi sqrt(g) R^(5/2)), phi_c and the exponent
1/nu of phi(r) (fitted inside r = R - r_c, as the constants), V_c / sqrt(2 g R) = sqrt(gamma)
and the exponent a of V(r), phi_B (bulk slab probe in the steady window), the fine number
fraction of the crossings inside r = R - r_c over the bulk's, W over Eq. 8 with the paper's
constants; each with its standard error."""
from __future__ import annotations

import json
import math

import numpy as np
import xarray as xr

from . import models
from .constants import profile_fit
from .datasets import case_dataset, grain_radii, inside_coarse_free_edge

#: name: (label, units), in the figure's panel order
QUANTITIES = {
    "W": ("W", "kg s-1"),
    "omega_phi_c": ("Omega phi_c", "1"),
    "phi_c": ("phi_c", "1"),
    "vc_scaled": ("V_c / sqrt(2 g R)", "1"),
    "velocity_exponent": ("a of V(r)", "1"),
    "phi_exponent": ("1/nu of phi(r)", "1"),
    "phi_B": ("phi_B", "1"),
    "fine_fraction_ratio": ("outlet / bulk fine fraction", "1"),
}
EXTRA = {
    "W_over_eq8": ("W / Eq. 8 (paper's phi_inf, alpha)", "1"),
}


def run_quantities(path, dr_fraction: float = 1.0, blocks: int = 10) -> dict:
    """{name: (value, error)} of one run file for QUANTITIES and EXTRA, plus 'meta': spec
    values, grain count, status, fill packing, wall time (NaN where the run had no steady
    flow or a profile fit failed)."""
    with xr.open_dataset(path) as raw:
        attrs = dict(raw.attrs)
    ds = case_dataset([path], "run", dr_fraction, blocks)
    run = ds.isel(chi_f=0, R=0, seed=0)
    chi, R, rho = float(run.chi_f), float(run.R), float(run.rho)
    nan = (math.nan, math.nan)
    out = {k: nan for k in (*QUANTITIES, *EXTRA)}
    W, W_err = float(run.W), float(run.W_err)
    if np.isfinite(W):
        out["W"] = (W, W_err)
        om = float(models.omega_phi_c(W, rho, R))
        out["omega_phi_c"] = (om, om * W_err / W)
        eq8 = float(models.flow_rate_eq8(float(run.R_prime), rho, float(run.r_e)))
        out["W_over_eq8"] = (W / eq8, W_err / eq8)
        out["phi_B"] = (float(run.phi_B), float(run.phi_B_err))
        vfit, pfit = profile_fit(run, inside_coarse_free_edge(ds, run.r_center.values, chi, R))
        if vfit is not None:
            g, g_err = vfit.value("gamma"), vfit.error("gamma")
            out["vc_scaled"] = (math.sqrt(g), 0.5 * g_err / math.sqrt(g))
            out["velocity_exponent"] = (vfit.value("a"), vfit.error("a"))
            nu, nu_err = pfit.value("nu"), pfit.error("nu")
            out["phi_c"] = (pfit.value("phi_c"), pfit.error("phi_c"))
            out["phi_exponent"] = (1.0 / nu, nu_err / nu**2)
        out["fine_fraction_ratio"] = fine_fraction_ratio(ds, run, chi, R)
    spec = json.loads(ds.attrs["runs"])[0]
    out["meta"] = dict(status=attrs["status"], n_particles=int(attrs["n_particles"]),
                       r_e=float(run.r_e), R_prime=float(run.R_prime), rho=rho,
                       steady_crossings=int(attrs["steady_crossings"]),
                       fill_bulk_volume_fraction=float(attrs.get("fill_bulk_volume_fraction", math.nan)),
                       fill_protocol=attrs.get("fill_protocol", ""),
                       wall_clock_s=float(attrs["wall_clock_s"]) + float(attrs["fill_wall_clock_s"]),
                       git_revision=attrs["git_revision"], spec_yaml=spec["spec_yaml"])
    return out


def fine_fraction_ratio(ds, run, chi, R):
    """Fine number fraction of the steady crossings inside r = R - r_c, over the bulk's
    (1: no radial segregation at the outlet); binomial error.  NaN for one species."""
    if not 0 < chi < 1:
        return math.nan, math.nan
    r_f, r_c = grain_radii(ds)
    centres, n = run.r_center_f.values, run.n_crossings_f.values
    inside = centres + 0.5 * r_f <= R - r_c + 1e-12
    total = float(np.sum(n[inside]))
    if total == 0:
        return math.nan, math.nan
    n_fine = float(np.nansum(run.fine_fraction.values[inside] * n[inside]))
    f = n_fine / total
    bulk = float(run.fine_number_fraction)
    return f / bulk, math.sqrt(f * (1 - f) / total) / bulk
