"""Where a time step goes: each kernel of the step timed separately on the reference problem.

Replays ``silodem.integrator.advance`` step by step from Python (the same kernels, in the same
order), timing each one, after the warm-up of ``silo_bench.py``.  The Python call overhead
(a few microseconds a kernel) is included in each line; the total is compared with the
compiled loop's own time per step.

    python benchmarks/profile_step.py --threads 2 --steps 2000
"""
import argparse
import pathlib
import time

import numpy as np

import silodem
from silodem.forces import RADIUS, all_pair_forces, particle_forces
from silodem.integrator import kick_drift, scan
from silodem.neighbours import rebuild, slot_particles

from silo_bench import DEFAULT_BENCH, load_case, make_system


def profile(sim, steps):
    """Seconds spent in each kernel over ``steps`` steps (dict), and rebuild count."""
    s = sim
    par = s.contact.as_array()
    n = s.n_particles
    disp2 = np.empty(n)
    flag = np.empty(n, dtype=np.uint8)
    half_skin2 = (0.5 * s.skin) ** 2
    spent = dict.fromkeys(["kick_drift", "scan", "rebuild", "pair_forces", "particle_forces"], 0.0)
    nreb = 0
    wpart = slot_particles(s._wstart)
    clock = time.perf_counter
    for k in range(steps):
        t = s.time + k * s.dt
        t0 = clock()
        kick_drift(s._pos, s._vel, s._omg, s._frc, s._trq, s._scal, s._zprev, s._xref, disp2,
                   flag, s.dt, s.crossing_plane_z, s.refeed_below)
        t1 = clock()
        maxd2, s._ev_f, s._ev_i, s._nev = scan(
            t, s.dt, s._pos, s._vel, s._ids, s._zprev, disp2, flag, s.crossing_plane_z,
            s.refeed_below, s.refeed_shift, s._start, s._rstart, s._rpair, s._hist, s._wstart,
            s._wsp, s._ev_f, s._ev_i, s._nev)
        t2 = clock()
        if maxd2 > half_skin2:
            (s._start, s._pi, s._pj, s._rstart, s._rpair, s._hist, s._wstart, s._wslot,
             s._wsp, s._wdel, lost) = rebuild(s._cell_size, s.skin, s._pos, s._vel, s._omg, s._frc,
                                              s._trq, s._scal, s._ids, s._wtype, s._wpar, s._xref,
                                              s._start, s._pj, s._hist, s._wstart, s._wslot, s._wsp)
            npair = s._pi.size
            s._pf = np.empty((3, npair))
            s._pt = np.empty((3, npair))
            s._pdel = np.empty(npair)
            wpart = slot_particles(s._wstart)
            nreb += 1
        t3 = clock()
        all_pair_forces(s._pi, s._pj, s._pos, s._vel, s._omg, s._scal[RADIUS], s._hist, s._pf,
                    s._pt, s._pdel, par, s.dt)
        t4 = clock()
        particle_forces(s._pos, s._vel, s._omg, s._frc, s._trq, s._scal, s._start, s._rstart,
                        s._rpair, s._pf, s._pt, s._pdel, s._wstart, wpart, s._wslot, s._wtype,
                        s._wpar, s._wsp, s._wdel,
                        s.wall_contact.as_array(), s.gravity, s.dt, 0.5 * s.dt)
        t5 = clock()
        for name, a, b in (("kick_drift", t0, t1), ("scan", t1, t2), ("rebuild", t2, t3),
                           ("pair_forces", t3, t4), ("particle_forces", t4, t5)):
            spent[name] += b - a
    s.steps += steps
    s.time += steps * s.dt
    return spent, nreb


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH)
    ap.add_argument("--case", default="10k", choices=["10k", "40k"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--warmup", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    silodem.set_threads(args.threads)
    data, zlo, ztop = load_case(args.bench_dir, args.case)
    sim = make_system(data, zlo, ztop)
    sim.step(args.warmup)
    t0 = time.perf_counter()
    sim.step(args.steps)
    compiled = (time.perf_counter() - t0) / args.steps
    spent, nreb = profile(sim, args.steps)
    total = sum(spent.values()) / args.steps
    print(f"N={sim.n_particles} threads={args.threads} pairs={sim._pi.size} "
          f"rebuilds={nreb} in {args.steps} steps")
    print(f"{'kernel':16s} {'us/step':>9s} {'share':>6s} {'ns/particle':>12s}")
    for name, sec in spent.items():
        per = sec / args.steps
        print(f"{name:16s} {per * 1e6:9.1f} {per / total:6.1%} {per / sim.n_particles * 1e9:12.2f}")
    print(f"{'sum (Python loop)':16s} {total * 1e6:9.1f}")
    print(f"{'compiled advance':16s} {compiled * 1e6:9.1f}")


if __name__ == "__main__":
    main()
