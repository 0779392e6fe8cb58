"""silodem's side of every performance target, as one table (docs/performance.md).

Rows: the reference problem (silo10k), its taller packing (silo40k), a 160,000-grain column
(the 40k packing stacked four times), and a binary mixture of size ratio 2.5 with fine mass
fraction 0.16 (case-B shape; 10,000 grains poured and settled by silodem's own fill, cached in
benchmarks/.cache), each at 1 and 2 threads: particle-steps per second, cost per particle-step,
neighbour rebuilds per 1000 steps, engine memory per particle and the process's peak resident
memory.  Then the share of the step spent in neighbour rebuilds (2 threads, silo10k) and the
start-up of a second process (warm kernel cache) running a short simulation.

    python benchmarks/targets.py                      # about 10 min (first run: + the binary fill)
    python benchmarks/targets.py --rows 10k --threads 1 2 --steps 4000
"""
import argparse
import pathlib
import resource
import subprocess
import sys
import time

import numpy as np

import silodem
from silodem.filling import make_fill
from silodem.spec import load_spec
from silo_bench import DEFAULT_BENCH, load_case, make_system
from profile_step import profile

HERE = pathlib.Path(__file__).resolve().parent
CACHE = HERE / ".cache"
RHO = 2400.0
SILO_RADIUS, ORIFICE_RADIUS = 22.5e-3, 7.5e-3
BINARY = dict(r_fine=0.6e-3, r_coarse=1.5e-3, chi_f=0.16, n_particles=10000)


def stacked(data, zlo, ztop, copies):
    """``copies`` of a packing stacked into one column (each on top of the previous one)."""
    top = data[:, 2].max() + data[:, 3].max()
    layers = [data + np.array([0.0, 0.0, k * top, 0.0]) for k in range(copies)]
    return np.concatenate(layers), zlo, ztop + (copies - 1) * top


def binary_packing():
    """A settled binary packing (size ratio 2.5, chi_f = 0.16) in the reference silo, made with
    silodem's fill protocol once and cached."""
    path = CACHE / "binary10k.txt"
    if not path.is_file():
        print(f"making the binary packing (once, cached in {path}) ...", flush=True)
        spec = load_spec({"case": "A", "density": RHO, "silo_radius": SILO_RADIUS,
                                       "orifice_radius": ORIFICE_RADIUS, **BINARY})
        fill = make_fill(spec)
        pos, rad = fill.system.positions, fill.system.radii
        CACHE.mkdir(exist_ok=True)
        tmp = path.with_suffix(".tmp")
        np.savetxt(tmp, np.column_stack([pos, rad]))
        tmp.replace(path)
    data = np.loadtxt(path)
    top = data[:, 2].max() + data[:, 3].max()
    return data, -0.02, top + 0.02


def measure(data, zlo, ztop, threads, warmup, steps):
    silodem.set_threads(threads)
    sim = make_system(data, zlo, ztop)
    sim.step(warmup)
    r0 = sim.rebuilds
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    return sim, wall, sim.rebuilds - r0


def startup_seconds():
    """Wall time of a fresh process that imports silodem and runs 100 steps of 200 grains."""
    code = ("import time; t0 = time.perf_counter(); import numpy as np, silodem\n"
            "n = 200; z = np.linspace(1e-3, 0.2, n)\n"
            "pos = np.column_stack([4e-3 * np.cos(z * 99), 4e-3 * np.sin(z * 99), z])\n"
            "sim = silodem.System(positions=pos, radii=np.full(n, 4e-4), densities=2400.0,"
            " walls=[silodem.Cylinder(8e-3), silodem.OrificePlate(2e-3)], dt=1e-6)\n"
            "sim.step(100); print(time.perf_counter() - t0)")
    runs = [float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 check=True).stdout) for _ in range(3)]
    return min(runs), runs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH)
    ap.add_argument("--rows", nargs="+", default=["10k", "40k", "160k", "binary"],
                    choices=["10k", "40k", "160k", "binary"])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=4000, help="timed steps (160k: a quarter)")
    args = ap.parse_args()
    packings = {}
    for row in args.rows:
        if row in ("10k", "40k"):
            packings[row] = load_case(args.bench_dir, row)
        elif row == "160k":
            packings[row] = stacked(*load_case(args.bench_dir, "40k"), copies=4)
        else:
            packings[row] = binary_packing()
    print(f"{'problem':8s} {'N':>7s} {'threads':>7s} {'steps':>6s} {'particle_steps/s':>16s} "
          f"{'ns/particle-step':>16s} {'rebuilds/1000':>13s} {'engine_B/particle':>17s} {'peak_RSS_MiB':>12s}")
    cost = {}
    for row, (data, zlo, ztop) in packings.items():
        steps = args.steps // 4 if row == "160k" else args.steps
        for threads in args.threads:
            sim, wall, nreb = measure(data, zlo, ztop, threads, args.warmup, steps)
            n = sim.n_particles
            cost[row, threads] = wall / (n * steps)
            peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            print(f"{row:8s} {n:7d} {threads:7d} {steps:6d} {n * steps / wall:16.4g} "
                  f"{cost[row, threads] * 1e9:16.1f} {1000 * nreb / steps:13.1f} "
                  f"{sim.memory_bytes() / n:17.0f} {peak:12.0f}", flush=True)
    print()
    for threads in args.threads:
        base = cost.get(("10k", threads))
        for row in args.rows:
            if base and row != "10k" and (row, threads) in cost:
                print(f"cost per particle-step {row} / 10k at {threads} thread(s): "
                      f"{cost[row, threads] / base:.2f}")
    if 1 in args.threads and 2 in args.threads:
        for row in args.rows:
            print(f"speed-up 2 threads / 1 thread, {row}: {cost[row, 1] / cost[row, 2]:.2f}")
    if "10k" in packings:
        silodem.set_threads(2)
        sim = make_system(*packings["10k"])
        sim.step(args.warmup)
        spent, nreb = profile(sim, 2000)
        print(f"neighbour rebuilds, 2 threads, 10k: {spent['rebuild'] / sum(spent.values()):.1%} "
              f"of the step time ({nreb} rebuilds in 2000 steps)")
    best, runs = startup_seconds()
    print(f"start-up of a second process (import + 100 steps, warm cache): {best:.2f} s "
          f"(runs: {', '.join(f'{r:.2f}' for r in runs)})")


if __name__ == "__main__":
    main()
