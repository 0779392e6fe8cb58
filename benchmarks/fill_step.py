"""Engine speed on a settled fill of the campaign (e.g. the paper's points, 3.6e4-1.2e5 grains).

Loads a fill file written by ``silodem fill`` (or the workflow's ``results/.../fills``), opens
an orifice of radius ``--orifice`` at t = 0 (the fill's own time step and contact law), steps
``--warmup`` steps untimed and ``--steps`` timed, one call each, and prints one line: grains,
threads, steps, seconds, particle-steps per second.  At this scale the step is bound by main
memory (docs/performance.md, The engine at 1e5 grains), which the 10k reference problem of silo_bench.py
does not show.

    python benchmarks/fill_step.py results/paper_points/fills/A_chi1_s1.fill --orifice 0.015
"""
import argparse
import pathlib
import sys
import time

from silodem import OrificePlate, set_threads
from silodem.checkpoint import load_state


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("fill", type=pathlib.Path, help="fill file (silodem fill --out)")
    ap.add_argument("--orifice", type=float, default=0.015, help="orifice radius [m] (default 0.015)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--warmup", type=int, default=500, help="untimed steps after the orifice opens")
    ap.add_argument("--steps", type=int, default=2000, help="timed steps")
    args = ap.parse_args()
    if not args.fill.is_file():
        sys.exit(f"error: fill file {args.fill} not found (make one with silodem fill, or run the "
                 "paper_points target)")
    set_threads(args.threads)
    sim = load_state(args.fill, "fill").system
    sim.replace_wall(1, OrificePlate(orifice_radius=args.orifice))
    sim.crossing_plane_z = 0.0
    sim.step(args.warmup)
    start = time.perf_counter()
    sim.step(args.steps)
    spent = time.perf_counter() - start
    print("grains threads steps seconds particle_steps_per_s")
    print(f"{sim.n_particles} {args.threads} {args.steps} {spent:.3f} {sim.n_particles * args.steps / spent:.4g}")


if __name__ == "__main__":
    main()
