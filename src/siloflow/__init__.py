"""siloflow: analysis of silodem crossing logs (estimators, datasets, fits, figures).

Analysis only: nothing here runs the DEM engine.  SI units throughout (m, s, kg).

Modules
-------
estimators  radial profiles J(r), phi(r), V(r), fine fraction, bulk probe means, with
            block-average standard errors, from plain numpy arrays of a crossing log
models      Beverloo (Eq. 3), r_e (Eq. 4), Eq. 6-8 of Madrid, Asencio & Maza (PRE 96, 022904),
            outlet profile shapes, Omega(gamma, nu) and PUBLISHED constants
fits        curve_fit wrappers returning a frozen FitResult with standard errors
datasets    run files -> one xarray Dataset per case
constants   every fitted constant of the paper from the case datasets
checks      constants against bands and the paper's qualitative claims
figures     one function per paper figure
io          atomic writers of the analysis products
"""
from . import estimators, fits, models
from .fits import FitResult

#: Bumped by every change that alters analysis products (datasets, constants, figures); the
#: workflow passes it to those rules, so they rerun (Snakemake does not track imported code).
ANALYSIS_VERSION = 4   # 4: structured constants, provenance lines on the CSV tables

__all__ = ["estimators", "models", "fits", "FitResult", "ANALYSIS_VERSION"]
