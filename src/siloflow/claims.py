"""The claims of the paper, one small function each, and the evidence they are judged on.

A ``Column`` holds one body of evidence (the default campaign, or the ten points at the
paper's scale, or one seed of them): a per-run table with the same columns whatever its source
(siloflow.reproduction.runs_table), the fitted constants of siloflow.constants, the seed scatter to add where a
cell has a single seed, and the studies a row beyond the paper reads.  Each claim is a function
``Column -> Measurement | None`` registered in ``CLAIMS`` with its text, figure, the paper's
value and its rule (siloflow.verdicts); the same function judges every column, so a row's two
columns follow one rule.  ``reason`` functions say what measurement explains a "differs".

Per cell (case, chi_f, R) the seeds are averaged by siloflow.estimators.seed_mean (the larger
of the formal error and the seeds' scatter over sqrt(n)); a cell of one seed carries its block
error, W-derived quantities with the relative scatter of one run's W where the column has one
(the CI seed reference for the default campaign).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pandas as pd

from . import models
from .estimators import seed_mean, weighted_mean
from .verdicts import (AGREES, DIFFERS, MAX_PULL, NOT_RESOLVED, Outcome, bound_rule, different_rule, pair_level,
                       positive_rule, same_rule, value_rule, worst)

#: where a claim comes from: the paper's text and figures, or the project's own comparisons
PAPER, BEYOND = "paper", "beyond the paper"

#: per-run columns of a Column's table (value and _err each), and the run keys
RUN_KEYS = ("case", "chi_f", "R", "seed", "R_prime", "r_e")
RUN_VALUES = ("W", "w_eq8", "omega_phi_c", "vc", "a", "inv_nu", "phi_c", "phi_B", "fine_ratio",
              "vc_fine", "vc_coarse", "a_fine", "a_coarse")
#: the per-run quantities whose single-seed errors take the column's seed scatter of W
W_DERIVED = ("W", "w_eq8", "omega_phi_c")


@dataclass(frozen=True)
class Column:
    """One body of evidence.  name: 'campaign' or 'ten points'; runs: one row per run, RUN_KEYS
    and RUN_VALUES with their errors (siloflow.reproduction.runs_table); constants:
    siloflow.constants.fit_all's; w_scatter: relative SD of one run's W over seeds, added to a
    single-seed cell's W-derived errors (NaN: none); effective: the effective-size comparison
    (siloflow.effective_size.compare) or None; sensitivity: the sensitivity study's level
    table (reference/sensitivity/sensitivity.csv) or None; peers: the kit problem's flow rate
    in three codes (reference/peer_flow_rate/flow_rate.csv) or None; source: the file the
    column's numbers are read from, cited in the reasons."""
    name: str
    runs: pd.DataFrame
    constants: dict
    w_scatter: float = math.nan
    effective: pd.DataFrame | None = None
    sensitivity: pd.DataFrame | None = None
    peers: pd.DataFrame | None = None
    source: str = ""
    windows: pd.DataFrame | None = None

    @property
    def seeds(self) -> tuple:
        return tuple(sorted(int(s) for s in self.runs.seed.unique())) if len(self.runs) else ()

    def cells(self, q: str, case=None, chi=None) -> pd.DataFrame:
        """Per (case, chi_f, R): the seed mean of quantity ``q``, its error and the number of
        seeds (module doc), optionally of one case and of the chi_f for which ``chi`` is true."""
        t = self.runs
        if case is not None:
            t = t[t.case == case]
        if chi is not None:
            t = t[t.chi_f.map(chi)]
        rows = []
        for (c, x, R), g in t.groupby(["case", "chi_f", "R"]):
            m, e, n = seed_mean(g[q].to_numpy(float), g[q + "_err"].to_numpy(float))
            m, e, n = float(m), float(e), int(n)
            if n == 1 and q in W_DERIVED and np.isfinite(self.w_scatter):
                e = math.hypot(e, self.w_scatter * m)
            if n:
                rows.append(dict(case=c, chi_f=float(x), R=float(R), value=m, error=e, n=n))
        return pd.DataFrame(rows, columns=["case", "chi_f", "R", "value", "error", "n"])

    def constant(self, name):
        """(value, error) of a fitted constant, NaN where missing."""
        c = self.constants.get(name)
        if c is None or c.get("value") is None:
            return math.nan, math.nan
        err = c.get("error")
        return float(c["value"]), float(err) if err is not None else math.nan

    def constants_of(self, quantity, case):
        """{chi_f: (value, error)} of a per-chi_f constant of ``case``."""
        return {float(c["chi_f"]): (float(c["value"]), float(c["error"])) for c in self.constants.values()
                if c.get("quantity") == quantity and c.get("case") == case and c.get("chi_f") is not None}


@dataclass(frozen=True)
class Measurement:
    """A claim measured in one column: value and standard error (NaN where the claim has no
    single number), the cell's text, and the rule's outcome."""
    value: float
    error: float
    text: str
    outcome: Outcome


@dataclass(frozen=True)
class Claim:
    """One row of the reproduction table: key (stable identifier), claim, figure (the paper's
    figure or section), paper (its value or statement), rule (the rule and tolerance, as the
    table shows them), origin (PAPER or BEYOND), measure (Column -> Measurement | None) and
    reason ({column name: (Column, Measurement)} -> the text that explains a 'differs',
    naming the measurement it rests on)."""
    key: str
    claim: str
    figure: str
    paper: str
    rule: str
    origin: str
    measure: Callable = field(repr=False)
    reason: Callable = field(repr=False)

    @property
    def captions(self) -> tuple:
        """The report captions that show this row: 'fig2' for figure '2', 'fig5' for '5b'; the
        effective-size rows also under 'effective_size'."""
        out = [f"fig{''.join(ch for ch in f if ch.isdigit())}" for f in self.figure.split(",")
               if any(ch.isdigit() for ch in f)]
        return tuple(dict.fromkeys(out + (["effective_size"] if self.key.startswith("effective") else [])))


CLAIMS: list[Claim] = []


def claim(key, text, figure, paper, rule, origin=PAPER, *, reason):
    """Register the decorated measure function as the claim ``key`` (Claim's fields); every
    claim names the measurement that explains a 'differs' (``reason``)."""
    def register(fn):
        if any(c.key == key for c in CLAIMS):
            raise ValueError(f"claim {key!r} registered twice")
        CLAIMS.append(Claim(key, text, figure, paper, rule, origin, fn, reason))
        return fn
    return register


def _num(v, e=None, digits=3) -> str:
    if v is None or not np.isfinite(v):
        return "-"
    if e is None or not np.isfinite(e) or e <= 0:
        return f"{v:.{digits}g}"
    d = max(0, 1 - math.floor(math.log10(e)))
    return f"{v:.{d}f} +- {e:.{d}f}"


def _mean(cells: pd.DataFrame):
    """(mean, error) over cells by the seed_mean rule (runs differ more than their errors:
    the scatter counts)."""
    if not len(cells):
        return math.nan, math.nan
    m, e, _ = weighted_mean(cells.value, cells.error)
    return m, e


def _mm(R) -> str:
    return f"{1e3 * R:g} mm"


def _differing(cols) -> dict:
    """The columns of ``cols`` whose verdict is 'differs'."""
    return {name: cm for name, cm in cols.items() if cm[1].outcome.verdict == DIFFERS}


def _file(cols):
    """The files the differing columns read their runs from ('; ' between them)."""
    return "; ".join(dict.fromkeys(c.source for c, _ in _differing(cols).values() if c.source)) or "the runs"


# --------------------------------------------------------------------------- Fig. 2
#: the relative slope error dW/dchi_f / W above which a rise of W cannot be told from none:
#: half of the experiments' 20 % rise from chi_f = 0 to 1 (Sec. III A)
W_SLOPE_RESOLUTION = 0.1


def _slope(x, y, e):
    """Weighted straight-line slope of y(x) and its error, the larger of the formal one and the
    one scaled by the fit's chi^2 per degree of freedom."""
    x, y, e = (np.asarray(v, float) for v in (x, y, e))
    w = 1 / e**2
    xm = np.sum(w * x) / np.sum(w)
    sxx = np.sum(w * (x - xm) ** 2)
    slope = np.sum(w * (x - xm) * y) / sxx
    resid = y - (np.sum(w * y) / np.sum(w) + slope * (x - xm))
    chi2 = float(np.sum(w * resid**2) / max(x.size - 2, 1))
    return float(slope), float(math.sqrt(1 / sxx) * max(1.0, math.sqrt(chi2)))


def _w_rises_reason(cols):
    return ("at the row's orifice radius W falls from one chi_f to the next, or its slope is not positive beyond "
            "its errors: W of each run in " + _file(cols))


@claim("w_rises", "W rises with the fine fraction chi_f", "2", "qualitative (experiments, 20 % from chi_f = 0 to 1)",
       f"trend: slope dW/dchi_f / W > {MAX_PULL:g} sigma at every R and no step below -{MAX_PULL:g} sigma; "
       f"not resolved if the slope's error > {W_SLOPE_RESOLUTION:g}", reason=_w_rises_reason)
def w_rises(col: Column):
    cells = col.cells("W")
    outs, parts, slopes, steps_min = [], [], [], []
    for (case, R), g in cells.groupby(["case", "R"]):
        g = g.sort_values("chi_f")
        if len(g) < 3:
            continue
        mean = float(g.value.mean())
        s, se = _slope(g.chi_f, g.value / mean, g.error / mean)
        step = float(np.min(np.diff(g.value.values) / np.hypot(g.error.values[1:], g.error.values[:-1])))
        outs.append(worst([positive_rule(s, se, W_SLOPE_RESOLUTION),
                           Outcome(AGREES if step >= -MAX_PULL else DIFFERS, f"step {step:+.1f} sigma")]))
        parts.append(f"{case} {_mm(R)}: slope {s:+.2f} +- {se:.2f}, smallest step {step:+.1f} sigma")
        slopes.append((s / se, s, se))
        steps_min.append(step)
    if not outs:
        return None
    low = min(slopes)
    out = worst(outs, f"smallest slope {low[0]:+.1f} sigma, smallest step {min(steps_min):+.1f} sigma")
    return Measurement(low[1], low[2], "; ".join(parts), out)


#: the error of W(1) / W(0) above which it cannot be held to Eq. 8: a quarter of the 20 % rise
W_RATIO_RESOLUTION = 0.05


def _eq8_ratio(R, r_f, r_c):
    return float(models.flow_rate_eq8(R / r_f, 1.0, r_f) / models.flow_rate_eq8(R / r_c, 1.0, r_c))


@claim("w_ratio", "W(chi_f = 1) / W(chi_f = 0), case A", "2",
       "1.2 (experiments, R = 19.5 mm); Eq. 8 gives it at any R",
       f"value: against Eq. 8's ratio at the same R, pull <= {MAX_PULL:g}; not resolved if error > "
       f"{W_RATIO_RESOLUTION:g}",
       reason=lambda cols: "the fines' flow rate over the coarse grains' departs from Eq. 8's at the same orifice: "
                           "W at chi_f = 0 and 1 in " + _file(cols))
def w_ratio(col: Column):
    cells = col.cells("W", "A")
    both = cells[cells.chi_f.isin([0.0, 1.0])]
    Rs = sorted(R for R, g in both.groupby("R") if len(g) == 2)
    if not Rs:
        return None
    g = both[both.R == Rs[-1]].set_index("chi_f")
    r_c = float(col.runs[(col.runs.case == "A") & (col.runs.chi_f == 0)].r_e.iloc[0])
    r_f = float(col.runs[(col.runs.case == "A") & (col.runs.chi_f == 1)].r_e.iloc[0])
    ratio = g.value[1.0] / g.value[0.0]
    err = ratio * math.hypot(g.error[1.0] / g.value[1.0], g.error[0.0] / g.value[0.0])
    expect = _eq8_ratio(Rs[-1], r_f, r_c)
    out = value_rule(ratio, err, expect, 0.0, W_RATIO_RESOLUTION)
    return Measurement(ratio, err, f"{_num(ratio, err)} (R = {_mm(Rs[-1])}; Eq. 8: {expect:.3f})", out)


# --------------------------------------------------------------------------- Fig. 3b
#: the error of the difference of the phi_B ranges above which it is not resolved: the
#: experiments' spread of phi_B over chi_f in case A (Fig. 3b, about 0.01)
PHI_B_RESOLUTION = 0.01


def _phi_b_range(col, case):
    t = col.runs[col.runs.case == case]
    per = []
    for chi, g in t.groupby("chi_f"):
        m, e, n = weighted_mean(g.phi_B, g.phi_B_err)
        if n:
            per.append((m, e))
    if len(per) < 2:
        return math.nan, math.nan, ""
    lo, hi = min(per), max(per)
    return hi[0] - lo[0], math.hypot(hi[1], lo[1]), f"{lo[0]:.3f}-{hi[0]:.3f}"


@claim("phi_b_range", "phi_B changes little with chi_f in case A, over a larger range in case B", "3b",
       "qualitative", f"trend: range of B - range of A > {MAX_PULL:g} sigma; not resolved if its error > "
                      f"{PHI_B_RESOLUTION:g}",
       reason=lambda cols: "case B's bulk packing varies no more with chi_f than case A's: phi_B of each run in "
                           + _file(cols))
def phi_b_range(col: Column):
    (ra, ea, ta), (rb, eb, tb) = _phi_b_range(col, "A"), _phi_b_range(col, "B")
    d, de = rb - ra, math.hypot(ea, eb)
    out = positive_rule(d, de, PHI_B_RESOLUTION)
    if out is None:
        return None
    return Measurement(d, de, f"A {ta}, B {tb}; difference of ranges {_num(d, de)}", out)


# --------------------------------------------------------------------------- Fig. 4 and 8
def _collapse_scatter(col: Column):
    """Relative scatter of one run's W: the seeds' own where the column has two seeds or more
    (the cells' variances over seeds, relative, pooled: unbiased for few seeds, where a median
    of SDs is not), else the column's w_scatter."""
    if len(col.seeds) >= 2:
        var = [g.W.var(ddof=1) / g.W.mean() ** 2 for _, g in col.runs.groupby(["case", "chi_f", "R"]) if len(g) >= 2]
        return float(math.sqrt(np.mean(var))) if var else math.nan
    return col.w_scatter


#: a collapse holds when the runs' rms deviation from the fitted curve is at most this many
#: times one run's seed scatter
COLLAPSE_FACTOR = 2.0


def _collapse(rms, scatter, what):
    if not (np.isfinite(rms) and np.isfinite(scatter) and scatter > 0):
        return None
    out = bound_rule(rms / scatter, COLLAPSE_FACTOR, "rms / seed scatter ")
    return Measurement(rms / scatter, math.nan, f"rms {100 * rms:.1f} % (one run's seed scatter "
                                                 f"{100 * scatter:.1f} %){what}", out)


@claim("beverloo_collapse", "Beverloo's Eq. 3 with d = d_e describes every run (C, k fitted)", "4, 8",
       "qualitative (C and k fitted to the experiments, Fig. 4's legend)",
       f"collapse: rms deviation of the runs <= {COLLAPSE_FACTOR:g} x one run's seed scatter",
       reason=lambda cols: "the runs deviate from the fitted Beverloo line by more than a change of seed moves one "
                           "run: effective_size.csv, row d43 / beverloo")
def beverloo_collapse(col: Column):
    t = col.effective
    if t is None or not len(t):
        return None
    row = t[(t.model == "beverloo") & (t.definition == "d43")]
    if not len(row):
        return None
    C, k = col.constant("beverloo_C"), col.constant("beverloo_k")
    return _collapse(float(row.rms.iloc[0]), _collapse_scatter(col), f"; C = {_num(*C)}, k = {_num(*k)}")


# --------------------------------------------------------------------------- Fig. 5
#: the error above which the exponent a of V(r) is not resolved: a tenth of the paper's 1/2
A_RESOLUTION = 0.05
#: the error above which V_c / sqrt(2 g R) is not resolved: 5 %, where its values across the
#: cases and chi_f lie (Fig. 5b: within 1 %, 7 % for case B's pure coarse grains)
VC_RESOLUTION = 0.05
#: the paper's tolerance of "the same velocity" (Sec. III B: "differing by less than 1 %")
VC_TOLERANCE = 0.01


def _vc_reason(cols):
    return "V_c / sqrt(2 g R) = sqrt(gamma) differs from 1 beyond its errors: gamma of each run in " + _file(cols)


@claim("velocity_exponent", "exponent a of V(r) = V_c (1 - (r/R)^2)^a", "5", "1/2",
       f"value: pull <= {MAX_PULL:g} (mean over runs); not resolved if error > {A_RESOLUTION:g}",
       reason=lambda cols: "the profiles are steeper or flatter than 1/2 beyond the errors: a of each run in "
                           + _file(cols))
def velocity_exponent(col: Column):
    m, e = _mean(col.cells("a"))
    out = value_rule(m, e, 0.5, 0.0, A_RESOLUTION)
    return None if out is None else Measurement(m, e, _num(m, e), out)


@claim("centre_velocity", "centre velocity V_c / sqrt(2 g R)", "5b", "1",
       f"value: pull <= {MAX_PULL:g} (mean over runs); not resolved if error > {VC_RESOLUTION:g}", reason=_vc_reason)
def centre_velocity(col: Column):
    m, e = _mean(col.cells("vc"))
    out = value_rule(m, e, 1.0, 0.0, VC_RESOLUTION)
    return None if out is None else Measurement(m, e, _num(m, e), out)


def _vc_spread_reason(case):
    def reason(cols):
        out = []
        for name, (c, _) in _differing(cols).items():
            t = c.cells("vc", case, (lambda x: x > 0) if case == "B" else None)
            if len(t) >= 2:
                lo, hi = t.loc[t.value.idxmin()], t.loc[t.value.idxmax()]
                out.append(f"{name}: V_c / sqrt(2 g R) from {lo.value:.3f} +- {lo.error:.3f} (chi_f = {lo.chi_f:g}) "
                           f"to {hi.value:.3f} +- {hi.error:.3f} (chi_f = {hi.chi_f:g})")
        return ("the scaled centre velocity varies with chi_f by more than 1 % beyond its errors ("
                + "; ".join(out) + "; gamma of each run in " + _file(cols) + ")")
    return reason


def _vc_same(case):
    keep = (lambda x: x > 0) if case == "B" else None

    def measure(col: Column):
        cells = col.cells("vc", case, keep)
        groups = [(g.value.values, g.error.values) for _, g in cells.groupby("R")]
        out = same_rule(groups, VC_TOLERANCE, VC_TOLERANCE, relative=True)
        if out is None:
            return None
        v = cells.value
        spread = float((v.max() - v.min()) / v.mean())
        return Measurement(spread, math.nan, f"spread {100 * spread:.1f} % ({len(cells)} runs)", out)
    return measure


for _case, _what in (("A", ""), ("B", " (chi_f > 0)")):
    claim(f"vc_same_{_case}", f"V_c / sqrt(2 g R) the same for every chi_f, case {_case}{_what}", "5b",
          "< 1 % apart",
          f"same: largest pairwise pull beyond {100 * VC_TOLERANCE:g} % (per R) <= the level for the number of "
          f"pairs; not resolved if the median pair error > {100 * VC_TOLERANCE:g} %",
          reason=_vc_spread_reason(_case))(_vc_same(_case))
del _case, _what

#: case B's pure coarse grains' V_c / sqrt(2 g R) against the other chi_f's: the paper's 7 %,
#: its tolerance the 1 % within which the others agree, unresolved beyond half the effect
VC_B0_EXCESS, VC_B0_RESOLUTION = 0.07, 0.035


@claim("vc_b0", "V_c / sqrt(2 g R) of case B's pure coarse grains above the other chi_f", "5b", "+7 %",
       f"value: against +7 % +- {100 * VC_TOLERANCE:g} %, pull <= {MAX_PULL:g}; not resolved if error > "
       f"{100 * VC_B0_RESOLUTION:g} %",
       reason=lambda cols: "the pure coarse grains' scaled centre velocity stands no further from the other chi_f's "
                           "than the values of this row, not 7 % above them: gamma of each run in " + _file(cols))
def vc_b0(col: Column):
    cells = col.cells("vc", "B")
    vals = []
    for R, g in cells.groupby("R"):
        c0, rest = g[g.chi_f == 0], g[g.chi_f > 0]
        if not len(c0) or len(rest) < 1:
            continue
        m, e = _mean(rest)
        v0, e0 = float(c0.value.iloc[0]), float(c0.error.iloc[0])
        x = v0 / m - 1
        vals.append((x, (1 + x) * math.hypot(e0 / v0, e / m)))
    if not vals:
        return None
    x, e, _ = weighted_mean([v for v, _ in vals], [e for _, e in vals])
    out = value_rule(x, e, VC_B0_EXCESS, VC_TOLERANCE, VC_B0_RESOLUTION, ratio=False)
    return None if out is None else Measurement(x, e, f"{100 * x:+.1f} +- {100 * e:.1f} %", out)


@claim("species_profiles", "coarse and fine grains' V(r) indistinguishable at chi_f = 0.5, case A", "5a",
       "indistinguishable",
       f"same: V_c of the two species within {100 * VC_TOLERANCE:g} % and a equal, largest pull <= the level for "
       f"the number of pairs; not resolved if the median pair error > {100 * VC_TOLERANCE:g} % (V_c)",
       reason=lambda cols: "the species' profiles differ beyond their errors: the per-species fits gamma_fine, "
                           "gamma_coarse, a_fine, a_coarse of the constants at chi_f = 0.5")
def species_profiles(col: Column):
    t = col.runs[(col.runs.case == "A") & (col.runs.chi_f == 0.5)]
    if not len(t):
        return None
    vc, a, parts = [], [], []
    for R, g in t.groupby("R"):
        cell = {}
        for q in ("vc_fine", "vc_coarse", "a_fine", "a_coarse"):
            m, e, n = seed_mean(g[q].to_numpy(float), g[q + "_err"].to_numpy(float))
            cell[q] = (float(m), float(e))
        vc.append(([cell["vc_fine"][0], cell["vc_coarse"][0]], [cell["vc_fine"][1], cell["vc_coarse"][1]]))
        a.append(([cell["a_fine"][0], cell["a_coarse"][0]], [cell["a_fine"][1], cell["a_coarse"][1]]))
        parts.append(f"{_mm(R)}: V_c fine {_num(*cell['vc_fine'])}, coarse {_num(*cell['vc_coarse'])}; "
                     f"a fine {_num(*cell['a_fine'])}, coarse {_num(*cell['a_coarse'])}")
    o_vc = same_rule(vc, VC_TOLERANCE, VC_TOLERANCE, relative=True)
    o_a = same_rule(a, 0.0, A_RESOLUTION)
    if o_vc is None or o_a is None:
        return None
    out = worst([o_vc, o_a], f"V_c: {o_vc.statistic}; a: {o_a.statistic}")
    v = np.array([x for pair, _ in vc for x in pair])
    diff = float(v[0] / v[1] - 1) if v.size >= 2 else math.nan
    return Measurement(diff, math.nan, "; ".join(parts), out)


#: case B against case A: "no major influence" of inertia and size on the exit velocity
#: (conclusion b), held to the 1 % of Sec. III B
@claim("inertia_size", "inertia and size of the beads: no major influence on the exit velocity (case B against A)",
       "5b", "no major influence (conclusion b)",
       f"value: mean V_c / sqrt(2 g R) of case B (chi_f > 0) over case A's - 1 against 0 +- {100 * VC_TOLERANCE:g} %, "
       f"pull <= {MAX_PULL:g}; not resolved if error > {100 * VC_TOLERANCE:g} %",
       reason=lambda cols: "case B's heavier, larger grains leave the orifice at another scaled velocity than case "
                           "A's: gamma of each run in " + _file(cols))
def inertia_size(col: Column):
    (ma, ea), (mb, eb) = _mean(col.cells("vc", "A")), _mean(col.cells("vc", "B", lambda x: x > 0))
    if not (np.isfinite(ma) and np.isfinite(mb)):
        return None
    x = mb / ma - 1
    e = (1 + x) * math.hypot(ea / ma, eb / mb)
    out = value_rule(x, e, 0.0, VC_TOLERANCE, VC_TOLERANCE, ratio=False)
    return None if out is None else Measurement(x, e, f"B / A - 1 = {100 * x:+.1f} +- {100 * e:.1f} %", out)


# --------------------------------------------------------------------------- Fig. 6
#: the error of the outlet / bulk fine fraction above which uniformity is not resolved (2 %)
FINE_RESOLUTION = 0.02


def _fines_reason(cols):
    out = []
    for name, (c, _) in _differing(cols).items():
        t = c.cells("fine_ratio", "A", lambda x: 0 < x < 1)
        if len(t):
            out.append(f"{name}: {100 * (t.value.min() - 1):+.1f} to {100 * (t.value.max() - 1):+.1f} %")
    return ("the outlet carries a small excess of fines against the bulk in case A's mixtures ("
            + "; ".join(out) + "; the fine fraction per annulus in the datasets of " + _file(cols)
            + "), which the paper's 'nearly the same' does not quantify")


@claim("no_segregation", "no radial segregation: the outlet's fine fraction is the bulk's (case A)", "6a",
       "1 (nearly the same)", f"value: fine number fraction inside r = R - r_c over the bulk's, mean over the "
                              f"mixtures, pull <= {MAX_PULL:g}; not resolved if error > {FINE_RESOLUTION:g}",
       reason=_fines_reason)
def no_segregation(col: Column):
    m, e = _mean(col.cells("fine_ratio", "A", lambda x: 0 < x < 1))
    out = value_rule(m, e, 1.0, 0.0, FINE_RESOLUTION)
    return None if out is None else Measurement(m, e, f"{_num(m, e)} (outlet / bulk)", out)


#: the error above which 1/nu is not resolved: a quarter of the paper's 1/4
INV_NU_RESOLUTION = 0.0625


@claim("phi_exponent", "exponent 1/nu of phi(r) = phi_c (1 - (r/R)^2)^(1/nu), fitted inside r = R - r_c", "6b",
       "1/4", f"value: pull <= {MAX_PULL:g} (mean over runs); not resolved if error > {INV_NU_RESOLUTION:g}",
       reason=lambda cols: "1/nu differs from 1/4 beyond its errors: nu of each run in " + _file(cols))
def phi_exponent(col: Column):
    m, e = _mean(col.cells("inv_nu"))
    out = value_rule(m, e, 0.25, 0.0, INV_NU_RESOLUTION)
    if out is None:
        return None
    text = _num(m, e)
    w = col.windows
    if w is not None and len(w):
        per = w.groupby("window").apply(lambda t: weighted_mean(t.inv_nu, t.inv_nu_err)[0], include_groups=False)
        text += " (case A, by fit window: " + ", ".join(f"r < {k}: {per[k]:.2f}" for k in per.index if k != "edge") + ")"
    return Measurement(m, e, text, out)


def _shape_reason(cols):
    out = []
    for name, (c, _) in _differing(cols).items():
        t = c.cells("inv_nu", "A").sort_values("chi_f")
        if len(t):
            out.append(f"{name}: " + ", ".join(f"{v:.2f}" for v in t.groupby("chi_f").value.mean()))
    return ("1/nu of case A changes with chi_f beyond its errors (chi_f = 0 to 1: " + "; ".join(out)
            + "; nu of each run in " + _file(cols) + "): the shape of phi(r) depends on the mixture")


@claim("phi_shape", "shape of phi(r) almost not affected by chi_f (1/nu, case A)", "6b",
       "almost not affected (Sec. III B)",
       f"same: largest pairwise pull of 1/nu across chi_f (per R) <= the level for the number of pairs; not "
       f"resolved if the median pair error > {INV_NU_RESOLUTION:g}", reason=_shape_reason)
def phi_shape(col: Column):
    cells = col.cells("inv_nu", "A")
    out = same_rule([(g.value.values, g.error.values) for _, g in cells.groupby("R")], 0.0, INV_NU_RESOLUTION)
    if out is None:
        return None
    per = cells.groupby("chi_f").value.mean()
    return Measurement(float(per.max() - per.min()), math.nan,
                       "1/nu " + ", ".join(f"{v:.2f}" for v in per.values) + " (chi_f " +
                       ", ".join(f"{x:g}" for x in per.index) + ")", out)


#: the error of phi_c above which its dependence on chi_f is not resolved: 0.01 (at phi_c near
#: 0.5 a change of 0.01 moves W by 2 %)
PHI_C_RESOLUTION = 0.01


@claim("phi_c_depends", "phi_c depends on chi_f (case A)", "6b", "qualitative",
       f"different: largest pairwise pull of phi_c (nu = 4 fits) > the level for the number of pairs; not resolved "
       f"if the median pair error > {PHI_C_RESOLUTION:g}",
       reason=lambda cols: "phi_c varies across chi_f within its errors only: phi_c_nu4 of the constants")
def phi_c_depends(col: Column):
    per = col.constants_of("phi_c_nu4", "A")
    if len(per) < 2:
        return None
    vals = [per[x] for x in sorted(per)]
    out = different_rule([([v for v, _ in vals], [e for _, e in vals])], PHI_C_RESOLUTION)
    lo, hi = min(vals), max(vals)
    return Measurement(hi[0] - lo[0], math.hypot(hi[1], lo[1]), f"{lo[0]:.3f}-{hi[0]:.3f}", out)


# --------------------------------------------------------------------------- Fig. 7
#: the error of a per-chi_f saturation level above which its independence of chi_f is not
#: resolved: 0.05 (8 % of phi_inf)
SATURATION_RESOLUTION = 0.05


@claim("saturation_same", "Omega phi_c almost independent of chi_f for R -> infinity (per-chi_f saturation)", "7a",
       "almost independent", f"same: largest pairwise pull of the per-chi_f saturation phi_inf (per case) <= the "
                             f"level for the number of pairs; not resolved if the median pair error > "
                             f"{SATURATION_RESOLUTION:g}",
       reason=lambda cols: "the per-chi_f saturation levels differ beyond their errors: saturation_phi_inf of the "
                           "constants")
def saturation_same(col: Column):
    groups, parts = [], []
    for case in ("A", "B"):
        per = col.constants_of("saturation_phi_inf", case)
        if len(per) >= 2:
            groups.append(([per[x][0] for x in sorted(per)], [per[x][1] for x in sorted(per)]))
            parts.append(f"{case} " + ", ".join(f"{per[x][0]:.2f}" for x in sorted(per)))
    out = same_rule(groups, 0.0, SATURATION_RESOLUTION)
    return None if out is None else Measurement(math.nan, math.nan, "; ".join(parts), out)


#: the error of the fitted Eq. 7 curve (relative) above which it is not resolved: 5 %
EQ7_RESOLUTION = 0.05


def _eq7_curve(col: Column, n=61):
    """(R', fitted / paper - 1, its error) along the R' range of the column's runs, the error
    from the fit's covariance of phi_inf and alpha; None without the fit."""
    (p, pe), (a, ae) = col.constant("phi_inf"), col.constant("alpha")
    rho = col.constant("phi_inf_alpha_correlation")[0]
    lo, hi = col.constant("R_prime_min")[0], col.constant("R_prime_max")[0]
    if not all(np.isfinite(x) for x in (p, pe, a, ae, rho, lo, hi)):
        return None
    x = np.linspace(lo, hi, n)
    s = 1 - np.exp(-x / a)
    f = p * s
    df_dp, df_da = s, -p * x / a**2 * np.exp(-x / a)
    var = (df_dp * pe) ** 2 + (df_da * ae) ** 2 + 2 * rho * pe * ae * df_dp * df_da
    paper = models.collapse_eq7(x)
    return x, f / paper - 1, np.sqrt(np.maximum(var, 0)) / paper


#: the paper's own code: the row of reference/peer_flow_rate/flow_rate.csv that the level is
#: compared with
PAPER_CODE = "YADE"


def _level_reason(cols):
    """Why W lies below Eq. 8 with the paper's constants, from the measurements: the benchmark
    kit's silo in three codes (does the paper's own code, YADE, with the stated law, give the
    same W / Eq. 8 as this engine?) and the sensitivity study's grain friction."""
    parts = []
    peers = next((c.peers for c, _ in cols.values() if c.peers is not None), None)
    if peers is not None and len(peers):
        codes = ", ".join(f"{r.code} {r.W_over_eq8:.3f} +- {r.W_over_eq8_err:.3f}" for r in peers.itertuples())
        text = (f"on the benchmark kit's silo (monodisperse, R' = 7.5, the paper's contact law) W / Eq. 8 is {codes} "
                f"(reference/peer_flow_rate/flow_rate.csv)")
        own, ours = peers[peers.code == PAPER_CODE], peers[peers.code == "silodem"]
        if len(own) and len(ours):
            o, u = own.iloc[0], ours.iloc[0]
            pull = (o.W_over_eq8 - u.W_over_eq8) / math.hypot(o.W_over_eq8_err, u.W_over_eq8_err)
            below = (1 - o.W_over_eq8) / o.W_over_eq8_err
            if abs(pull) <= MAX_PULL and below > MAX_PULL:
                text += (f": the paper's own code with its stated law lies {100 * (1 - o.W_over_eq8):.0f} % below "
                         f"Eq. 8, as this engine does (difference {pull:+.1f} sigma), so the level belongs to the "
                         f"stated model, not to this engine")
            else:
                text += f": the paper's own code and this engine differ by {pull:+.1f} sigma"
        parts.append(text)
    sens = next((c.sensitivity for c, _ in cols.values() if c.sensitivity is not None), None)
    if sens is not None and len(sens):
        f = sens[sens.factor == "friction"]
        if len(f):
            r = f.iloc[int(np.argmax(f.W_rel.abs().values))]
            parts.append(f"of the choices around the paper's law the grain friction moves W most (mu = {r.level}: "
                         f"{100 * r.W_rel:+.0f} +- {100 * r.W_rel_err:.0f} %, reference/sensitivity/sensitivity.csv)")
    parts.append("the paper fitted Eq. 7's constants to its experiments and puts its own simulations below them "
                 "(Fig. 2 inset)")
    return "; ".join(parts)


@claim("eq7_curve", "Eq. 7 saturation Omega phi_c(R') with the fitted phi_inf, alpha against the paper's curve", "7b",
       "phi_inf = 0.638, alpha = 8.524 (fitted to the experiments)",
       f"value, joint: the fitted curve over the paper's, along the R' the runs cover, with the fit's covariance, "
       f"largest pull <= {MAX_PULL:g}; not resolved if its error > {100 * EQ7_RESOLUTION:g} %", reason=_level_reason)
def eq7_curve(col: Column):
    curve = _eq7_curve(col)
    if curve is None:
        return None
    x, dev, err = curve
    k = int(np.argmax(np.abs(dev) / err))
    out = value_rule(1 + dev[k], err[k], 1.0, 0.0, EQ7_RESOLUTION)
    (p, pe), (a, ae) = col.constant("phi_inf"), col.constant("alpha")
    return Measurement(1 + dev[k], err[k], f"phi_inf = {_num(p, pe)}, alpha = {_num(a, ae)}; fitted / paper "
                                           f"{1 + dev[k]:.3f} +- {err[k]:.3f} at R' = {x[k]:.1f} "
                                           f"(R' {x[0]:g}-{x[-1]:g})", out)


#: "alpha is around ten times the effective size": 10 +- 2 (the paper's own fit, 8.524, is
#: "around ten"); not resolved beyond an error of 1
ALPHA_AROUND, ALPHA_TOLERANCE, ALPHA_RESOLUTION = 10.0, 2.0, 1.0


@claim("alpha_ten", "alpha around ten times the effective size", "7b", "around ten (8.524 in its fit)",
       f"value: against {ALPHA_AROUND:g} +- {ALPHA_TOLERANCE:g}, pull <= {MAX_PULL:g}; not resolved if error > "
       f"{ALPHA_RESOLUTION:g}",
       reason=lambda cols: "alpha of the Eq. 7 fit lies outside 8-12 beyond its error: alpha of the constants")
def alpha_ten(col: Column):
    a, e = col.constant("alpha")
    out = value_rule(a, e, ALPHA_AROUND, ALPHA_TOLERANCE, ALPHA_RESOLUTION, ratio=False)
    return None if out is None else Measurement(a, e, _num(a, e), out)


# --------------------------------------------------------------------------- Fig. 8
#: the error of the mean W / Eq. 8 above which it is not resolved: 5 %
EQ8_RESOLUTION = 0.05


@claim("eq8_level", "W on Eq. 8 with the paper's phi_inf, alpha and r_e", "8",
       "1 (all results in good agreement with Eq. 8)",
       f"value: mean over runs, pull <= {MAX_PULL:g}; not resolved if error > {EQ8_RESOLUTION:g}",
       reason=_level_reason)
def eq8_level(col: Column):
    cells = col.cells("w_eq8")
    m, e = _mean(cells)
    out = value_rule(m, e, 1.0, 0.0, EQ8_RESOLUTION)
    if out is None:
        return None
    return Measurement(m, e, f"{_num(m, e)} (runs {cells.value.min():.2f}-{cells.value.max():.2f})", out)


@claim("eq8_collapse", "all mixtures collapse on one Eq. 8 curve with d_e (fitted phi_inf, alpha)", "8",
       "qualitative", f"collapse: rms deviation of the runs <= {COLLAPSE_FACTOR:g} x one run's seed scatter",
       reason=lambda cols: "the runs deviate from the fitted master curve by more than a change of seed moves one "
                           "run: eq8_rms_deviation of the constants")
def eq8_collapse(col: Column):
    return _collapse(col.constant("eq8_rms_deviation")[0], _collapse_scatter(col), "")


# --------------------------------------------------------------------------- beyond the paper
@claim("effective_size", "the mass-weighted mean radius r_e collapses the runs best of the mean sizes", "4, 8",
       "the paper uses r_e (Eq. 4) and shows the collapse; it compares no other mean",
       f"no other mean (d10 ... d32) collapses the runs better by > {MAX_PULL:g} sigma (paired bootstrap)", BEYOND,
       reason=lambda cols: "another mean size collapses the runs better than d_e: the rms_minus_d43 column of "
                           "effective_size.csv (d_32: the volume-weighted harmonic mean, Sauter's)")
def effective_size(col: Column):
    t = col.effective
    if t is None or not len(t):
        return None
    parts, outs = [], []
    for model, label in (("eq8", "Eq. 8"), ("beverloo", "Beverloo")):
        m = t[(t.model == model) & (t.definition != "d43")]
        if not len(m):
            continue
        best = m.loc[m.rms_minus_d43.idxmin()]
        pull = best.rms_minus_d43 / best.rms_minus_d43_err
        outs.append(Outcome(AGREES if pull >= -MAX_PULL else DIFFERS, f"{label} {best.definition} {pull:+.1f} sigma"))
        parts.append(f"{label}: best other {best.definition} {100 * best.rms_minus_d43:+.1f} +- "
                     f"{100 * best.rms_minus_d43_err:.1f} % rms")
    out = worst(outs)
    return None if out is None else Measurement(math.nan, math.nan, "; ".join(parts), out)


#: the sensitivity study's factors that the paper leaves open (its physics fixes the others:
#: grain friction, restitution), and the W error above which the study cannot tell
OPEN_CHOICES = ("fill_height", "silo_width", "fill_protocol", "reinsertion", "wall_friction", "tangential_cap",
                "contact_reading", "time_step", "polydispersity")
SENSITIVITY_RESOLUTION = 0.05


@claim("open_choices", "no choice the paper leaves open moves W beyond its errors (case A, chi_f = 0.5, R' = 10)",
       "2, 8", "the paper states no fill protocol, silo width, wall law or reading of its contact law",
       f"same: largest |W change| / error over the open choices' levels <= the level for their number; not "
       f"resolved if the median error > {100 * SENSITIVITY_RESOLUTION:g} %", BEYOND,
       reason=lambda cols: "a choice the paper leaves open moves W beyond its errors: the W_rel column of "
                           "reference/sensitivity/sensitivity.csv")
def open_choices(col: Column):
    t = col.sensitivity
    if t is None or not len(t):
        return None
    t = t[t.factor.isin(OPEN_CHOICES) & np.isfinite(t.W_rel) & (t.W_rel_err > 0)]
    if not len(t):
        return None
    pulls = (t.W_rel / t.W_rel_err).abs()
    k = int(np.argmax(pulls.values))
    level = pair_level(len(t))
    r = t.iloc[k]
    text = f"largest {pulls.iloc[k]:.1f} sigma of {level:.2f} ({len(t)} levels; {r.factor} = {r.level}: " \
           f"{100 * r.W_rel:+.1f} +- {100 * r.W_rel_err:.1f} %)"
    if pulls.iloc[k] > level:
        out = Outcome(DIFFERS, text)
    elif float(t.W_rel_err.median()) > SENSITIVITY_RESOLUTION:
        out = Outcome(NOT_RESOLVED, text)
    else:
        out = Outcome(AGREES, text)
    return Measurement(float(r.W_rel), float(r.W_rel_err), "sensitivity study: " + text, out)


#: the relative error of W above which the three codes' agreement is not resolved: 3 %
PEER_RESOLUTION = 0.03


@claim("peer_codes", "the engine's W on the benchmark kit's silo is LIGGGHTS's and YADE's (the paper's code)",
       "8", "the paper's simulations ran in YADE with the stated law",
       f"same: largest pairwise pull of the codes' W <= the level for the number of pairs; not resolved if the "
       f"median pair error > {100 * PEER_RESOLUTION:g} %", BEYOND,
       reason=lambda cols: "the codes' flow rates differ beyond their errors: reference/peer_flow_rate/flow_rate.csv")
def peer_codes(col: Column):
    t = col.peers
    if t is None or len(t) < 2:
        return None
    out = same_rule([(t.W_kg_s.values, t.W_err_kg_s.values)], 0.0, PEER_RESOLUTION, relative=True)
    text = "kit silo10k: " + ", ".join(f"{r.code} {_num(r.W_kg_s, r.W_err_kg_s)} kg/s" for r in t.itertuples())
    return None if out is None else Measurement(math.nan, math.nan, text, out)


__all__ = ["PAPER", "BEYOND", "RUN_KEYS", "RUN_VALUES", "W_DERIVED", "Column", "Measurement", "Claim", "CLAIMS",
           "claim"]
