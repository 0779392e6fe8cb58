"""Before/after speed of an engine change: this working tree against a git revision.

Checks the baseline revision out into a temporary git worktree, then runs ``silo_bench.py``
alternately with the baseline's and this tree's ``src`` (A B A B ..., because the machine is
noisy) and prints the per-round particle-steps per second, their ratio and the median ratio.
The first run of each side also compiles its kernels (not timed: silo_bench times only the
stepping after its warm-up).  With ``--fill``, each run is ``fill_step.py`` on that settled
fill instead (the engine at the campaign's scale, e.g. 1.2e5 grains); with ``--column`` or
``--silo``, the closed-bottom column or the silo discharge of ``compare_peers.py`` (10k: the
kit's packing; 1e5: case A's pure fines in the paper's silo, 120,144 grains); with
``--discharge POINT``, a paper point's discharge job in developed flow, protocol included
(``discharge_step.py``: its checkpoint is made first, with this tree, if missing).

    python benchmarks/compare_revisions.py --baseline HEAD --rounds 3 --threads 1 2
    python benchmarks/compare_revisions.py --fill results/paper_points/fills/A_chi1_s1.fill \
        --threads 1 --warmup 500 --steps 2000
    python benchmarks/compare_revisions.py --column 1e5 --threads 1 --warmup 200 --steps 1000
    python benchmarks/compare_revisions.py --silo 1e5 --threads 1 --warmup 2000 --steps 1000
    python benchmarks/compare_revisions.py --discharge A_chi1_s1 --threads 1 --rounds 2 --steps 6000
"""
import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile

import compare_peers
from compare_reference import DEFAULT_BENCH, run_ours

REPO = pathlib.Path(__file__).resolve().parents[1]
HERE = pathlib.Path(__file__).resolve().parent


def run_on_fill(fill, orifice, threads, warmup, steps, env):
    """Particle-steps per second of fill_step.py on ``fill`` (``env``: the engine's PYTHONPATH)."""
    out = subprocess.run([sys.executable, str(HERE / "fill_step.py"), str(fill), "--orifice", str(orifice),
                          "--threads", str(threads), "--warmup", str(warmup), "--steps", str(steps)],
                         capture_output=True, text=True, check=True, env=env).stdout
    return float(out.strip().splitlines()[-1].split()[-1])


def run_discharge(point, threads, steps, env, prepare=False):
    """Job particle-steps per second of discharge_step.py on ``point`` (``env``: the engine's
    PYTHONPATH); ``prepare``: only make its checkpoint."""
    cmd = [sys.executable, str(HERE / "discharge_step.py"), "--point", point, "--threads", str(threads),
           "--steps", str(steps)] + (["--prepare"] if prepare else [])
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env).stdout
    if prepare:
        return None
    fields = dict(kv.split("=") for kv in out.split())
    return float(fields["job_particle_steps_per_s"])


def peer_case(problem, size, folder: pathlib.Path) -> pathlib.Path:
    """The case file of compare_peers.py's ``problem`` ('column' or 'silo') at ``size``."""
    (case_file, _, _), = compare_peers.prepare_cases([problem], [size], folder).values()
    return case_file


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
    ap.add_argument("--column", choices=["10k", "1e5"], help="time compare_peers.py's closed-bottom column instead")
    ap.add_argument("--silo", choices=["10k", "1e5"], help="time compare_peers.py's silo discharge instead")
    ap.add_argument("--discharge", metavar="POINT", help="time a paper point's discharge job (discharge_step.py) instead")
    args = ap.parse_args()
    if args.fill is not None and not args.fill.is_file():
        sys.exit(f"error: fill file {args.fill} not found")
    named = [f"--{key}" for key in ("fill", "column", "silo", "discharge") if getattr(args, key) is not None]
    if len(named) > 1:
        sys.exit(f"error: {' and '.join(named)} name {len(named)} problems; give one")
    with tempfile.TemporaryDirectory(prefix="silodem-baseline-") as tmp:
        wt = pathlib.Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(wt), args.baseline],
                       check=True)
        try:
            sides = {"baseline": wt / "src", "this tree": REPO / "src"}
            problem = "column" if args.column else "silo" if args.silo else None
            peer = peer_case(problem, args.column or args.silo, pathlib.Path(tmp)) if problem else None
            case = args.fill or (f"{problem} {args.column or args.silo}" if problem else args.case)
            if args.discharge:
                run_discharge(args.discharge, 1, args.steps, dict(os.environ, PYTHONPATH=str(REPO / "src")), prepare=True)
                case = f"the discharge job of {args.discharge} from its checkpoint"
            steps = f"{args.steps}" if args.discharge else f"{args.warmup}+{args.steps}"
            print(f"baseline {args.baseline}, case {case}, {steps} steps")
            print(f"{'threads':>7s} {'round':>5s} {'baseline':>10s} {'this tree':>10s} {'ratio':>6s}")
            for threads in args.threads:
                ratios = []
                for rnd in range(1, args.rounds + 1):
                    speed = {}
                    for name, src in sides.items():
                        env = dict(os.environ, PYTHONPATH=str(src))
                        if args.discharge:
                            speed[name] = run_discharge(args.discharge, threads, args.steps, env)
                        elif peer is not None:
                            speed[name] = compare_peers.run_silodem(peer, threads, args.warmup, args.steps, env)[0]
                        elif args.fill is not None:
                            speed[name] = run_on_fill(args.fill, args.orifice, threads, args.warmup, args.steps, env)
                        else:
                            speed[name] = run_ours(args.bench_dir, threads, args.warmup, args.steps, args.case, env=env)
                    ratios.append(speed["this tree"] / speed["baseline"])
                    print(f"{threads:7d} {rnd:5d} {speed['baseline']:10.4g} {speed['this tree']:10.4g} "
                          f"{ratios[-1]:6.3f}", flush=True)
                print(f"{threads:7d} {'median':>5s} {'':10s} {'':10s} {statistics.median(ratios):6.3f}")
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(wt)], check=False)


if __name__ == "__main__":
    main()
