"""A fill-protocol lever on a smaller case: the same runs with and without it, side by side.

Takes a point of ``config/paper_points.yaml`` (default case A) at a lower fill, makes the
fill and discharge of each (chi_f, seed) with the spec as it is (baseline) and with the
lever's overrides, one thread per job, ``--jobs`` at a time (``silodem fill`` / ``silodem
run``), then prints each pair's fill cost (simulated seconds, CPU seconds of silodem's own
clock) and ``siloflow.paper_points.protocol_comparison`` of the discharges (per run and the
mean over the runs, with pulls and chi^2 per run), and, where two seeds were run, the
baseline's seed 2 against seed 1 (the scatter between packings the lever is judged
against).  Jobs whose files exist are not rerun.

    python benchmarks/fill_lever.py --set fill.ke_threshold=1e-2 --chi 0.5 0 --seeds 1 2
(docs/performance.md, Levers; about 40 min on 2 cores.)
"""
import argparse
import concurrent.futures
import pathlib
import subprocess
import sys

import pandas as pd
import yaml

from siloflow.studies import paper_points_table
from silodem.runner import load_fill
from silodem.spec import load_spec, parse_override
from siloflow.paper_points import point_frame, protocol_comparison

REPO = pathlib.Path(__file__).resolve().parents[1]


def specs(point, chis, seeds, fill_height, layers, overrides):
    """{(variant, chi_f, seed): spec dict} for the baseline and the lever."""
    pp = yaml.safe_load((REPO / "config/paper_points.yaml").read_text())
    base = next(r["spec"] for r in paper_points_table(pp) if r["point"] == point)
    out = {}
    for chi in chis:
        for seed in seeds:
            s = load_spec(base, [f"fill_height={fill_height}", f"fill.layers={layers}", f"chi_f={chi}",
                               f"seed={seed}"]).values
            out[("base", chi, seed)] = s
            out[("lever", chi, seed)] = load_spec(s, overrides).values
    return out


def run_job(folder: pathlib.Path, name: str, spec: dict) -> None:
    """Fill then discharge, one thread, unless the run file exists; logs beside them."""
    files = {ext: str(folder / f"{name}.{ext}") for ext in ("yaml", "fill", "nc")}
    if pathlib.Path(files["nc"]).exists():
        return
    pathlib.Path(files["yaml"]).write_text(yaml.safe_dump(spec))
    cli = [sys.executable, "-m", "silodem.cli"]
    for what, cmd in (("fill", ["fill", files["yaml"], "--out", files["fill"]]),
                      ("run", ["run", files["yaml"], "--fill", files["fill"], "--out", files["nc"]])):
        with open(folder / f"{name}.{what}.log", "w") as log:
            subprocess.run(cli + cmd + ["--threads", "1"], stdout=log, stderr=subprocess.STDOUT, check=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--set", dest="overrides", action="append", required=True, metavar="KEY=VALUE",
                    help="the lever: spec overrides (as silodem run --set)")
    ap.add_argument("--point", default="A", help="point of config/paper_points.yaml (default A)")
    ap.add_argument("--chi", type=float, nargs="+", default=[0.5, 0.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--fill-height", type=float, default=0.1, help="[m] (default 0.1)")
    ap.add_argument("--layers", type=int, default=6)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=pathlib.Path, default=REPO / "benchmarks/.cache/fill_lever")
    args = ap.parse_args()
    for o in args.overrides:
        parse_override(o)                        # a bad override fails here, before any job
    table = specs(args.point, args.chi, args.seeds, args.fill_height, args.layers, args.overrides)
    args.out.mkdir(parents=True, exist_ok=True)
    names = {key: f"{key[0]}_chi{key[1]:g}_s{key[2]}" for key in table}
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for f in [pool.submit(run_job, args.out, names[k], s) for k, s in table.items()]:
            f.result()

    def frame(variant, seeds, by_seed=True):
        """The discharges of one variant, named by chi_f (and seed): matched across tables."""
        return point_frame([dict(name=f"chi{chi:g}" + (f"_s{seed}" if by_seed else ""), group=args.point,
                                 point=args.point, chi_f=chi, seed=seed,
                                 path=args.out / f"{names[(variant, chi, seed)]}.nc")
                            for chi in args.chi for seed in seeds])

    pd.set_option("display.width", 200)
    print("fill cost (simulated s, silodem CPU s):")
    for key, s in table.items():
        f = load_fill(args.out / f"{names[key]}.fill", load_spec(s))
        print(f"  {names[key]:24s} {f.settle_time:.3f} s  {f.wall_s:7.1f} CPU s  height {f.height:.4f} m")
    cols = ["name", "quantity", "relative_difference", "relative_error", "pull", "chi2_per_run"]
    print("\nthe lever against the baseline:")
    print(protocol_comparison(frame("lever", args.seeds), frame("base", args.seeds))[cols].to_string())
    if len(args.seeds) > 1:
        first, other = args.seeds[:2]
        print(f"\nthe baseline, seed {other} against seed {first}:")
        print(protocol_comparison(frame("base", [other], False), frame("base", [first], False))[cols].to_string())


if __name__ == "__main__":
    main()
