"""Before/after speed of an engine change: this working tree against a git revision.

Checks the baseline revision out into a temporary git worktree, then runs ``silo_bench.py``
alternately with the baseline's and this tree's ``src`` (A B A B ..., because the machine is
noisy) and prints the per-round particle-steps per second, their ratio and the median ratio.
The first run of each side also compiles its kernels (not timed: silo_bench times only the
stepping after its warm-up).  With ``--fill``, each run is ``fill_step.py`` on that settled
fill instead (the engine at the campaign's scale, e.g. 1.2e5 grains).

    python benchmarks/compare_revisions.py --baseline HEAD --rounds 3 --threads 1 2
    python benchmarks/compare_revisions.py --fill results/paper_points/fills/A_chi1_s1.fill \
        --threads 1 --warmup 500 --steps 2000
"""
import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

from compare_reference import DEFAULT_BENCH, run_ours

REPO = pathlib.Path(__file__).resolve().parents[1]
HERE = pathlib.Path(__file__).resolve().parent


def run_on_fill(fill, orifice, threads, warmup, steps, env):
    """Particle-steps per second of fill_step.py on ``fill`` (``env``: the engine's PYTHONPATH)."""
    out = subprocess.run([sys.executable, str(HERE / "fill_step.py"), str(fill), "--orifice", str(orifice),
                          "--threads", str(threads), "--warmup", str(warmup), "--steps", str(steps)],
                         capture_output=True, text=True, check=True, env=env).stdout
    return float(out.strip().splitlines()[-1].split()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", default="HEAD", help="git revision to compare against (default HEAD)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--case", default="10k", choices=["10k", "40k"])
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=8000)
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH)
    ap.add_argument("--fill", type=pathlib.Path, help="a settled fill file: time fill_step.py on it instead")
    ap.add_argument("--orifice", type=float, default=0.015, help="with --fill: orifice radius [m]")
    args = ap.parse_args()
    if args.fill is not None and not args.fill.is_file():
        sys.exit(f"error: fill file {args.fill} not found")
    with tempfile.TemporaryDirectory(prefix="silodem-baseline-") as tmp:
        wt = pathlib.Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(wt), args.baseline],
                       check=True)
        try:
            sides = {"baseline": wt / "src", "this tree": REPO / "src"}
            case = args.fill if args.fill is not None else args.case
            print(f"baseline {args.baseline}, case {case}, {args.warmup}+{args.steps} steps")
            print(f"{'threads':>7s} {'round':>5s} {'baseline':>10s} {'this tree':>10s} {'ratio':>6s}")
            for threads in args.threads:
                ratios = []
                for rnd in range(1, args.rounds + 1):
                    speed = {}
                    for name, src in sides.items():
                        env = dict(os.environ, PYTHONPATH=str(src))
                        speed[name] = (run_on_fill(args.fill, args.orifice, threads, args.warmup, args.steps, env)
                                       if args.fill is not None else
                                       run_ours(args.bench_dir, threads, args.warmup, args.steps, args.case, env=env))
                    ratios.append(speed["this tree"] / speed["baseline"])
                    print(f"{threads:7d} {rnd:5d} {speed['baseline']:10.4g} {speed['this tree']:10.4g} "
                          f"{ratios[-1]:6.3f}", flush=True)
                print(f"{threads:7d} {'median':>5s} {'':10s} {'':10s} {statistics.median(ratios):6.3f}")
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(wt)], check=False)


if __name__ == "__main__":
    main()
