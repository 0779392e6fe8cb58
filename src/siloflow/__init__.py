"""siloflow: the workflow's library: the campaigns' run specs, and the analysis of silodem
crossing logs (estimators, datasets, fits, figures).

It plans runs and reads their files; it never steps the DEM engine (silodem does, one run
per job).  SI units throughout (m, s, kg).

Modules
-------
campaign        the default campaign's runs: config -> run and fill specs, run paths
configs         how config/config.yaml, --configfile and --config layer
studies         the sensitivity study's and the paper points' runs, the ten points' job priorities
schedule        the wall time of a set of jobs on N cores (Snakemake's greedy scheduler)
jobs            the log file of a workflow job
estimators      radial profiles J(r), phi(r), V(r), fine fraction, bulk probe means, with
                block-average standard errors, from plain numpy arrays of a crossing log
models          Beverloo (Eq. 3), r_e (Eq. 4), Eq. 6-8 of Madrid, Asencio & Maza (PRE 96, 022904),
                outlet profile shapes, Omega(gamma, nu) and PUBLISHED constants
fits            curve_fit wrappers returning a frozen FitResult with standard errors
datasets        run files -> one xarray Dataset per case
constants       every fitted constant of the paper from the case datasets
checks          constants against bands, the paper's qualitative claims and a seed reference
reference       a campaign's regression reference over seeds, the bands' false alarms
run_quantities  the quantities the studies compare, of one run file
sensitivity     the sensitivity study's levels against its base point
paper_points    the paper's ten points: per-run table, profiles, the comparison with the paper
effective_size  which effective grain size collapses the flow rates best
predict         flow-rate predictions (Eq. 8, Beverloo) from fitted or the paper's constants
plotting        the figures' styles, error bars and PDF + PNG saving
plot_data       what the figures read from datasets, constants and the per-run table
figures         one function per paper figure
overlays        the paper's ten points drawn over the figures
sensitivity_figure  the sensitivity study's figure
io              atomic writers of the analysis products
cli             the siloflow command
"""
from . import estimators, fits, models
from .fits import FitResult

#: Bumped by every change that alters analysis products (datasets, constants, figures); the
#: workflow passes it to those rules, so they rerun (Snakemake does not track imported code).
ANALYSIS_VERSION = 6   # 6: V(r)'s error holds for its count; annuli under 20 crossings not drawn or fitted

__all__ = ["estimators", "models", "fits", "FitResult", "ANALYSIS_VERSION"]
