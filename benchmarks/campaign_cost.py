"""Estimated cost (core-hours) of a workflow campaign, calibrated on runs already made.

For every run of the target config (``config/paper.yaml`` by default) the run spec gives the
number of grains N, the time step and the grain masses.  The simulated time of a discharge is
its start-up (``transient_time``, or the crossed mass fraction at the predicted flow rate) plus
the time to collect ``steady_crossings`` at the predicted crossing rate, capped by
``max_time``.  The flow rate W(R) follows Beverloo's form W = A (2R - k d_e)^(5/2), with A
fitted per (case, chi_f) to the calibration's measured W.  A fill's particle-steps are those of
the calibration fill of the same (case, chi_f), scaled with its grain count, with the free-fall
time sqrt(fill height) and with its time step (``fill.dt_fraction``, else the discharge's).
Particle-steps are converted to core-hours at the calibration's particle-steps per second per
core.  Two calibrations:

* a campaign's results folder (after ``snakemake --cores 2``): k is its fitted ``beverloo_k``,
  a fill's reference its measured settling time, the speed the median of its runs;
* a paper-points reduction (``points.csv``, e.g. ``reference/paper_points/points.csv``): each
  (case, chi_f) from the run of that point (the ``points`` of the config in its provenance
  lines; the ``extra`` runs are left out): A from its W at its R, the speed its discharge's
  ``particle_steps_per_s``, a fill's reference the particle-steps that the fill job's CPU
  seconds (``fill_job_cpu_s``) buy at that speed.  k is not measured by one R per case: the
  default campaign's (``--beverloo-k``; by default ``beverloo_k`` of
  ``reference/default_campaign/constants.csv``).

A job of several threads is counted at the calibration's speed per core times its threads, so
the estimate is a lower bound wherever threads share a job less than perfectly.

    python benchmarks/campaign_cost.py --config config/paper.yaml --calibration results
    python benchmarks/campaign_cost.py --config config/paper.yaml --calibration reference/paper_points/points.csv
"""
import argparse
import dataclasses
import glob
import json
import math
import pathlib
import statistics
import sys

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from siloflow.campaign import fill_spec, run_spec, run_table
from siloflow.studies import paper_points_table
from silodem.spec import load_spec

REPO = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_K_SOURCE = REPO / "reference" / "default_campaign" / "constants.csv"


@dataclasses.dataclass
class Calibration:
    """Measured inputs, each per (case, chi_f) key (chi_f rounded to 6 places): Beverloo
    amplitude ``amp`` [kg/s/m^2.5], the particle-steps per second per core ``speed``, and
    ``fill``: the reference fill's (particle-steps, grains, fill height [m], time step [s]);
    ``k`` is Beverloo's k (d = d_e) and ``what`` says where the speed comes from."""
    k: float
    amp: dict
    speed: dict
    fill: dict
    what: str


def _key(case, chi) -> tuple:
    return case, round(float(chi), 6)


def fill_dt(spec) -> float:
    """Time step [s] of a spec's fill: ``fill.dt_fraction`` of the contact time, else the
    discharge's."""
    fraction = spec.values["fill"]["dt_fraction"]
    d = spec.derived
    return d["dt_s"] if fraction is None else fraction * d["contact_time_lightest_pair_s"]


def _amplitude(W, R, r_e, k) -> float:
    """Least-squares A of W = A (2R - 2 k r_e)^(5/2) over the runs given."""
    x = np.clip(2 * np.asarray(R, float) - 2 * k * np.asarray(r_e, float), 1e-9, None) ** 2.5
    return float(np.sum(np.asarray(W, float) * x) / np.sum(x * x))


def campaign_calibration(folder: pathlib.Path, k=None) -> Calibration:
    """From a campaign's results folder (constants/per_run.csv, constants/constants.json and
    the run files runs/*/*.nc)."""
    per_run = folder / "constants" / "per_run.csv"
    consts = folder / "constants" / "constants.json"
    runs = sorted(glob.glob(str(folder / "runs" / "*" / "*.nc")))
    if not (per_run.is_file() and consts.is_file() and runs):
        sys.exit(f"error: no calibration campaign in {folder} (need constants/per_run.csv, "
                 "constants/constants.json and runs/*/*.nc: run `snakemake --cores 2` first)")
    if k is None:
        k = json.loads(consts.read_text())["constants"]["beverloo_k"]["value"]
    table = pd.read_csv(per_run)
    amp = {_key(case, chi): _amplitude(g["W"], g["R"], g["r_e"], k)
           for (case, chi), g in table.groupby(["case", "chi_f"])}
    fill, speeds = {}, []
    for path in runs:
        with xr.open_dataset(path) as ds:
            a = ds.attrs
            spec = load_spec(yaml.safe_load(a["spec_yaml"]))
            n, dt = spec.derived["n_particles"], fill_dt(spec)
            fill[_key(spec.values["case"], spec.values["chi_f"])] = (
                n * float(a["fill_settle_time_s"]) / dt, n, float(a["fill_height_m"]), dt)
            speeds.append(float(a["particle_steps_per_s"]) / int(a.get("threads", 1)))
    speed = statistics.median(speeds)
    return Calibration(k, amp, {key: speed for key in amp}, fill,
                       f"{speed:.3g} particle-steps/s per core, the median of its runs")


def _provenance_config(path: pathlib.Path) -> dict:
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        if line.startswith("# config: "):
            return json.loads(line[len("# config: "):])
    sys.exit(f"error: {path} has no '# config: ' provenance line (not a paper-points reduction)")


def points_calibration(path: pathlib.Path, k=None) -> Calibration:
    """From a paper-points reduction (points.csv and the config in its provenance lines)."""
    if k is None:
        constants = pd.read_csv(DEFAULT_K_SOURCE, comment="#").set_index("name")
        k = float(constants.loc["beverloo_k", "value"])
    config = _provenance_config(path)
    threads = int(config.get("threads_per_simulation", 1))
    specs = {r["name"]: r["spec"] for r in paper_points_table(config) if r["group"] == r["point"]}
    table = pd.read_csv(path, comment="#")
    # the first seed's jobs: the reduction's README names the seeds whose job seconds are
    # timings (run alone, two 1-thread jobs at a time)
    table = table[table["name"].isin(specs) & (table["seed"] == table["seed"].min())]
    amp, speed, fill = {}, {}, {}
    for (case, chi), g in table.groupby(["case", "chi_f"]):
        key = _key(case, chi)
        amp[key] = _amplitude(g["W"], g["R"], g["r_e"], k)
        speed[key] = float(g["particle_steps_per_s"].median()) / threads
        spec = load_spec(specs[g["name"].iloc[0]])
        d = spec.derived
        steps = float(g["fill_job_cpu_s"].median()) * speed[key]
        fill[key] = (steps, d["n_particles"], d["fill_height_estimate_m"], fill_dt(spec))
    return Calibration(k, amp, speed, fill,
                       "each (case, chi_f) at its point's discharge speed, "
                       f"{min(speed.values()):.3g}-{max(speed.values()):.3g} particle-steps/s per core")


def calibration(path: pathlib.Path, k=None) -> Calibration:
    """A points.csv file: points_calibration; a folder: campaign_calibration."""
    return points_calibration(path, k) if path.is_file() else campaign_calibration(path, k)


def estimate(config: dict, cal: Calibration) -> pd.DataFrame:
    """Rows (one per run and one per fill) with N, simulated time [s] (runs), particle-steps
    and core-hours."""
    rows = []
    fills = set()
    for run in run_table(config):
        case, chi, R, seed = run["case"], float(run["chi"]), float(run["R"]), run["seed"]
        cfg = config["campaign"][case]
        spec = load_spec(run_spec(case, cfg, config["run"], chi, R, seed))
        d, disc = spec.derived, spec.values["discharge"]
        key = _key(case, chi)
        if key not in cal.amp or key not in cal.fill:
            sys.exit(f"error: the calibration has no runs of case {case}, chi_f = {chi}")
        w = cal.amp[key] * max(2 * R - 2 * cal.k * d["r_e_m"], 1e-9) ** 2.5     # kg/s
        rate = w * d["n_particles"] / d["total_mass_kg"]                        # grains/s
        t_start = disc["transient_time"]
        if t_start is None:
            t_start = disc["transient_mass_fraction"] * d["total_mass_kg"] / w
        t = min(disc["max_time"], t_start + disc["steady_crossings"] / rate)
        steps = d["n_particles"] * t / d["dt_s"]
        rows.append(dict(kind="run", case=case, chi_f=chi, R=R, seed=seed, N=d["n_particles"],
                         sim_time_s=t, particle_steps=steps, core_hours=steps / cal.speed[key] / 3600.0))
        if (case, chi, seed) not in fills:
            fills.add((case, chi, seed))
            fspec = load_spec(fill_spec(case, cfg, config["run"], chi, seed))
            fd = fspec.derived
            ref_steps, ref_n, ref_height, ref_dt = cal.fill[key]
            steps = (ref_steps * fd["n_particles"] / ref_n * math.sqrt(fd["fill_height_estimate_m"] / ref_height)
                     * ref_dt / fill_dt(fspec))
            rows.append(dict(kind="fill", case=case, chi_f=chi, R=np.nan, seed=seed, N=fd["n_particles"],
                             sim_time_s=np.nan, particle_steps=steps, core_hours=steps / cal.speed[key] / 3600.0))
    return pd.DataFrame(rows)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", type=pathlib.Path, default=pathlib.Path("config/paper.yaml"))
    ap.add_argument("--calibration", type=pathlib.Path, default=pathlib.Path("results"),
                    help="results folder of a campaign already run, or a paper-points reduction "
                         "points.csv (default: results)")
    ap.add_argument("--beverloo-k", type=float, default=None,
                    help="Beverloo's k (d = d_e) instead of the calibration's (a results folder: its "
                         "fitted beverloo_k; a points.csv: that of reference/default_campaign/constants.csv)")
    args = ap.parse_args(argv)
    config = yaml.safe_load(args.config.read_text())
    cal = calibration(args.calibration, args.beverloo_k)
    est = estimate(config, cal)
    print(f"calibration: {args.calibration} (Beverloo k = {cal.k:.3f}; {cal.what})")
    print(f"{'case':4s} {'kind':5s} {'jobs':>5s} {'N min':>8s} {'N max':>8s} {'sim time s':>10s} "
          f"{'particle-steps':>14s} {'core-hours':>10s}")
    for (case, kind), g in est.groupby(["case", "kind"]):
        sim = f"{g['sim_time_s'].sum():10.1f}" if kind == "run" else f"{'-':>10s}"
        print(f"{case:4s} {kind:5s} {len(g):5d} {g['N'].min():8d} {g['N'].max():8d} {sim} "
              f"{g['particle_steps'].sum():14.3g} {g['core_hours'].sum():10.1f}")
    print(f"total: {len(est)} jobs, {est['particle_steps'].sum():.3g} particle-steps, "
          f"{est['core_hours'].sum():.0f} core-hours; longest job "
          f"{est['core_hours'].max():.1f} core-hours")
    return est


if __name__ == "__main__":
    main()
