"""Speed of silodem on the reference silo problem of benchmarks/kit (docs/performance.md).

Loads the provided settled packing (10,000 or 40,000 glass spheres, r = 1 mm), opens the
orifice (R = 7.5 mm, R_S = 22.5 mm) at t = 0 with the paper's contact law and
dt = t_c/50 = 3.1499e-6 s, re-feeds particles that fall below z = -20 mm at the top of the box
keeping their velocity (as LIGGGHTS's periodic z boundary does), and prints particle-steps per
second for each thread count, plus the net crossings of z = 0 (to compare with the reference
codes' 78 / 139 / 226 after 10k / 16k / 24k steps from the 10k packing).

    python benchmarks/silo_bench.py --threads 1 2 --warmup 2000 --steps 8000
    python benchmarks/silo_bench.py --crossings           # 24k steps, crossing counts
"""
import argparse
import math
import pathlib
import sys
import time

import numpy as np

import silodem

DEFAULT_BENCH = pathlib.Path(__file__).resolve().parent / "kit"


def load_case(bench_dir: pathlib.Path, case: str):
    """Packing (N, 4: x y z r [m]) and box (zlo, ztop [m]) of one reference case."""
    folder = bench_dir / "cases" / f"N{case}"
    packing, box = folder / "packing.txt", folder / "box.txt"
    if not packing.is_file():
        sys.exit(f"error: reference packing {packing} not found; pass --bench-dir pointing at "
                 "the benchmark kit (the folder holding cases/N10k/packing.txt)")
    data = np.loadtxt(packing)
    fields = dict(kv.split("=") for kv in box.read_text().split())
    return data, float(fields["zlo"]), float(fields["ztop"])


def make_system(data, zlo, ztop):
    """The reference problem's System for packing ``data`` (N, 4: x y z r [m]): paper contact
    law, dt = t_c/50 of the lightest pair (the reference codes' dt for the kit's packings),
    orifice open, re-feeding below zlo to the top."""
    rho, kn = 2400.0, 2000.0
    m = 4.0 / 3.0 * math.pi * data[:, 3].min() ** 3 * rho
    dt = math.pi * math.sqrt(0.5 * m / kn) / 50.0
    return silodem.System(
        positions=data[:, :3], radii=data[:, 3], densities=rho, contact=silodem.PAPER_CONTACT,
        walls=[silodem.Cylinder(22.5e-3), silodem.OrificePlate(orifice_radius=7.5e-3)],
        dt=dt, crossing_plane_z=0.0, refeed_below=zlo, refeed_shift=ztop - zlo)


def net_crossings(ev):
    return int(-np.sum(ev["direction"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH,
                    help="benchmark kit folder (default: benchmarks/kit)")
    ap.add_argument("--case", default="10k", choices=["10k", "40k"])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--warmup", type=int, default=2000, help="untimed steps after the orifice opens")
    ap.add_argument("--steps", type=int, default=8000, help="timed steps")
    ap.add_argument("--crossings", action="store_true",
                    help="instead: run 24000 steps on 2 threads and print net crossings at 10k/16k/24k")
    args = ap.parse_args()
    data, zlo, ztop = load_case(args.bench_dir, args.case)
    if args.crossings:
        sim = make_system(data, zlo, ztop)
        total = 0
        for upto in (10000, 16000, 24000):
            sim.step(upto - sim.steps)
            total += net_crossings(sim.pop_crossings())
            print(f"steps={upto} net_crossings={total}", flush=True)
        return
    print(f"{'code':8s} {'N':>6s} {'threads':>7s} {'steps':>6s} {'wall_s':>8s} {'particle_steps_per_s':>21s} {'rebuilds':>8s}")
    for threads in args.threads:
        silodem.set_threads(threads)
        sim = make_system(data, zlo, ztop)
        sim.step(args.warmup)
        r0 = sim.rebuilds
        t0 = time.perf_counter()
        sim.step(args.steps)
        wall = time.perf_counter() - t0
        psps = sim.n_particles * args.steps / wall
        print(f"{'silodem':8s} {sim.n_particles:6d} {threads:7d} {args.steps:6d} {wall:8.2f} "
              f"{psps:21.4g} {sim.rebuilds - r0:8d}", flush=True)


if __name__ == "__main__":
    main()
