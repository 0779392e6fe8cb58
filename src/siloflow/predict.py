"""Flow-rate predictions for a mixture and an orifice from fitted (or the paper's) constants.

Eq. 8 (Madrid, Asencio & Maza 2017): W = rho pi sqrt(g) phi_inf (1 - exp(-R'/alpha)) r_e^(5/2)
R'^(5/2), R' = R / r_e, r_e = chi_f r_f + (1 - chi_f) r_c (Eq. 4).  Beverloo (Eq. 3):
W = C rho phi_B sqrt(g) d_e^(5/2) (D/d_e - k)^(5/2), D = 2 R, d_e = 2 r_e.  Errors are
propagated to first order from the fit covariance (the constants' errors and the correlation
of the two fitted parameters, constants ``phi_inf_alpha_correlation`` and
``beverloo_C_k_correlation``); the paper states no errors, so a prediction from its constants
has none.  A prediction outside the range of R' the constants were fitted on carries a warning.
SI units: radii [m], density [kg/m^3], W [kg/s].
"""
from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from . import models

#: R' = R / r_e of the paper's experiments, which Eq. 7 was fitted to: R = 6.5-19.5 mm with
#: r_c = 1.5 mm and r_f = 1.0 mm (Fig. 1(b)): 6.5 / 1.5 to 19.5 / 1.0.
PAPER_R_PRIME_RANGE = (6.5 / 1.5, 19.5 / 1.0)


class PredictError(ValueError):
    """Bad input to a prediction (names the quantity, its value and what is allowed)."""


def check_mixture(r_fine, r_coarse, density, chi_f, orifice_radius) -> float:
    """Validate the inputs; returns r_e [m].  Raises PredictError naming the bad one."""
    for name, v in (("r_fine", r_fine), ("r_coarse", r_coarse), ("density", density),
                    ("orifice_radius", orifice_radius)):
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise PredictError(f"{name} = {v!r} must be a finite number > 0")
    if r_fine > r_coarse:
        raise PredictError(f"r_fine = {r_fine} m must not exceed r_coarse = {r_coarse} m")
    if isinstance(chi_f, bool) or not (isinstance(chi_f, (int, float)) and 0 <= chi_f <= 1):
        raise PredictError(f"chi_f = {chi_f!r} (fine mass fraction) must lie in [0, 1]")
    if orifice_radius <= r_fine:
        raise PredictError(f"orifice_radius = {orifice_radius} m must be larger than r_fine = {r_fine} m: "
                           "no grain passes a narrower orifice")
    return float(models.effective_radius(chi_f, r_fine, r_coarse))


def load_constants(source) -> tuple[dict, str]:
    """({name: constant}, description) from a results folder (its constants/constants.json)
    or a constants.json file."""
    path = pathlib.Path(source)
    if path.is_dir():
        path = path / "constants" / "constants.json"
    if not path.is_file():
        raise PredictError(f"constants file {path} not found (give a results folder or a constants.json)")
    try:
        constants = json.loads(path.read_text())["constants"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise PredictError(f"{path} is not a constants.json written by the fit rule: {exc}") from None
    return constants, str(path)


def _get(constants, name, where):
    c = constants.get(name)
    if c is None or c.get("value") is None or not math.isfinite(float(c["value"])):
        raise PredictError(f"{where} has no finite constant {name!r}")
    e = c.get("error")
    return float(c["value"]), float(e) if e is not None and math.isfinite(float(e)) else math.nan


def _propagate(grad, errors, rho_ab) -> float:
    """First-order error of f with gradient ``grad`` over two parameters with ``errors`` and
    correlation ``rho_ab``; NaN when the errors are unknown."""
    ea, eb = errors
    if not (math.isfinite(ea) and math.isfinite(eb)):
        return math.nan
    rho_ab = rho_ab if math.isfinite(rho_ab) else 0.0
    var = (grad[0] * ea) ** 2 + (grad[1] * eb) ** 2 + 2 * rho_ab * grad[0] * grad[1] * ea * eb
    return math.sqrt(max(var, 0.0))


def _range_warning(R_prime, low, high, what) -> list:
    if low <= R_prime <= high:
        return []
    return [f"R' = R / r_e = {R_prime:.3g} lies outside the range {low:.3g}-{high:.3g} of R' {what}: "
            "the prediction is an extrapolation"]


def predict_eq8(r_fine, r_coarse, density, chi_f, orifice_radius, constants=None, where="the paper",
                g=models.G) -> dict:
    """W of Eq. 8 with phi_inf, alpha from ``constants`` (None: the paper's).  Returns a dict:
    W, W_err [kg/s] (the error of the fitted curve; NaN for the paper's), R_prime, r_e,
    phi_inf, alpha, run_scatter (the rms relative deviation of the fitted runs from the curve,
    eq8_rms_deviation: how far one run falls from it; NaN for the paper's), warnings (list)."""
    r_e = check_mixture(r_fine, r_coarse, density, chi_f, orifice_radius)
    x = orifice_radius / r_e
    if constants is None:
        (p, pe), (a, ae), corr = (models.PUBLISHED["phi_inf"], math.nan), (models.PUBLISHED["alpha"], math.nan), 0.0
        rng, what = PAPER_R_PRIME_RANGE, "of the paper's experiments"
    else:
        (p, pe), (a, ae) = _get(constants, "phi_inf", where), _get(constants, "alpha", where)
        corr = _get(constants, "phi_inf_alpha_correlation", where)[0]
        rng = (_get(constants, "R_prime_min", where)[0], _get(constants, "R_prime_max", where)[0])
        what = f"fitted in {where}"
    W = float(models.flow_rate_eq8(x, density, r_e, p, a, g))
    c_prime = float(models.c_prime(density, r_e, 1.0, g))
    grad = (W / p, -c_prime * p * x**2.5 * math.exp(-x / a) * x / a**2)
    scatter = math.nan if constants is None else _get(constants, "eq8_rms_deviation", where)[0]
    return dict(model="eq8", W=W, W_err=_propagate(grad, (pe, ae), corr), R_prime=x, r_e=r_e,
                phi_inf=p, alpha=a, run_scatter=scatter, warnings=_range_warning(x, *rng, what),
                error_note="the paper states no errors" if constants is None else "the constants have no errors")


def predict_beverloo(r_fine, r_coarse, density, chi_f, orifice_radius, constants, where, phi_B=None,
                     g=models.G) -> dict:
    """W of Beverloo's Eq. 3 with C, k from ``constants`` and rho_B = density phi_B (phi_B:
    given, else the constant phi_B_mean with its error).  Returns a dict like predict_eq8's
    plus C, k, phi_B; W = 0 (with a warning) where D/d_e <= k."""
    r_e = check_mixture(r_fine, r_coarse, density, chi_f, orifice_radius)
    if phi_B is not None and not (isinstance(phi_B, (int, float)) and 0 < phi_B < 1):
        raise PredictError(f"phi_B = {phi_B!r} (bulk volume fraction) must lie in (0, 1)")
    (C, Ce), (k, ke) = _get(constants, "beverloo_C", where), _get(constants, "beverloo_k", where)
    corr = _get(constants, "beverloo_C_k_correlation", where)[0]
    pb, pbe = (float(phi_B), 0.0) if phi_B is not None else _get(constants, "phi_B_mean", where)
    d, D = 2 * r_e, 2 * orifice_radius
    x = D / d - k
    W = float(models.beverloo(D, C, k, density * pb, d, g))
    warnings = _range_warning(orifice_radius / r_e, _get(constants, "R_prime_min", where)[0],
                              _get(constants, "R_prime_max", where)[0], f"fitted in {where}")
    if x <= 0:
        warnings.append(f"D / d_e = {D / d:.3g} is not above k = {k:.3g}: Beverloo's law gives no flow")
        err, note = math.nan, "no flow"
    else:
        grad = (W / C, -2.5 * C * density * pb * math.sqrt(g) * d**2.5 * x**1.5)
        err = math.hypot(_propagate(grad, (Ce, ke), corr), W * pbe / pb if math.isfinite(pbe) else math.nan)
        note = "the constants have no errors"
    return dict(model="beverloo", W=W, W_err=err, R_prime=orifice_radius / r_e, r_e=r_e, C=C, k=k, phi_B=pb,
                warnings=warnings, error_note=note)


def format_prediction(p: dict, where: str) -> str:
    """One line: 'W (model, constants of where) = value +- error kg/s at R' = ...'."""
    name = {"eq8": "Eq. 8", "beverloo": "Beverloo (Eq. 3)"}[p["model"]]
    err = f" +- {p['W_err']:.3g} kg/s" if np.isfinite(p["W_err"]) else f" kg/s (no error: {p['error_note']})"
    scatter = p.get("run_scatter", math.nan)
    runs = (f"; the fitted runs scatter about the curve by {100 * scatter:.1f} % rms"
            if np.isfinite(scatter) else "")
    return f"W ({name}, constants of {where}) = {p['W']:.4g}{err} at R' = R / r_e = {p['R_prime']:.4g}{runs}"
