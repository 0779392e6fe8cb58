"""Estimated cost (core-hours) of a workflow campaign, calibrated on a campaign already run.

For every run of the target config (``config/paper.yaml`` by default) the run spec gives the
number of grains N, the time step and the grain masses.  The simulated time of a discharge is
its start-up (``transient_time``, or the crossed mass fraction at the predicted flow rate) plus
the time to collect ``steady_crossings`` at the predicted crossing rate, capped by
``max_time``.  The flow rate W(R) follows Beverloo's form W = A (2R - k d_e)^(5/2), with k the
calibration campaign's fitted ``beverloo_k`` and A fitted per (case, chi_f) to its measured W.
A fill costs its settling time, taken from the calibration fills of the same (case, chi_f) and
scaled with the free-fall time sqrt(fill height).  Particle-steps are converted to core-hours at
the median particle-steps per second per core of the calibration runs.

    python benchmarks/campaign_cost.py --config config/paper.yaml --calibration results
"""
import argparse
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
from silodem.spec import load_spec

G = 9.81


def calibration(folder: pathlib.Path):
    """Measured inputs: per-(case, chi_f) Beverloo amplitude A [kg/s/m^2.5], k, per-(case,
    chi_f) fill settling time [s] and fill height [m], speed per core [particle-steps/s]."""
    per_run = folder / "constants" / "per_run.csv"
    consts = folder / "constants" / "constants.json"
    runs = sorted(glob.glob(str(folder / "runs" / "*" / "*.nc")))
    if not (per_run.is_file() and consts.is_file() and runs):
        sys.exit(f"error: no calibration campaign in {folder} (need constants/per_run.csv, "
                 "constants/constants.json and runs/*/*.nc: run `snakemake --cores 2` first)")
    k = json.loads(consts.read_text())["constants"]["beverloo_k"]["value"]
    table = pd.read_csv(per_run)
    amp = {}
    for (case, chi), g in table.groupby(["case", "chi_f"]):
        x = np.clip(2 * g["R"] - 2 * k * g["r_e"], 1e-9, None) ** 2.5
        amp[case, round(float(chi), 6)] = float(np.sum(g["W"] * x) / np.sum(x * x))
    settle, height, speed = {}, {}, []
    for path in runs:
        with xr.open_dataset(path) as ds:
            a = ds.attrs
            spec = yaml.safe_load(a["spec_yaml"])
            key = (spec["case"], round(float(spec["chi_f"]), 6))
            settle[key] = float(a["fill_settle_time_s"])
            height[key] = float(a["fill_height_m"])
            speed.append(float(a["particle_steps_per_s"]) / int(a.get("threads", 1)))
    return amp, k, settle, height, statistics.median(speed)


def estimate(config: dict, amp, k, settle, height, speed):
    """Rows (one per run and one per fill) with N, simulated time [s], particle-steps."""
    rows = []
    fills = set()
    for run in run_table(config):
        case, chi, R, seed = run["case"], float(run["chi"]), float(run["R"]), run["seed"]
        cfg = config["campaign"][case]
        spec = load_spec(run_spec(case, cfg, config["run"], chi, R, seed))
        d, disc = spec.derived, spec.values["discharge"]
        key = (case, round(chi, 6))
        if key not in amp:
            sys.exit(f"error: the calibration campaign has no runs of case {case}, chi_f = {chi}")
        w = amp[key] * max(2 * R - 2 * k * d["r_e_m"], 1e-9) ** 2.5          # kg/s
        rate = w * d["n_particles"] / d["total_mass_kg"]                        # grains/s
        t_start = disc["transient_time"]
        if t_start is None:
            t_start = disc["transient_mass_fraction"] * d["total_mass_kg"] / w
        t = min(disc["max_time"], t_start + disc["steady_crossings"] / rate)
        rows.append(dict(kind="run", case=case, chi_f=chi, R=R, seed=seed, N=d["n_particles"],
                         sim_time_s=t, particle_steps=d["n_particles"] * t / d["dt_s"]))
        if (case, chi, seed) not in fills:
            fills.add((case, chi, seed))
            fspec = load_spec(fill_spec(case, cfg, config["run"], chi, seed))
            fd = fspec.derived
            scale = math.sqrt(fd["fill_height_estimate_m"] / height[key]) if height.get(key, 0) > 0 else 1.0
            tf = settle[key] * scale
            rows.append(dict(kind="fill", case=case, chi_f=chi, R=np.nan, seed=seed, N=fd["n_particles"],
                             sim_time_s=tf, particle_steps=fd["n_particles"] * tf / fd["dt_s"]))
    out = pd.DataFrame(rows)
    out["core_hours"] = out["particle_steps"] / speed / 3600.0
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", type=pathlib.Path, default=pathlib.Path("config/paper.yaml"))
    ap.add_argument("--calibration", type=pathlib.Path, default=pathlib.Path("results"),
                    help="results folder of a campaign already run (default: results)")
    args = ap.parse_args()
    config = yaml.safe_load(args.config.read_text())
    amp, k, settle, height, speed = calibration(args.calibration)
    est = estimate(config, amp, k, settle, height, speed)
    print(f"calibration: {args.calibration} (Beverloo k = {k:.3f}, "
          f"{speed:.3g} particle-steps/s per core, median of its runs)")
    print(f"{'case':4s} {'kind':5s} {'jobs':>5s} {'N min':>8s} {'N max':>8s} {'sim time s':>10s} "
          f"{'particle-steps':>14s} {'core-hours':>10s}")
    for (case, kind), g in est.groupby(["case", "kind"]):
        print(f"{case:4s} {kind:5s} {len(g):5d} {g['N'].min():8d} {g['N'].max():8d} "
              f"{g['sim_time_s'].sum():10.1f} {g['particle_steps'].sum():14.3g} {g['core_hours'].sum():10.1f}")
    print(f"total: {len(est)} jobs, {est['particle_steps'].sum():.3g} particle-steps, "
          f"{est['core_hours'].sum():.0f} core-hours; longest job "
          f"{est['core_hours'].max():.1f} core-hours")


if __name__ == "__main__":
    main()
