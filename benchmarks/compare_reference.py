"""Alternate silodem with LIGGGHTS (and optionally YADE) on the reference silo problem.

Runs A B A B ... in one invocation, because the machine is noisy, and prints the per-round
particle-steps per second and the ratio silodem / reference, then the median ratio.
Needs the benchmark kit (benchmarks/kit, or --bench-dir) and LIGGGHTS (`apt-get install -y
liggghts openmpi-bin`); YADE (`apt-get install -y yade`) only with --yade.

    python benchmarks/compare_reference.py --rounds 3 --threads 1 2 --warmup 2000 --steps 8000
"""
import argparse
import pathlib
import re
import shutil
import statistics
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_BENCH = HERE / "kit"


def psps(text: str) -> float:
    m = re.findall(r"particle_steps_per_s=([0-9.eE+]+)", text)
    if not m:
        raise RuntimeError(f"no particle_steps_per_s in output:\n{text}")
    return float(m[-1])


def run_ours(bench, threads, warmup, steps, case="10k", env=None):
    """Particle-steps per second of silo_bench.py (``env``: the environment, e.g. another
    PYTHONPATH for the engine)."""
    out = subprocess.run([sys.executable, str(HERE / "silo_bench.py"), "--bench-dir", str(bench),
                          "--case", case, "--threads", str(threads), "--warmup", str(warmup),
                          "--steps", str(steps)],
                         capture_output=True, text=True, check=True, env=env).stdout
    row = out.strip().splitlines()[-1].split()
    return float(row[5])


def run_reference(bench, code, threads, warmup, steps):
    out = subprocess.run(["bash", str(bench / "run.sh"), code, "10k", str(threads), str(warmup), str(steps)],
                         capture_output=True, text=True, check=True).stdout
    return psps(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=8000)
    ap.add_argument("--yade", action="store_true", help="also YADE (1000 + 2000 steps)")
    args = ap.parse_args()
    if not (args.bench_dir / "run.sh").is_file():
        sys.exit(f"error: {args.bench_dir}/run.sh not found; pass --bench-dir (the benchmark kit folder)")
    codes = ["liggghts"] + (["yade"] if args.yade else [])
    for code in codes:
        if shutil.which(code) is None:
            sys.exit(f"error: {code} is not installed (see the benchmark kit README)")
    ratios = {}
    print(f"{'round':>5s} {'threads':>7s} {'reference':>9s} {'silodem':>10s} {'reference':>10s} {'ratio':>6s}")
    for rnd in range(1, args.rounds + 1):
        for threads in args.threads:
            for code in codes:
                w, s = (args.warmup, args.steps) if code == "liggghts" else (1000, 2000)
                ours = run_ours(args.bench_dir, threads, w, s)
                ref = run_reference(args.bench_dir, code, threads, w, s)
                ratios.setdefault((code, threads), []).append(ours / ref)
                print(f"{rnd:5d} {threads:7d} {code:>9s} {ours:10.4g} {ref:10.4g} {ours / ref:6.2f}", flush=True)
    for (code, threads), r in ratios.items():
        print(f"median silodem/{code} at {threads} thread(s): {statistics.median(r):.2f} "
              f"(rounds: {', '.join(f'{x:.2f}' for x in r)})")


if __name__ == "__main__":
    main()
