"""Before/after speed of an engine change: this working tree against a git revision.

Checks the baseline revision out into a temporary git worktree, then runs ``silo_bench.py``
alternately with the baseline's and this tree's ``src`` (A B A B ..., because the machine is
noisy) and prints the per-round particle-steps per second, their ratio and the median ratio.
The first run of each side also compiles its kernels (not timed: silo_bench times only the
stepping after its warm-up).

    python benchmarks/compare_revisions.py --baseline HEAD --rounds 3 --threads 1 2
"""
import argparse
import os
import pathlib
import statistics
import subprocess
import tempfile

from compare_reference import DEFAULT_BENCH, run_ours

REPO = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", default="HEAD", help="git revision to compare against (default HEAD)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--case", default="10k", choices=["10k", "40k"])
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=8000)
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="silodem-baseline-") as tmp:
        wt = pathlib.Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(wt), args.baseline],
                       check=True)
        try:
            sides = {"baseline": wt / "src", "this tree": REPO / "src"}
            print(f"baseline {args.baseline}, case {args.case}, {args.warmup}+{args.steps} steps")
            print(f"{'threads':>7s} {'round':>5s} {'baseline':>10s} {'this tree':>10s} {'ratio':>6s}")
            for threads in args.threads:
                ratios = []
                for rnd in range(1, args.rounds + 1):
                    speed = {name: run_ours(args.bench_dir, threads, args.warmup, args.steps, args.case,
                                            env=dict(os.environ, PYTHONPATH=str(src)))
                             for name, src in sides.items()}
                    ratios.append(speed["this tree"] / speed["baseline"])
                    print(f"{threads:7d} {rnd:5d} {speed['baseline']:10.4g} {speed['this tree']:10.4g} "
                          f"{ratios[-1]:6.3f}", flush=True)
                print(f"{threads:7d} {'median':>5s} {'':10s} {'':10s} {statistics.median(ratios):6.3f}")
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(wt)], check=False)


if __name__ == "__main__":
    main()
