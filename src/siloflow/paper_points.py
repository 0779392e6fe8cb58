"""The paper's own ten simulations at its scale (config/paper_points.yaml, docs/results.md:
"The paper's ten simulations"): per-run quantities, outlet-profile datasets and the point-by-point
comparison with the paper.

``point_frame`` gives one row per run: W and W over Eq. 8 with the paper's constants, Omega
phi_c, phi_c and 1/nu of phi(r), V_c / sqrt(2 g R) and the exponent a of V(r), phi_B, the
outlet's fine fraction over the bulk's (siloflow.run_quantities, the same estimators as
the constants), each with its standard error, plus the overlaps in the steady
window, grain count, fill height and wall times.  ``comparison_frame`` sets each claim of the
paper beside the measured value, run by run, and the ratio W(chi_f = 1) / W(chi_f = 0) per
case.  ``protocol_comparison`` compares two reductions of the same runs (``siloflow
compare-points``); ``markdown_table`` writes the README's point-by-point table (``siloflow
points-table``).
"""
from __future__ import annotations

import math
import pathlib
from typing import NamedTuple

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from .io import provenance_lines, read_table
from .models import PUBLISHED
from .run_quantities import EXTRA, QUANTITIES, run_quantities

#: the paper's simulation claims (Sec. III B): V_c / sqrt(2 g R) = 1 within 1 %, 7 % higher for
#: case B at chi_f = 0; V(r) exponent 1/2, phi(r) exponent 1/nu = 1/4; no radial segregation
#: (fine fraction at the outlet = bulk, Fig. 6a)
PAPER = {"vc_scaled": math.sqrt(PUBLISHED["gamma"]), "vc_scaled_B_chi0": 1.07,
         "velocity_exponent": PUBLISHED["velocity_exponent"], "phi_exponent": 1.0 / PUBLISHED["nu"],
         "fine_fraction_ratio": 1.0, "W_over_eq8": 1.0}


def steady_overlaps(run: xr.Dataset) -> dict:
    """Mean and largest overlap [m] over the probes of the steady window of a run file's
    dataset (pairs and walls), and the largest over the fine radius.  Probes taken right after
    a reinsertion read no contact (n_contacts = 0: moving grains rebuilds the neighbour list,
    whose overlaps stay zero until the next step) and are left out."""
    a = run.attrs
    t = run.probe_time.values
    steady = (t >= a["steady_start_s"]) & (t <= a["steady_end_s"]) if np.isfinite(a["steady_start_s"]) \
        else np.zeros(t.size, bool)
    steady &= run.n_contacts.values > 0
    mean = float(np.mean(run.overlap_mean.values[steady])) if steady.any() else math.nan
    big = float(np.max(run.overlap_max.values[steady])) if steady.any() else math.nan
    return {"overlap_mean_m": mean, "overlap_max_m": big, "overlap_max_over_r_fine": big / float(a["r_fine_m"])}


def fill_overlaps(path) -> dict:
    """Overlaps of a settled fill file (silodem fill): mean, 99th percentile and largest pair
    overlap over the smaller radius of the pair (contacts only), largest wall overlap over the
    grain's radius."""
    from silodem.checkpoint import load_state

    a = load_state(path, "fill").system.internal_arrays()
    r, d = a["radius"], a["pair_overlap"]
    touching = d > 0
    rel = d[touching] / np.minimum(r[a["pair_i"][touching]], r[a["pair_j"][touching]])
    w = a["wall_overlap"] / r[a["wall_particle"]]
    return {"fill_overlap_mean": float(rel.mean()) if rel.size else 0.0,
            "fill_overlap_p99": float(np.percentile(rel, 99)) if rel.size else 0.0,
            "fill_overlap_max": float(rel.max()) if rel.size else 0.0,
            "fill_wall_overlap_max": float(w.max()) if w.size else 0.0}


def point_frame(runs: list[dict], dr_fraction: float = 1.0, blocks: int = 10) -> pd.DataFrame:
    """One row per run.  runs: dicts of name, group, point, chi_f, seed, path
    (siloflow.studies.paper_points_table plus the run file) and optionally fill (the settled
    fill file, for its overlaps: ``fill_overlaps``), fill_benchmark,
    run_benchmark: Snakemake benchmark files of the fill and the run, whose wall and CPU
    seconds are reported (the run file's own fill time is 0 when the fill came from a file)."""
    rows = []
    for r in runs:
        q = run_quantities(r["path"], dr_fraction, blocks)
        with xr.open_dataset(r["path"]) as ds:
            a = dict(ds.attrs)
            t, down = ds.crossing_time.values, ds.direction.values < 0
            overlaps = steady_overlaps(ds)
        spec = yaml.safe_load(a["spec_yaml"])     # for k_n and the fill's insertion fraction only
        row = dict(name=r["name"], group=r["group"], point=r["point"], case=a["case"], chi_f=float(r["chi_f"]),
                   seed=int(r["seed"]), R=float(a["orifice_radius_m"]), silo_radius=float(a["silo_radius_m"]),
                   fill_height=float(a["fill_height_m"]), kn=float(spec["contact"]["kn"]),
                   r_e=q["meta"]["r_e"], R_prime=q["meta"]["R_prime"], rho=q["meta"]["rho"],
                   n_particles=int(a["n_particles"]), status=a["status"],
                   steady_start_s=float(a["steady_start_s"]), steady_end_s=float(a["steady_end_s"]),
                   dt_s=float(a["dt_s"]),
                   run_wall_clock_s=float(a["wall_clock_s"]),
                   transient_wall_clock_s=float(a.get("wall_clock_transient_s", math.nan)),
                   particle_steps_per_s=float(a["particle_steps_per_s"]),
                   fill_bulk_volume_fraction=float(a.get("fill_bulk_volume_fraction", math.nan)),
                   fill_insert_packing_fraction=float(a.get("fill_insert_packing_fraction",
                                                            spec["fill"]["insert_packing_fraction"])),
                   git_revision=a["git_revision"])
        for k in (*QUANTITIES, *EXTRA):
            row[k], row[k + "_err"] = q[k]
        row.update(overlaps)
        # counted from the crossing log: the crossing-rate rule opens the window in the past,
        # and runs made before its count was fixed left out the crossings logged between the
        # window's start and the chunk that opened it
        row["steady_crossings"] = int(np.sum(down & (t >= row["steady_start_s"]) & (t <= row["steady_end_s"])))
        if r.get("fill"):
            row.update(fill_overlaps(r["fill"]))
        for what in ("fill", "run"):
            if r.get(f"{what}_benchmark"):
                bench = pd.read_csv(r[f"{what}_benchmark"], sep="\t")
                row[f"{what}_job_wall_s"] = float(bench["s"].iloc[0])
                row[f"{what}_job_cpu_s"] = float(bench["cpu_time"].iloc[0])
        rows.append(row)
    return pd.DataFrame(rows)


def comparison_frame(points: pd.DataFrame) -> pd.DataFrame:
    """The paper's claims beside the measured values: one row per (run, quantity) with the
    paper's value, the measured value and error, and the pull (measured - paper) / error;
    then, per point group holding chi_f = 0 and 1 at one R, W(1) / W(0) (paper: 1.2 for the
    experiments at R = 19.5 mm, the value of case A; none for case B)."""
    rows = []
    for _, p in points.iterrows():
        for q in ("W_over_eq8", "vc_scaled", "velocity_exponent", "phi_exponent", "fine_fraction_ratio"):
            paper = PAPER[q]
            if q == "vc_scaled" and p.case == "B" and p.chi_f == 0:
                paper = PAPER["vc_scaled_B_chi0"]
            value, err = p[q], p[q + "_err"]
            if not np.isfinite(value):
                continue
            rows.append(dict(name=p["name"], group=p.group, case=p.case, chi_f=p.chi_f, R=p.R, quantity=q,
                             paper=paper, value=value, error=err,
                             pull=(value - paper) / err if err > 0 else math.nan))
    for group, g in points.groupby("group", sort=False):
        w0, w1 = g[g.chi_f == 0], g[g.chi_f == 1]
        if len(w0) and len(w1):
            a0, e0 = w0.W.mean(), math.sqrt(np.sum(w0.W_err**2)) / len(w0)
            a1, e1 = w1.W.mean(), math.sqrt(np.sum(w1.W_err**2)) / len(w1)
            ratio = a1 / a0
            rows.append(dict(name=f"{group}: W(chi_f=1)/W(chi_f=0)", group=group, case=str(g.case.iloc[0]),
                             chi_f=math.nan, R=float(g.R.iloc[0]), quantity="W_ratio_fine_over_coarse",
                             paper=PUBLISHED["W_ratio_fine_over_coarse"] if g.case.iloc[0] == "A" else math.nan,
                             value=ratio, error=ratio * math.hypot(e0 / a0, e1 / a1), pull=math.nan))
    return pd.DataFrame(rows)


#: the per-run quantities two reductions of the same points are compared on
COMPARED = ("W", "omega_phi_c", "vc_scaled", "velocity_exponent", "phi_exponent", "phi_B", "fine_fraction_ratio")


def protocol_comparison(points: pd.DataFrame, baseline: pd.DataFrame, groups=None) -> pd.DataFrame:
    """Two reductions of the same runs (e.g. a fill protocol against the one it replaces),
    run by run (matched by name) and quantity (COMPARED): both values with their standard
    errors, the difference and its pull (difference / combined error), and the relative
    difference (points / baseline - 1); then per quantity a row 'all' with the mean relative
    difference over the runs, its error and pull, and the chi^2 of the pulls over their
    number (about 1 when the two agree within their errors).  ``groups``: only the runs of
    these point groups (None: all)."""
    if groups is not None:
        points = points[points.group.isin(list(groups))]
    both = points.merge(baseline, on="name", suffixes=("", "_baseline"))
    if both.empty:
        raise ValueError("the two paper-points tables share no run name")
    rows = []
    for q in COMPARED:
        per = []
        for _, p in both.iterrows():
            a, ea, b, eb = p[q], p[q + "_err"], p[q + "_baseline"], p[q + "_err_baseline"]
            if not (np.isfinite(a) and np.isfinite(b)):
                continue
            err = math.hypot(ea, eb)
            per.append(dict(name=p["name"], quantity=q, value=a, error=ea, baseline=b, baseline_error=eb,
                            difference=a - b, pull=(a - b) / err if err > 0 else math.nan,
                            relative_difference=a / b - 1, relative_error=abs(a / b) * math.hypot(ea / a, eb / b)))
        if not per:
            continue
        rel = np.array([r["relative_difference"] for r in per])
        rerr = np.array([r["relative_error"] for r in per])
        pulls = np.array([r["pull"] for r in per])
        mean, mean_err = float(rel.mean()), float(np.sqrt(np.sum(rerr**2)) / rel.size)
        rows += per + [dict(name="all", quantity=q, relative_difference=mean, relative_error=mean_err,
                            pull=mean / mean_err, chi2_per_run=float(np.mean(pulls**2)))]
    return pd.DataFrame(rows)


#: columns of the README's point-by-point table: (heading, quantity, decimals; None: as many
#: as give its error two significant digits)
TABLE_COLUMNS = (("W [kg/s]", "W", None), ("W / Eq. 8", "W_over_eq8", 3), ("Omega phi_c", "omega_phi_c", 3),
                 ("V_c / sqrt(2gR)", "vc_scaled", 3), ("a of V(r)", "velocity_exponent", 3),
                 ("1/nu of phi(r)", "phi_exponent", 2), ("phi_c", "phi_c", 3), ("phi_B", "phi_B", 3),
                 ("fine fraction outlet / bulk", "fine_fraction_ratio", 3))


def markdown_table(points: pd.DataFrame, config: dict) -> str:
    """The README's point-by-point table (Markdown) of a points table made from ``config`` (a
    paper-points config): one line per run, each quantity with its standard error, '-' where
    it is undefined (the fine fraction of a pure species), and the settled fill's largest pair
    overlap over the smaller radius with its 99th percentile.  A run beside the ten names what
    differs from its point: the paper's k_n (case B's soft grains) and the fill height; the
    seed where the table holds several."""
    from siloflow.studies import paper_points_table
    from silodem.spec import DEFAULTS

    runs = {r["name"]: r for r in paper_points_table(config)}
    nominal = {name: r["spec"]["fill_height"] for name, r in runs.items()}
    point_height = {r["point"]: nominal[name] for name, r in runs.items() if r["group"] == r["point"]}
    head = ["run", "grains", *(c[0] for c in TABLE_COLUMNS), "fill overlap max (p99)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in points.iterrows():
        label = [r["case"]]
        if r["case"] == "B" and r["kn"] == DEFAULTS["contact"]["kn"]:      # the paper's k_n
            label.append("paper's k_n")
        if nominal[r["name"]] != point_height[r["point"]]:
            label.append(f"fill {nominal[r['name']]:g} m")
        if points.seed.nunique() > 1:
            label.append(f"seed {int(r['seed'])}")
        cells = [", ".join(label) + f", chi_f = {r['chi_f']:g}", f"{int(r['n_particles']):,}"]
        for _, q, decimals in TABLE_COLUMNS:
            value, err = r[q], r[q + "_err"]
            if not np.isfinite(value):
                cells.append("-")
                continue
            if decimals is None:
                decimals = max(0, 1 - math.floor(math.log10(err)))
            cells.append(f"{value:.{decimals}f} +- {err:.{decimals}f}")
        od = 3 if r["fill_overlap_max"] < 0.1 else 2
        cells.append(f"{r['fill_overlap_max']:.{od}f} ({r['fill_overlap_p99']:.{od}f})")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


class PaperPoints(NamedTuple):
    """A reduction of the paper's ten points, for the figures' overlays (siloflow.overlays)."""
    table: pd.DataFrame    # points.csv: one row per run (point_frame)
    datasets: dict         # {group: outlet-profile Dataset} (points_<group>.nc)


def read_reference(folder, groups=("A", "B")) -> PaperPoints:
    """The PaperPoints of a paper-points folder (the shipped reference/paper_points/ or
    results/paper_points/)."""
    folder = pathlib.Path(folder)
    missing = [str(p) for p in [folder / "points.csv", *(folder / f"points_{g}.nc" for g in groups)] if not p.exists()]
    if missing:
        raise FileNotFoundError(f"paper points: {', '.join(missing)} not found (build them with "
                                "`snakemake --cores 2 paper_points` or set paper_points_reference)")
    datasets = {}
    for g in groups:
        with xr.open_dataset(folder / f"points_{g}.nc") as ds:
            datasets[g] = ds.load()
    return PaperPoints(read_table(folder / "points.csv"), datasets)


def merge_reductions(folders, out, config: dict | None = None) -> pd.DataFrame:
    """One paper-points reduction of several, each of other seeds of the same points (e.g. the
    shipped seed 1 and a rebuilt seed 2): points.csv concatenated, comparison.csv remade from
    it (rows in the order of the folders, as a config's run table orders its seeds), each
    group's points_<group>.nc joined along seed (a group in one folder only is copied).
    The merged CSVs carry this call's provenance, with ``config`` (the paper-points config the
    merged runs belong to; default: the first input's) as its config, and each input's as
    'input_<i>_<key>' lines.
    Raises ValueError naming a run present in two folders, or a folder without points.csv.
    Returns the merged points table."""
    import json

    from silodem.provenance import machine_and_date, write_csv_atomic, write_netcdf_atomic
    folders = [pathlib.Path(f) for f in folders]
    for f in folders:
        if not (f / "points.csv").is_file():
            raise ValueError(f"merge: {f} holds no points.csv (a paper-points reduction)")
    tables = [read_table(f / "points.csv") for f in folders]
    points = pd.concat(tables, ignore_index=True)
    twice = sorted(points.name[points.name.duplicated()])
    if twice:
        raise ValueError(f"merge: run(s) {', '.join(twice)} in more than one of the reductions")
    extra = machine_and_date()
    for i, f in enumerate(folders):
        for key in ("git_revision", "created", "machine"):
            extra[f"input_{i}_{key}"] = provenance_lines(f / "points.csv").get(key, "")
        extra[f"input_{i}_folder"] = str(f)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if config is None:
        config = json.loads(provenance_lines(folders[0] / "points.csv").get("config", "{}"))
    groups = sorted({p.name[len("points_"):-3] for f in folders for p in f.glob("points_*.nc")})
    for g in groups:
        parts = []
        for f in folders:
            if (f / f"points_{g}.nc").is_file():
                with xr.open_dataset(f / f"points_{g}.nc") as ds:
                    parts.append(ds.load())
        merged = parts[0] if len(parts) == 1 else xr.concat(parts, dim="seed", combine_attrs="override")
        if len(parts) > 1:
            runs = [r for p in parts for r in json.loads(p.attrs["runs"])]
            merged.attrs["runs"] = json.dumps(runs)
            for i, p in enumerate(parts):
                merged.attrs.update({f"input_{i}_{k}": v for k, v in p.attrs.items() if k.startswith("analysis_")})
        write_netcdf_atomic(merged, out / f"points_{g}.nc")
    write_csv_atomic(points, out / "points.csv", config, extra)
    write_csv_atomic(comparison_frame(points), out / "comparison.csv", config, extra)
    return points


__all__ = ["PAPER", "COMPARED", "steady_overlaps", "fill_overlaps", "point_frame", "comparison_frame",
           "protocol_comparison", "markdown_table", "PaperPoints", "read_reference", "merge_reductions"]
