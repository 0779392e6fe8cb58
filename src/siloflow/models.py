"""Flow-rate and outlet-profile models of Madrid, Asencio & Maza, PRE 96, 022904 (2017).

SI units: lengths [m], densities [kg/m^3], g [m/s^2], W [kg/s].  All functions broadcast
over numpy arrays.

* Eq. 3 (Beverloo)   W = C rho_B sqrt(g) d^(5/2) (D/d - k)^(5/2), D = 2R, d = d_e = 2 r_e
* Eq. 4              r_e = chi_f r_f + (1 - chi_f) r_c  (chi_f the fine MASS fraction)
* profiles           V(r) = sqrt(2 g gamma R) (1 - (r/R)^2)^a,  phi(r) = phi_c (1 - (r/R)^2)^(1/nu)
* Eq. 6              W = rho pi sqrt(g) Omega phi_c R^(5/2)
                     Omega = sqrt(2 gamma) / ((2 + nu)/(2 nu) + 1)   (valid for a = 1/2)
* Eq. 7              Omega phi_c(R') = phi_inf (1 - exp(-R'/alpha)),  R' = R / r_e
* Eq. 8              W = C' (1 - exp(-(R/r_e)/alpha)) (R/r_e)^(5/2),  C' = rho pi sqrt(g) phi_inf r_e^(5/2)
* dimensionless      Omega phi_c = W / (rho pi sqrt(g) R^(5/2))
  (the paper's text prints R^(2/5), a misprint: Eq. 6 needs R^(5/2)).

Integrating rho phi(r) V(r) over the disc gives Eq. 6 with Omega = sqrt(2 gamma) / (a + 1/nu + 1)
for a general velocity exponent a; the paper's Omega is the a = 1/2 case (see ``omega_general``).
"""
from __future__ import annotations

import math

import numpy as np

G = 9.81  #: gravitational acceleration [m/s^2] (paper value)

#: Published constants: phi_inf and alpha of Eq. 7 (Fig. 7b), nu and the velocity exponent a
#: of the outlet profiles (Figs. 5, 6b), gamma of V_c = sqrt(2 g gamma R) (the line
#: sqrt(2 g R) of Fig. 5), the experiments' W(chi_f = 1) / W(chi_f = 0) (Fig. 2).  alpha is in
#: units of r_e (R' = R / r_e).
PUBLISHED = {"phi_inf": 0.638, "alpha": 8.524, "nu": 4.0, "velocity_exponent": 0.5, "gamma": 1.0,
             "W_ratio_fine_over_coarse": 1.2}


def effective_radius(chi_f, r_f, r_c):
    """Eq. 4: effective radius r_e = chi_f r_f + (1 - chi_f) r_c [m]; chi_f = fine mass fraction."""
    chi_f = np.asarray(chi_f, dtype=float)
    if np.any((chi_f < 0) | (chi_f > 1)):
        raise ValueError(f"chi_f must lie in [0, 1], got {chi_f}")
    return chi_f * r_f + (1.0 - chi_f) * r_c


def beverloo(D, C, k, rho_B, d, g=G):
    """Eq. 3: W = C rho_B sqrt(g) d^(5/2) (D/d - k)^(5/2) [kg/s].

    D orifice diameter [m], d grain (effective) diameter [m], rho_B bulk density [kg/m^3]
    (rho_B = rho phi_B).  Zero where D/d <= k.
    """
    x = np.clip(np.asarray(D, dtype=float) / d - k, 0.0, None)
    return C * rho_B * math.sqrt(g) * np.asarray(d, dtype=float) ** 2.5 * x**2.5


def omega(gamma, nu):
    """Paper's Omega = sqrt(2 gamma) / ((2 + nu)/(2 nu) + 1) [1] (velocity exponent 1/2)."""
    return np.sqrt(2.0 * np.asarray(gamma, dtype=float)) / ((2.0 + nu) / (2.0 * nu) + 1.0)


def omega_general(gamma, nu, a=0.5):
    """Omega for a velocity exponent a: sqrt(2 gamma) / (a + 1/nu + 1); equals omega() at a = 1/2."""
    return np.sqrt(2.0 * np.asarray(gamma, dtype=float)) / (a + 1.0 / np.asarray(nu, dtype=float) + 1.0)


def flow_rate_eq6(R, phi_c, gamma, nu, rho, g=G):
    """Eq. 6: W = rho pi sqrt(g) Omega(gamma, nu) phi_c R^(5/2) [kg/s]; R [m], rho [kg/m^3]."""
    return rho * math.pi * math.sqrt(g) * omega(gamma, nu) * phi_c * np.asarray(R, dtype=float) ** 2.5


def omega_phi_c(W, rho, R, g=G):
    """Dimensionless Omega phi_c = W / (rho pi sqrt(g) R^(5/2)); W [kg/s], rho [kg/m^3], R [m]."""
    return np.asarray(W, dtype=float) / (rho * math.pi * math.sqrt(g) * np.asarray(R, dtype=float) ** 2.5)


def saturation(x, phi_inf, alpha):
    """Exponential saturation phi_inf (1 - exp(-x/alpha)); x and alpha in the same units."""
    return phi_inf * (1.0 - np.exp(-np.asarray(x, dtype=float) / alpha))


def collapse_eq7(R_prime, phi_inf=PUBLISHED["phi_inf"], alpha=PUBLISHED["alpha"]):
    """Eq. 7: Omega phi_c(R') = phi_inf (1 - exp(-R'/alpha)), R' = R / r_e [1]."""
    return saturation(R_prime, phi_inf, alpha)


def c_prime(rho, r_e, phi_inf=PUBLISHED["phi_inf"], g=G):
    """C' = rho pi sqrt(g) phi_inf r_e^(5/2) [kg/s] of Eq. 8."""
    return rho * math.pi * math.sqrt(g) * phi_inf * np.asarray(r_e, dtype=float) ** 2.5


def flow_rate_eq8(R_over_re, rho, r_e, phi_inf=PUBLISHED["phi_inf"], alpha=PUBLISHED["alpha"], g=G):
    """Eq. 8: W = C' (1 - exp(-(R/r_e)/alpha)) (R/r_e)^(5/2) [kg/s]; rho [kg/m^3], r_e [m]."""
    x = np.asarray(R_over_re, dtype=float)
    return c_prime(rho, r_e, phi_inf, g) * (1.0 - np.exp(-x / alpha)) * x**2.5


def _shape(r, R):
    s = 1.0 - (np.asarray(r, dtype=float) / R) ** 2
    return np.clip(s, 0.0, None)


def velocity_profile(r, R, gamma, a=PUBLISHED["velocity_exponent"], g=G):
    """Outlet velocity V(r) = sqrt(2 g gamma R) (1 - (r/R)^2)^a [m/s]; r, R [m]; 0 for r >= R."""
    return np.sqrt(2.0 * g * gamma * R) * _shape(r, R) ** a


def volume_fraction_profile(r, R, phi_c, nu=PUBLISHED["nu"]):
    """Outlet volume fraction phi(r) = phi_c (1 - (r/R)^2)^(1/nu) [1]; r, R [m]; 0 for r >= R."""
    return phi_c * _shape(r, R) ** (1.0 / nu)
