"""siloflow: analysis of silodem crossing logs (estimators, models, fits).

Analysis only: nothing here runs the DEM engine.  SI units throughout (m, s, kg).

Modules
-------
estimators  radial profiles J(r), phi(r), V(r), fine fraction, bulk probe means, with
            block-average standard errors, from plain numpy arrays of a crossing log
models      Beverloo (Eq. 3), r_e (Eq. 4), Eq. 6-8 of Madrid, Asencio & Maza (PRE 96, 022904),
            outlet profile shapes, Omega(gamma, nu) and PUBLISHED constants
fits        curve_fit wrappers returning a frozen FitResult with standard errors
"""
from . import estimators, fits, models
from .fits import FitResult

__all__ = ["estimators", "models", "fits", "FitResult"]
