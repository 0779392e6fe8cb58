"""Which effective grain size collapses the flow rates of mixtures best (Figs. 4 and 8)?

The paper scales a binary mixture with d_e = 2 (chi_f r_f + (1 - chi_f) r_c) (Eq. 4), the
mass-weighted mean radius, which for one grain density is the De Brouckere mean d_43; Benyamine
et al. (PRE 90, 032201, 2014) argue no single mixture size fits.  Side by side here, from the
moments M_k = n_f r_f^k + (1 - n_f) r_c^k of the number distribution (n_f the fine number
fraction; SI units, radii [m]):

* d_10 = M_1 / M_0, the number mean;      * d_20 = M_2^(1/2), the surface mean;
* d_30 = M_3^(1/3), the volume mean;      * d_32 = M_3 / M_2, Sauter's mean, equal to the
  volume-weighted harmonic mean 1 / (chi_f / r_f + (1 - chi_f) / r_c);
* d_43 = M_4 / M_3 = chi_f r_f + (1 - chi_f) r_c, the paper's d_e.

For each, the runs are fitted with Eq. 7/8 (Omega phi_c against R' = R / r_x) and with
Beverloo (Eq. 3, d = 2 r_x, rho_B = rho phi_B); the collapse is the rms relative deviation
of the runs' W from the fitted master curve, with a bootstrap error (runs resampled with
replacement, ``n_boot`` times, a fixed generator seed).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd

from . import fits, models
from .plotting import SIM, figure_function, new_figure

#: name: (p, q) of d_pq = (M_p / M_q)^(1 / (p - q)); label
DEFINITIONS = {
    "d10": ((1, 0), "number mean $d_{10}$"),
    "d20": ((2, 0), "surface mean $d_{20}$"),
    "d30": ((3, 0), "volume mean $d_{30}$"),
    "d32": ((3, 2), "Sauter $d_{32}$ (= volume-weighted harmonic)"),
    "d43": ((4, 3), r"mass-weighted $d_{43}$ = paper's $d_e$"),
}
MODELS = ("eq8", "beverloo")


def effective_radius(definition: str, chi_f, r_fine: float, r_coarse: float):
    """Effective radius [m] of a binary mixture of one density by ``definition`` (DEFINITIONS)."""
    if definition not in DEFINITIONS:
        raise ValueError(f"effective-size definition {definition!r} is not known; allowed: {sorted(DEFINITIONS)}")
    (p, q), _ = DEFINITIONS[definition]
    chi = np.asarray(chi_f, dtype=float)
    a, b = chi / r_fine**3, (1 - chi) / r_coarse**3
    n_f = a / (a + b)

    def moment(k):
        return n_f * r_fine**k + (1 - n_f) * r_coarse**k
    return (moment(p) / moment(q)) ** (1.0 / (p - q))


def _deviations(model, s, r_x, g):
    """(relative deviations of W from the fitted model, fit) for the runs s with radii r_x."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if model == "eq8":
            om = models.omega_phi_c(s.W, s.rho, s.R, g)
            fit = fits.fit_collapse(s.R / r_x, om, om * s.W_err / s.W)
            pred = fit.curve(s.R / r_x)
            return np.asarray(om / pred - 1), fit
        fit = fits.fit_beverloo(2 * s.R, s.W, s.rho * s.phi_B, 2 * r_x, s.W_err, g=g)
        return np.asarray(s.W / fit.curve(2 * s.R) - 1), fit


def compare(per_run: pd.DataFrame, radii: dict, n_boot: int = 200, seed: int = 0, g: float = models.G) -> pd.DataFrame:
    """One row per (definition, model): rms relative deviation of W from the fitted master
    curve, its bootstrap error, the fitted parameters with errors, n_runs, n_boot (the
    resamples whose fit converged), and rms_minus_d43 with its paired bootstrap error (the
    same resamples for every definition: negative where a definition collapses better than
    the paper's d_e).  per_run: the fit stage's table (case, chi_f, R, W, W_err,
    rho, phi_B); radii: {case: (r_fine, r_coarse)} [m]."""
    runs = per_run[np.isfinite(per_run.W) & (per_run.W_err > 0) & np.isfinite(per_run.phi_B)].reset_index(drop=True)
    if len(runs) < 4:
        raise ValueError(f"{len(runs)} runs with a steady flow and a bulk probe: the comparison needs at least 4")
    missing = sorted(set(runs.case) - set(radii))
    if missing:
        raise ValueError(f"no grain radii for case(s) {missing}")
    rng = np.random.default_rng(seed)
    draws = [rng.integers(0, len(runs), len(runs)) for _ in range(n_boot)]
    rows, boots = [], {}
    for name in DEFINITIONS:
        r_x = np.array([effective_radius(name, c, *radii[k]) for k, c in zip(runs.case, runs.chi_f)])
        for model in MODELS:
            dev, fit = _deviations(model, runs, r_x, g)
            boot = np.full(n_boot, np.nan)
            for i, idx in enumerate(draws):
                try:
                    d, _ = _deviations(model, runs.iloc[idx].reset_index(drop=True), r_x[idx], g)
                except (ValueError, RuntimeError):
                    continue
                boot[i] = math.sqrt(np.mean(d**2))
            boots[name, model] = boot
            ok = np.isfinite(boot)
            row = dict(definition=name, model=model, rms=math.sqrt(np.mean(dev**2)),
                       rms_err=float(np.std(boot[ok], ddof=1)) if ok.sum() > 1 else math.nan,
                       n_runs=len(runs), n_boot=int(ok.sum()))
            for par in fit.names:
                row[par], row[par + "_err"] = fit.value(par), fit.error(par)
            rows.append(row)
    table = pd.DataFrame(rows)
    # paired against the paper's d_e: the same resamples for every definition, so that the
    # scatter common to all of them (the runs drawn) cancels in the difference
    ref = table.set_index(["definition", "model"]).rms
    table["rms_minus_d43"] = [r.rms - ref["d43", r.model] for r in table.itertuples()]
    diff_err = []
    for r in table.itertuples():
        d = boots[r.definition, r.model] - boots["d43", r.model]
        d = d[np.isfinite(d)]
        diff_err.append(float(np.std(d, ddof=1)) if d.size > 1 else math.nan)
    table["rms_minus_d43_err"] = diff_err
    return table


def to_constants(table: pd.DataFrame) -> dict:
    """The comparison as structured constants (siloflow.constants): quantity
    '{model}_rms_{definition}' and '{model}_{parameter}_{definition}', global."""
    from .constants import Constants
    out = Constants()
    for r in table.itertuples():
        label = DEFINITIONS[r.definition][1]
        what = "Eq. 8 (Omega phi_c against R / r_x)" if r.model == "eq8" else "Beverloo (Eq. 3, d = 2 r_x)"
        out.put(f"{r.model}_rms_{r.definition}", r.rms, r.rms_err, r.n_runs, "1",
                f"rms relative deviation of W from {what} with r_x the {label} (bootstrap error, {r.n_boot} resamples)")
        if r.definition != "d43":
            out.put(f"{r.model}_rms_{r.definition}_minus_d43", r.rms_minus_d43, r.rms_minus_d43_err, r.n_runs, "1",
                    f"rms deviation from {what} with r_x the {label} minus that with the paper's d_e "
                    "(paired bootstrap error; negative: a better collapse)")
        for par in (("phi_inf", "alpha") if r.model == "eq8" else ("C", "k")):
            out.put(f"{r.model}_{par}_{r.definition}", getattr(r, par), getattr(r, par + "_err"), r.n_runs, "1",
                    f"{par} of {what} with r_x the {label}")
    return dict(out)



@figure_function
def figure(table: pd.DataFrame):
    """The comparison: per model (Eq. 8, Beverloo) a panel of the rms deviation of W from the
    fitted master curve for each definition minus that with the paper's d_e (paired bootstrap
    errors; below zero: a better collapse), the rms of d_e itself in the title;
    figure(path, table) writes PDF and PNG (siloflow.figures conventions)."""
    fig = new_figure(11.0, 4.8)
    names = list(DEFINITIONS)
    x = np.arange(len(names))
    for i, (ax, model) in enumerate(zip(fig.subplots(1, len(MODELS)), MODELS)):
        t = table[table.model == model].set_index("definition").reindex(names)
        ax.errorbar(x, 100 * t.rms_minus_d43.values, 100 * np.nan_to_num(t.rms_minus_d43_err.values), ls="none",
                    marker="o", color="k", markersize=7)
        ax.axhline(0.0, color="0.5", ls="--", lw=1.2, label=rf"paper's $d_e$ ($d_{{43}}$): rms {100 * t.rms['d43']:.1f} %")
        ax.set_xticks(x, names)
        ax.set_xlabel("effective size (siloflow.effective_size.DEFINITIONS)")
        ax.set_ylabel(r"rms deviation of $W$ from the fit $-$ that with $d_e$ [%]")
        what = "Eq. 8 (Fig. 8)" if model == "eq8" else "Beverloo, Eq. 3 (Fig. 4)"
        ax.set_title(f"({'ab'[i]}) {what}: smallest {names[int(np.nanargmin(t.rms.values))]}")
        ax.legend(loc="best")
    fig.suptitle(f"Effective size of a mixture: which collapses the flow rates, {SIM}")
    return fig
