"""Does the simulation reproduce the paper?  The reproduction table: one row per claim of
siloflow.claims, the default campaign's and the ten points' measurement of it beside the
paper's value, each judged by the claim's own rule (siloflow.verdicts) - the same rule in both
columns - with the verdict of each seed of the ten points, and, where a column differs, the
reason that names the measurement behind it.

``column_from_fits`` and ``column_from_datasets`` build a column's evidence (siloflow.claims.
Column) from fit outputs or case datasets; ``reproduction_frame`` makes the table;
``markdown_table`` writes its Markdown (the README's copy: the claims of the paper, then the
project's own comparisons beyond it).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from .claims import BEYOND, CLAIMS, PAPER, RUN_KEYS, RUN_VALUES, Column
from .constants import profile_fit
from .datasets import inside_coarse_free_edge
from .run_quantities import fine_fraction_ratio
from .verdicts import DIFFERS

#: the fit windows r < w R over which the exponent 1/nu of phi(r) is refitted (besides the
#: default inside r = R - r_c): how far the exponent depends on the window
NU_WINDOWS = (0.6, 0.8, 0.9)

#: the table's columns
COLUMNS = ("key", "claim", "origin", "figure", "paper", "rule", "campaign", "campaign_value", "campaign_error",
           "campaign_verdict", "points", "points_value", "points_error", "points_verdict", "points_seeds", "verdict",
           "reason")
#: the table's text columns (the others are numbers)
TEXT_COLUMNS = ("key", "claim", "origin", "figure", "paper", "rule", "campaign", "campaign_verdict", "points",
                "points_verdict", "points_seeds", "verdict", "reason")

CAMPAIGN, POINTS = "campaign", "ten points"


def phi_exponent_windows(ds, windows=NU_WINDOWS) -> pd.DataFrame:
    """1/nu of phi(r) fitted per (chi_f, R, seed) of a case dataset inside r = R - r_c (window
    'edge', the constants' rule) and, instead of it, inside r < w R for every w of ``windows``
    (annuli wholly inside): columns chi_f, R, seed, window, inv_nu, inv_nu_err."""
    rows = []
    hw = 0.5 * ds.attrs["annulus_width_over_r_fine"] * float(ds.attrs["r_fine_m"])
    for chi in ds.chi_f.values:
        for R in ds.R.values:
            for seed in ds.seed.values:
                run = ds.sel(chi_f=chi, R=R, seed=seed)
                if not np.isfinite(float(run.W)):
                    continue
                r = run.r_center.values
                masks = {"edge": inside_coarse_free_edge(ds, r, float(chi), float(R))}
                masks.update({f"{w:g} R": r + hw <= w * float(R) for w in windows})
                for name, inside in masks.items():
                    _, pfit = profile_fit(run, inside)
                    if pfit is None:
                        continue
                    nu, nu_err = pfit.value("nu"), pfit.error("nu")
                    rows.append(dict(chi_f=float(chi), R=float(R), seed=int(seed), window=name,
                                     inv_nu=1.0 / nu, inv_nu_err=nu_err / nu**2))
    return pd.DataFrame(rows, columns=["chi_f", "R", "seed", "window", "inv_nu", "inv_nu_err"])


def _sqrt(g, e):
    return (math.sqrt(g), 0.5 * e / math.sqrt(g)) if np.isfinite(g) and g > 0 else (math.nan, math.nan)


def runs_table(per_run: pd.DataFrame, profile_fits: dict, datasets: dict) -> pd.DataFrame:
    """The per-run table of a Column (RUN_KEYS, RUN_VALUES and their errors) from fit_all's
    per_run and profile fits and the case datasets: V_c / sqrt(2 g R) = sqrt(gamma), 1/nu,
    W over Eq. 8 with the paper's constants, the outlet's fine fraction over the bulk's
    (run_quantities.fine_fraction_ratio) and each species' V_c and a."""
    rows = []
    for p in per_run.itertuples():
        row = {k: getattr(p, k) for k in RUN_KEYS}
        row.update(W=p.W, W_err=p.W_err, omega_phi_c=p.omega_phi_c, omega_phi_c_err=p.omega_phi_c_err,
                   a=p.a, a_err=p.a_err, phi_c=p.phi_c, phi_c_err=p.phi_c_err, phi_B=p.phi_B, phi_B_err=p.phi_B_err)
        row["w_eq8"], row["w_eq8_err"] = p.W / p.W_eq8_published, p.W_err / p.W_eq8_published
        row["vc"], row["vc_err"] = _sqrt(p.gamma, p.gamma_err)
        row["inv_nu"], row["inv_nu_err"] = (1 / p.nu, p.nu_err / p.nu**2) if p.nu > 0 else (math.nan, math.nan)
        ds = datasets[p.case]
        run = ds.sel(chi_f=p.chi_f, R=p.R, seed=p.seed)
        row["fine_ratio"], row["fine_ratio_err"] = fine_fraction_ratio(ds, run, float(p.chi_f), float(p.R))
        pf = profile_fits[p.case].sel(chi_f=p.chi_f, R=p.R, seed=p.seed)
        for sp in ("fine", "coarse"):
            row[f"vc_{sp}"], row[f"vc_{sp}_err"] = _sqrt(float(pf[f"gamma_{sp}"]), float(pf[f"gamma_{sp}_err"]))
            row[f"a_{sp}"], row[f"a_{sp}_err"] = float(pf[f"a_{sp}"]), float(pf[f"a_{sp}_err"])
        rows.append(row)
    cols = list(RUN_KEYS) + [c for q in RUN_VALUES for c in (q, q + "_err")]
    return pd.DataFrame(rows, columns=cols)


def column_from_fits(name, constants, per_run, profile_fits, datasets, source="", w_scatter=math.nan,
                     **studies) -> Column:
    """A Column of the outputs of siloflow.constants.fit_all (constants, per_run, profile fits)
    and the case datasets they were fitted on; ``studies``: effective, sensitivity, peers."""
    per_run = per_run[np.isfinite(per_run.W)]
    windows = phi_exponent_windows(datasets["A"]) if "A" in datasets else None
    return Column(name, runs_table(per_run, profile_fits, datasets), constants, w_scatter, source=source,
                  windows=windows, **studies)


def column_from_datasets(name, datasets, source="", w_scatter=math.nan, **studies) -> Column:
    """A Column of case datasets fitted as the campaign's are (siloflow.constants.fit_all)."""
    import warnings

    from .constants import fit_all
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        constants, per_run, profile_fits = fit_all(datasets)
    return column_from_fits(name, constants, per_run, profile_fits, datasets, source, w_scatter, **studies)


def seed_columns(column: Column, datasets: dict) -> dict:
    """{seed: Column} of a column of several seeds, each fitted on its own seed; only the seeds
    that hold a run at every (case, chi_f, R) of the column (a seed still being run is left
    out of the per-seed verdicts, not judged on part of the points)."""
    cells = set(zip(column.runs.case, column.runs.chi_f, column.runs.R))
    out = {}
    for s in column.seeds:
        mine = column.runs[column.runs.seed == s]
        if set(zip(mine.case, mine.chi_f, mine.R)) != cells:
            continue
        one = column_from_datasets(column.name, {c: ds.sel(seed=[s]) for c, ds in datasets.items()}, column.source)
        out[s] = replace(one, effective=column.effective, sensitivity=column.sensitivity, peers=column.peers)
    return out


def _seed_summary(claim, seeds: dict) -> str:
    """'1 agrees, 2 differs' over the ten points' seeds ('' for fewer than two)."""
    if len(seeds) < 2:
        return ""
    parts = []
    for s, col in sorted(seeds.items()):
        m = claim.measure(col)
        parts.append(f"{s} {m.outcome.verdict if m is not None else '-'}")
    return ", ".join(parts)


def _verdict_text(name, m, seed_summary="") -> str:
    text = f"{name}: {m.outcome.verdict} ({m.outcome.statistic})"
    verdicts = {p.split(" ", 1)[1] for p in seed_summary.split(", ")} if seed_summary else set()
    if verdicts - {"-"}:
        text += f"; every seed {verdicts.pop()}" if len(verdicts) == 1 else f"; by seed: {seed_summary}"
    return text


def reproduction_frame(campaign: Column | None, points: Column | None, point_seeds: dict | None = None,
                       claims=None) -> pd.DataFrame:
    """One row per claim (COLUMNS, ``claims`` default siloflow.claims.CLAIMS): each column's
    text, value, error and verdict, the verdict of each of the ten points' seeds
    (``point_seeds``: {seed: Column}, from ``seed_columns``; None or one seed: none), the
    verdict text (the ten points first) and, where a column differs, the claim's reason."""
    rows = []
    for c in CLAIMS if claims is None else claims:
        got, row = {}, dict(key=c.key, claim=c.claim, origin=c.origin, figure=c.figure, paper=c.paper, rule=c.rule)
        for prefix, col in (("points", points), ("campaign", campaign)):
            m = None if col is None else c.measure(col)
            row.update({prefix: "-", f"{prefix}_value": math.nan, f"{prefix}_error": math.nan,
                        f"{prefix}_verdict": ""})
            if m is not None:
                got[col.name] = (col, m)
                row.update({prefix: m.text, f"{prefix}_value": m.value, f"{prefix}_error": m.error,
                            f"{prefix}_verdict": m.outcome.verdict})
        row["points_seeds"] = _seed_summary(c, point_seeds or {}) if POINTS in got else ""
        texts = [_verdict_text(name, m, row["points_seeds"] if name == POINTS else "") for name, (_, m) in got.items()]
        row["verdict"] = "; ".join(texts) if texts else "not measured"
        differs = any(m.outcome.verdict == DIFFERS for _, m in got.values())
        row["reason"] = c.reason(got) if differs else ""
        rows.append(row)
    return pd.DataFrame(rows, columns=list(COLUMNS))


def read_frame(path) -> pd.DataFrame:
    """A reproduction.csv read back: provenance lines skipped, empty text cells as ''.  Raises
    ValueError naming the missing columns of a CSV that is not a reproduction table."""
    head = pd.read_csv(path, comment="#", nrows=0)
    missing = [c for c in COLUMNS if c not in head.columns]
    if missing:
        raise ValueError(f"{path} is not a reproduction table (rule reproduction): it lacks the column(s) "
                         f"{', '.join(missing)}")
    return pd.read_csv(path, comment="#", dtype={c: str for c in TEXT_COLUMNS}, keep_default_na=False,
                       na_values={c: ["", "nan", "NaN"] for c in COLUMNS if c not in TEXT_COLUMNS})


def _cell(x) -> str:
    return str(x).replace("|", "/")


def markdown_table(frame: pd.DataFrame) -> str:
    """The README's reproduction tables: the claims of the paper, then the comparisons beyond
    it, each row with its rule; the reasons as numbered notes below both."""
    head = ["claim", "Fig.", "paper", "rule (tolerance)", "default campaign", "ten points", "verdict"]
    notes, blocks = [], []
    for origin, title in ((PAPER, ""), (BEYOND, "Beyond the paper (the project's own comparisons):")):
        part = frame[frame.origin == origin]
        if not len(part):
            continue
        lines = ([title, ""] if title else []) + ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in part.itertuples():
            verdict = r.verdict
            if r.reason:
                notes.append(r.reason)
                verdict += f" [{len(notes)}]"
            lines.append("| " + " | ".join(_cell(x) for x in (r.claim, r.figure, r.paper, r.rule, r.campaign,
                                                               r.points, verdict)) + " |")
        blocks.append("\n".join(lines) + "\n")
    text = "\n".join(blocks)
    if notes:
        text += "\n" + "".join(f"[{i}] {n}\n" for i, n in enumerate(notes, 1))
    return text


__all__ = ["NU_WINDOWS", "COLUMNS", "TEXT_COLUMNS", "CAMPAIGN", "POINTS", "phi_exponent_windows", "runs_table",
           "column_from_fits", "column_from_datasets", "seed_columns", "reproduction_frame", "read_frame",
           "markdown_table"]
