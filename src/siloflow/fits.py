"""Least-squares fits of the paper's models, each returning a frozen :class:`FitResult`.

Fits use scipy.optimize.curve_fit; where standard errors sigma of the data are given they are
taken as absolute (absolute_sigma=True), so the parameter errors do not depend on the scatter;
without sigma the covariance is scaled by chi2/dof (curve_fit's default).  Units follow
:mod:`siloflow.models` (SI).  Bad input (too few points, mismatched lengths, non-finite or
non-positive values where the model needs positive ones) raises ValueError.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np
from scipy.optimize import curve_fit

from . import models
from .models import G


@dataclass(frozen=True, eq=False)
class FitResult:
    """Result of one fit.

    names: parameter names; values, errors: best values and standard errors (same order);
    covariance: parameter covariance matrix; n_points: data points used; chi2_dof: chi^2 per
    degree of freedom (weighted by 1/sigma^2 where sigma was given, else plain residuals^2);
    model(x, *values, **constants) the fitted function; constants: fixed inputs of the model.
    """
    names: tuple
    values: np.ndarray
    errors: np.ndarray
    covariance: np.ndarray
    n_points: int
    chi2_dof: float
    model: Callable = field(repr=False)
    constants: Mapping = field(default_factory=dict, repr=False)
    absolute_sigma: bool = True

    def curve(self, x, **constants):
        """Fitted model at x (for plotting); keyword arguments override stored constants."""
        return self.model(np.asarray(x, dtype=float), *self.values, **{**self.constants, **constants})

    def value(self, name):
        """Best value of parameter ``name``."""
        return float(self.values[self.names.index(name)])

    def error(self, name):
        """Standard error of parameter ``name``."""
        return float(self.errors[self.names.index(name)])

    def as_dict(self):
        """{name: value, name + '_err': error, ..., 'n_points', 'chi2_dof'} as plain floats."""
        out = {}
        for n, v, e in zip(self.names, self.values, self.errors):
            out[n], out[n + "_err"] = float(v), float(e)
        out["n_points"], out["chi2_dof"] = self.n_points, self.chi2_dof
        return out


# ------------------------------------------------------------------------------- helpers
def _arrays(n_params, positive=(), **named):
    """Validate 1-D finite arrays of one length (None allowed for sigma); return float arrays."""
    out, lengths = {}, {}
    for name, a in named.items():
        if a is None:
            out[name] = None
            continue
        arr = np.atleast_1d(np.asarray(a, dtype=float))
        if arr.ndim != 1:
            raise ValueError(f"{name} must be 1-D, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} has non-finite values (drop NaN points, e.g. empty annuli, first)")
        out[name] = arr
        lengths[name] = arr.size
    if len(set(lengths.values())) > 1:
        raise ValueError(f"mismatched lengths: {lengths}")
    n = next(iter(lengths.values()))
    if n < n_params + 1:
        raise ValueError(f"too few points: {n} for {n_params} parameters (need at least {n_params + 1})")
    for name in positive:
        if out.get(name) is not None and np.any(out[name] <= 0):
            raise ValueError(f"{name} must be positive")
    if out.get("sigma") is not None and np.any(out["sigma"] <= 0):
        raise ValueError("sigma must be positive")
    return out


def _positive_scalar_or_array(name, value, n):
    arr = np.asarray(value, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.size != n):
        raise ValueError(f"{name} must be a scalar or have one value per point ({n}), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be positive and finite")
    return float(arr) if arr.ndim == 0 else arr


def _chi2_dof(resid, sigma, n_params):
    w = resid if sigma is None else resid / sigma
    dof = resid.size - n_params
    return float(np.sum(w**2) / dof) if dof > 0 else math.nan


def _fit(model, x, y, sigma, p0, names, constants=None, bounds=(-np.inf, np.inf)):
    constants = dict(constants or {})
    f = lambda xx, *p: model(xx, *p, **constants)  # noqa: E731
    try:
        popt, pcov = curve_fit(f, x, y, p0=p0, sigma=sigma, absolute_sigma=sigma is not None,
                               bounds=bounds, maxfev=20000)
    except RuntimeError as exc:
        raise ValueError(f"fit of {names} did not converge: {exc}") from None
    pcov = np.atleast_2d(pcov)
    return FitResult(names=tuple(names), values=np.asarray(popt, dtype=float),
                     errors=np.sqrt(np.diag(pcov)), covariance=pcov, n_points=int(x.size),
                     chi2_dof=_chi2_dof(y - f(x, *popt), sigma, len(names)), model=model,
                     constants=constants, absolute_sigma=sigma is not None)


def _weights(sigma, n):
    return np.ones(n) if sigma is None else 1.0 / sigma**2


# ------------------------------------------------------------------------------ Beverloo
def _beverloo_model(D, C, k, *, rho_B, d, g=G):
    return models.beverloo(D, C, k, rho_B, d, g)


def fit_beverloo(D, W, rho_B, d, sigma=None, g=G):
    """Fit Eq. 3, W = C rho_B sqrt(g) d^(5/2) (D/d - k)^(5/2), with C and k free.

    D orifice diameters [m], W flow rates [kg/s] (sigma their errors), rho_B bulk density
    [kg/m^3] and d effective grain diameter d_e [m], each a scalar or one value per point.
    Start values from the straight line (W / (rho_B sqrt(g) d^(5/2)))^(2/5) = C^(2/5) (D/d - k),
    then the nonlinear fit in W.  ``curve(D, d=..., rho_B=...)`` needs d and rho_B when they
    were given per point.
    """
    a = _arrays(2, positive=("D", "W"), D=D, W=W, sigma=sigma)
    D, W, sigma = a["D"], a["W"], a["sigma"]
    rho_B = _positive_scalar_or_array("rho_B", rho_B, D.size)
    d = _positive_scalar_or_array("d", d, D.size)
    x = D / d
    y = (W / (rho_B * math.sqrt(g) * np.asarray(d) ** 2.5)) ** 0.4
    # weights of y: dy/dW = 0.4 y / W
    wy = None if sigma is None else 1.0 / (0.4 * y * sigma / W) ** 2
    slope, intercept = np.polyfit(x, y, 1, w=None if wy is None else np.sqrt(wy))
    if slope <= 0:
        raise ValueError("W^(2/5) does not increase with D: cannot fit Beverloo")
    p0 = [slope**2.5, -intercept / slope]
    return _fit(_beverloo_model, D, W, sigma, p0, ("C", "k"), {"rho_B": rho_B, "d": d, "g": g})


# ---------------------------------------------------------------------------- saturation
def _saturation_model(x, phi_inf, alpha):
    return models.saturation(x, phi_inf, alpha)


def _fit_saturation(x, y, sigma, xname):
    a = _arrays(2, positive=(xname, "omega_phi_c"), **{xname: x}, omega_phi_c=y, sigma=sigma)
    x, y, sigma = a[xname], a["omega_phi_c"], a["sigma"]
    w = _weights(sigma, x.size)
    best = None
    for alpha in np.geomspace(x.min() / 50.0, x.max() * 50.0, 400):
        s = 1.0 - np.exp(-x / alpha)
        phi_inf = np.sum(w * s * y) / np.sum(w * s * s)
        chi2 = np.sum(w * (y - phi_inf * s) ** 2)
        if best is None or chi2 < best[0]:
            best = (chi2, phi_inf, alpha)
    return _fit(_saturation_model, x, y, sigma, [best[1], best[2]], ("phi_inf", "alpha"),
                bounds=([0.0, 0.0], [np.inf, np.inf]))


def fit_saturation(R, omega_phi_c, sigma=None):
    """Per-chi_f exponential saturation Omega phi_c(R) = phi_inf (1 - exp(-R/alpha)) (Fig. 7a).

    R orifice radii [m] (alpha comes out in m); omega_phi_c dimensionless (see
    :func:`siloflow.models.omega_phi_c`) with standard errors sigma.
    """
    return _fit_saturation(R, omega_phi_c, sigma, "R")


def fit_collapse(R_prime, omega_phi_c, sigma=None):
    """Eq. 7 on the collapsed data: Omega phi_c(R') = phi_inf (1 - exp(-R'/alpha)), R' = R/r_e.

    Published: phi_inf = 0.638, alpha = 8.524 (alpha in units of r_e).
    """
    return _fit_saturation(R_prime, omega_phi_c, sigma, "R_prime")


# ------------------------------------------------------------------------------ profiles
def _velocity_model(r, gamma, a, *, R, g=G):
    return models.velocity_profile(r, R, gamma, a, g)


def _velocity_model_fixed_a(r, gamma, *, R, a, g=G):
    return models.velocity_profile(r, R, gamma, a, g)


def _check_radii(r, R):
    R = float(R)
    if not (math.isfinite(R) and R > 0):
        raise ValueError(f"R must be positive and finite, got {R}")
    if np.any(r < 0) or np.any(r >= R):
        raise ValueError(f"radii must lie in [0, R) with R = {R} m")
    return R, np.log(1.0 - (r / R) ** 2)


def fit_velocity_profile(r, V, sigma=None, R=None, a=None, g=G):
    """Fit V(r) = sqrt(2 g gamma R) (1 - (r/R)^2)^a to an outlet velocity profile (Fig. 5).

    r annulus radii [m] in [0, R), V velocities [m/s] > 0 with errors sigma, R orifice radius
    [m].  Returns parameters (gamma, a), or (gamma,) with a held fixed when ``a`` is given
    (the paper's a = 1/2, needed for its Omega).  V_c = sqrt(2 g gamma R).
    """
    if R is None:
        raise ValueError("R (orifice radius, m) is required")
    arr = _arrays(1 if a is not None else 2, positive=("V",), r=r, V=V, sigma=sigma)
    r, V, sigma = arr["r"], arr["V"], arr["sigma"]
    R, logs = _check_radii(r, R)
    w = _weights(sigma, r.size) * V**2  # weights of log V
    if a is None:
        A = np.vstack([np.ones_like(logs), logs]).T * np.sqrt(w)[:, None]
        (logvc, a0), *_ = np.linalg.lstsq(A, np.log(V) * np.sqrt(w), rcond=None)
        a0 = a0 if a0 > 0.01 else 0.5
        gamma0 = math.exp(2 * logvc) / (2 * g * R)
        return _fit(_velocity_model, r, V, sigma, [gamma0, a0], ("gamma", "a"), {"R": R, "g": g},
                    bounds=([0.0, 0.0], [np.inf, np.inf]))
    logvc = np.sum(w * (np.log(V) - a * logs)) / np.sum(w)
    gamma0 = math.exp(2 * logvc) / (2 * g * R)
    return _fit(_velocity_model_fixed_a, r, V, sigma, [gamma0], ("gamma",),
                {"R": R, "a": float(a), "g": g}, bounds=([0.0], [np.inf]))


def _phi_model(r, phi_c, nu, *, R):
    return models.volume_fraction_profile(r, R, phi_c, nu)


def _phi_model_fixed_nu(r, phi_c, *, R, nu):
    return models.volume_fraction_profile(r, R, phi_c, nu)


def fit_volume_fraction_profile(r, phi, sigma=None, R=None, nu=None):
    """Fit phi(r) = phi_c (1 - (r/R)^2)^(1/nu) to an outlet volume-fraction profile (Fig. 6b).

    r annulus radii [m] in [0, R), phi > 0 with errors sigma, R orifice radius [m].  Returns
    parameters (phi_c, nu), or (phi_c,) with nu held fixed when ``nu`` is given.  nu is bounded
    to [0.25, 40] (beyond 40 the profile is flat within any realistic error).
    """
    if R is None:
        raise ValueError("R (orifice radius, m) is required")
    arr = _arrays(1 if nu is not None else 2, positive=("phi",), r=r, phi=phi, sigma=sigma)
    r, phi, sigma = arr["r"], arr["phi"], arr["sigma"]
    R, logs = _check_radii(r, R)
    w = _weights(sigma, r.size) * phi**2
    if nu is None:
        A = np.vstack([np.ones_like(logs), logs]).T * np.sqrt(w)[:, None]
        (logc, b), *_ = np.linalg.lstsq(A, np.log(phi) * np.sqrt(w), rcond=None)
        nu0 = min(max(1.0 / b, 0.3), 39.0) if b > 0.02 else 4.0
        return _fit(_phi_model, r, phi, sigma, [math.exp(logc), nu0], ("phi_c", "nu"), {"R": R},
                    bounds=([0.0, 0.25], [np.inf, 40.0]))
    logc = np.sum(w * (np.log(phi) - logs / nu)) / np.sum(w)
    return _fit(_phi_model_fixed_nu, r, phi, sigma, [math.exp(logc)], ("phi_c",),
                {"R": R, "nu": float(nu)}, bounds=([0.0], [np.inf]))


def omega_from_fit(gamma, nu, gamma_err=0.0, nu_err=0.0, cov_gamma_nu=0.0):
    """Omega = sqrt(2 gamma) / ((2 + nu)/(2 nu) + 1) and its propagated standard error.

    gamma, nu: values, or FitResults of :func:`fit_velocity_profile` and
    :func:`fit_volume_fraction_profile` (their errors are then used; the two fits are taken as
    independent).  First-order propagation: dOmega/dgamma = Omega / (2 gamma),
    dOmega/dnu = Omega / (nu^2 (1/nu + 3/2)).  Returns (Omega, Omega_err).
    """
    if isinstance(gamma, FitResult):
        gamma, gamma_err = gamma.value("gamma"), gamma.error("gamma")
    if isinstance(nu, FitResult):
        nu, nu_err = nu.value("nu"), nu.error("nu")
    gamma, nu = float(gamma), float(nu)
    if not (gamma > 0 and nu > 0):
        raise ValueError(f"gamma and nu must be positive, got gamma={gamma}, nu={nu}")
    om = float(models.omega(gamma, nu))
    dg = om / (2.0 * gamma)
    dn = om / (nu**2 * (1.0 / nu + 1.5))
    var = dg**2 * gamma_err**2 + dn**2 * nu_err**2 + 2.0 * dg * dn * cov_gamma_nu
    return om, math.sqrt(max(var, 0.0))


# ------------------------------------------------------------------------------- bulk
def _bulk_model(v_S, phi_B, *, rho, R_S):
    return rho * phi_B * math.pi * R_S**2 * v_S


def fit_bulk_volume_fraction(v_S, W, sigma_W=None, rho=None, R_S=None):
    """phi_B from the slope of W against v_S through the origin: W = rho phi_B pi R_S^2 v_S (Fig. 3a).

    v_S free-surface (or bulk-slab) downward speeds [m/s], W flow rates [kg/s] with errors
    sigma_W, rho grain density [kg/m^3], R_S silo radius [m].  Weighted least squares (closed
    form); errors of v_S are neglected.
    """
    if rho is None or R_S is None:
        raise ValueError("rho (kg/m^3) and R_S (silo radius, m) are required")
    for name, val in (("rho", rho), ("R_S", R_S)):
        if not (math.isfinite(val) and val > 0):
            raise ValueError(f"{name} must be positive and finite, got {val}")
    arr = _arrays(1, positive=("v_S",), v_S=v_S, W=W, sigma=sigma_W)
    x, y, sigma = arr["v_S"], arr["W"], arr["sigma"]
    scale = rho * math.pi * R_S**2
    w = _weights(sigma, x.size)
    sxx = np.sum(w * x * x)
    slope = np.sum(w * x * y) / sxx
    resid = y - slope * x
    chi2_dof = _chi2_dof(resid, sigma, 1)
    var = 1.0 / sxx if sigma is not None else chi2_dof / sxx
    phi_B = slope / scale
    err = math.sqrt(var) / scale
    return FitResult(names=("phi_B",), values=np.array([phi_B]), errors=np.array([err]),
                     covariance=np.array([[err**2]]), n_points=int(x.size), chi2_dof=chi2_dof,
                     model=_bulk_model, constants={"rho": float(rho), "R_S": float(R_S)},
                     absolute_sigma=sigma is not None)
