"""silodem beside LAMMPS and LIGGGHTS on the same two problems, at about 1e4 and 1e5 grains.

The first problem is the closed-bottom column: a settled packing of glass spheres (r = 1 mm, rho =
2400 kg/m^3) at rest under gravity in the silo's cylinder on a flat floor (no orifice), with
analytic walls in every code, the paper's contact law (k_n = 2000 N/m, k_t = 2/7 k_n,
gamma_n = 0.03 and gamma_t = 0.02 N s/m absolute, mu = 0.55, walls alike), dt = t_c / 50
(t_c = pi sqrt(m_eff / k_n)), Verlet skin 0.2 r and a rebuild once a grain has moved half of
it.  LAMMPS's granular walls (fix wall/gran: planes, cylinders) have no plate with an orifice,
so the second problem, the silo discharge, runs in silodem and LIGGGHTS only: the same
packing with the orifice open from t = 0 (R = 7.5 mm at 10k, the paper's 15 mm at 1e5),
grains re-fed at the top once 20 mm below the plate (LIGGGHTS: a periodic z box, mesh walls
of 64 segments, liggghts/discharge.in of the kit; silodem: analytic walls).

Sizes:
  10k  the benchmark kit's 10,000-grain packing (R_S = 22.5 mm, 48 mm tall);
  1e5  case A's pure fines (chi_f = 1) in the paper's silo (R_S = 32.2 mm, 0.2575 m fill,
       about 1.2e5 grains) poured and settled by silodem's own fill (config/paper_points.yaml,
       point A, seed 1), made once (about 4 min on 2 cores) and kept in benchmarks/.cache.

Codes (each measured in a fresh process, the rounds alternating between them):
  silodem                 this engine (threads: numba threads);
  lammps-hooke-history    LAMMPS, pair_style gran/hooke/history (its damping, a rate, is the
                          absolute gamma over the pair's reduced mass: monodisperse, the same
                          law) with fix wall/gran (threads: MPI ranks split in z);
  lammps-granular         LAMMPS, pair_style granular: hooke, linear_history, velocity damping;
  liggghts                LIGGGHTS 3.8, hooke/stiffness, tangential history, absolute damping,
                          primitive walls (MPI ranks).
Installing the peers: `python -m pip install -r benchmarks/requirements-peers.txt` (LAMMPS
and MPICH wheels); `apt-get install -y liggghts openmpi-bin`.  A code that is missing is named
and left out.  The tangential cap differs: silodem compares the elastic tangential force with
mu F_n (as LIGGGHTS), LAMMPS the total one; in a bed at rest the difference is immaterial to
the cost.

Prints one line per run (particle-steps per second, contacts per grain), then per problem,
size and thread count the median over the rounds and silodem's ratio to each code (the median of the
per-round ratios).

    python benchmarks/compare_peers.py                            # both problems and sizes, 1 and 2 threads, 3 rounds
    python benchmarks/compare_peers.py --problems column --sizes 10k --threads 1 --rounds 2 \
        --codes silodem lammps-hooke-history
"""
import argparse
import datetime
import json
import math
import os
import pathlib
import platform
import re
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time

import numpy as np

from discharge_step import point_spec
from silo_bench import DEFAULT_BENCH as KIT, load_case

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(KIT / "common"))
import make_geom  # noqa: E402  (the kit's mesh writer)
from silo_params import RS as KIT_SILO_RADIUS  # noqa: E402
CACHE = HERE / ".cache"
CODES = ("silodem", "lammps-hooke-history", "lammps-granular", "liggghts")
RHO, KN, GAMMA_N, GAMMA_T, MU = 2400.0, 2000.0, 0.03, 0.02, 0.55
KT = 2.0 / 7.0 * KN
SKIN_FRACTION = 0.2
SIZES = {"10k": dict(warmup=1000, steps=4000), "1e5": dict(warmup=200, steps=1000)}
PROBLEMS = ("column", "silo")
#: the silo discharge: orifice radius [m] per size, its start-up (untimed steps), the re-feeding
#: plane below the plate and the headroom above the packing [m]
ORIFICE = {"10k": 7.5e-3, "1e5": 15e-3}
SILO_WARMUP = 2000
REFEED_BELOW, HEADROOM = -0.02, 0.02
SILO_CODES = ("silodem", "liggghts")


# ------------------------------------------------------------------ the packings
def kit_packing():
    """The kit's 10,000-grain packing: (N, 4) x y z r [m] and the silo radius [m]."""
    return load_case(KIT, "10k")[0], KIT_SILO_RADIUS


def paper_packing():
    """Case A's pure fines in the paper's silo, settled by silodem's fill (made once, cached):
    (N, 4) x y z r [m] and the silo radius [m]."""
    path = CACHE / "column_A_chi1_s1.npz"
    if not path.is_file():
        make_paper_packing(path)
    with np.load(path) as f:
        return np.column_stack([f["positions"], f["radii"]]), float(f["silo_radius"])


def make_paper_packing(path: pathlib.Path):
    """Pour and settle point A at chi_f = 1, seed 1 of config/paper_points.yaml with silodem's
    fill (2 threads) and save its positions and radii with their provenance."""
    import silodem
    from silodem.filling import make_fill
    from silodem.provenance import provenance

    spec, values = point_spec("A_chi1_s1")
    print(f"making the 1e5 packing (point A_chi1_s1 of config/paper_points.yaml), once: "
          f"about 4 min on 2 cores, kept in {path}", flush=True)
    silodem.set_threads(min(2, os.cpu_count() or 1))
    start = time.perf_counter()
    fill = make_fill(spec)
    spent = time.perf_counter() - start
    system = fill.system
    info = dict(provenance(), fill_spec=values, fill_wall_s=round(spent, 1), host=platform.node(),
                date=datetime.date.today().isoformat())
    CACHE.mkdir(exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, positions=system.positions, radii=system.radii,
                        silo_radius=float(values["silo_radius"]), provenance=json.dumps(info, default=str))
    tmp.replace(path)
    print(f"made {system.n_particles} grains in {spent:.0f} s", flush=True)


def column_parameters(data, silo_radius) -> dict:
    """The shared parameters of one column: time step, skin, damping rates for LAMMPS."""
    r = float(data[:, 3].min())
    if not np.allclose(data[:, 3], r):
        sys.exit("error: the peer comparison needs one grain size (LAMMPS's gran/hooke/history damping "
                 "is a rate: equal to silodem's absolute damping only for one reduced mass)")
    m = 4.0 / 3.0 * math.pi * r**3 * RHO
    m_pair = m / 2.0
    return dict(n=len(data), radius=r, silo_radius=silo_radius, dt=math.pi * math.sqrt(m_pair / KN) / 50.0,
                skin=SKIN_FRACTION * r, gn_rate=GAMMA_N / m_pair, gt_rate=GAMMA_T / m_pair,
                gn_rate_wall=GAMMA_N / m, gt_rate_wall=GAMMA_T / m)


def write_data_file(path, data, silo_radius, zlo=-0.002, ztop=None):
    """The packing as a LAMMPS/LIGGGHTS data file (atom_style sphere/granular: id type
    diameter density x y z) in a box around the silo from zlo to ztop [m] (default: 5 mm above
    the packing)."""
    half = silo_radius + 2e-3
    top = float((data[:, 2] + data[:, 3]).max()) + 5e-3 if ztop is None else ztop
    with open(path, "w") as f:
        f.write("settled packing (benchmarks/compare_peers.py)\n\n")
        f.write(f"{len(data)} atoms\n1 atom types\n\n")
        f.write(f"{-half} {half} xlo xhi\n{-half} {half} ylo yhi\n{zlo} {top} zlo zhi\n\nAtoms\n\n")
        for k, (x, y, z, r) in enumerate(data.tolist()):
            f.write(f"{k + 1} 1 {2 * r!r} {RHO} {x!r} {y!r} {z!r}\n")


def write_silo_case(folder: pathlib.Path, data, silo_radius, orifice_radius, ztop):
    """LIGGGHTS's silo discharge inputs in ``folder``: packing.data (box periodic in z from
    REFEED_BELOW to ztop) and the STL meshes of the cylinder and the plate with its orifice."""
    folder.mkdir(parents=True, exist_ok=True)
    write_data_file(folder / "packing.data", data, silo_radius, zlo=REFEED_BELOW, ztop=ztop)
    make_geom.write_stl(str(folder / "cyl.stl"), make_geom.cylinder(ztop - 1e-3, radius=silo_radius), "cyl")
    make_geom.write_stl(str(folder / "bottom.stl"), make_geom.annulus(orifice_radius, silo_radius + 1e-3), "bottom")


# ------------------------------------------------------------------ one run of each code
def measure_silodem(case_file, threads, warmup, steps):
    """Particle-steps per second of silodem on the column or silo in ``case_file`` (this
    process; orifice_radius 0: the closed column)."""
    import silodem
    silodem.set_threads(threads)
    with np.load(case_file) as f:
        pos, rad, rs = f["positions"], f["radii"], float(f["silo_radius"])
        orifice, ztop = float(f["orifice_radius"]), float(f["ztop"])
    par = column_parameters(np.column_stack([pos, rad]), rs)
    refeed = dict(crossing_plane_z=0.0, refeed_below=REFEED_BELOW, refeed_shift=ztop - REFEED_BELOW) if orifice else {}
    sim = silodem.System(positions=pos, radii=rad, densities=RHO, contact=silodem.PAPER_CONTACT,
                         walls=[silodem.Cylinder(rs), silodem.OrificePlate(orifice_radius=orifice)],
                         dt=par["dt"], skin=par["skin"], **refeed)
    sim.step(warmup)
    start = time.perf_counter()
    sim.step(steps)
    spent = time.perf_counter() - start
    contacts = 2.0 * len(sim.contacts()["i"]) / sim.n_particles
    print(f"particle_steps_per_s={sim.n_particles * steps / spent:.6g} contacts_per_grain={contacts:.3f}")


def scripts_dir() -> pathlib.Path:
    return pathlib.Path(sysconfig.get_path("scripts"))


def peer_command(code, deck_vars, threads, log, problem="column"):
    """The command line of one LAMMPS or LIGGGHTS run, or None if that code is not installed."""
    if code.startswith("lammps"):
        lmp, mpiexec = scripts_dir() / "lmp", scripts_dir() / "mpiexec"
        if not (lmp.is_file() and mpiexec.is_file()):
            return None
        deck = KIT / "lammps" / ("column_hooke_history.in" if code == "lammps-hooke-history" else "column_granular.in")
        head = [str(mpiexec), "-n", str(threads), str(lmp)]
    else:
        liggghts = shutil.which("liggghts")
        mpirun = shutil.which("mpirun.openmpi") or shutil.which("mpirun")
        if liggghts is None or mpirun is None:
            return None
        deck = KIT / "liggghts" / ("column.in" if problem == "column" else "discharge.in")
        head = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(threads), liggghts]
    args = [a for k, v in deck_vars.items() for a in ("-var", k, str(v))]
    # the screen output to a file: LIGGGHTS's mesh walls crash with -screen none
    return head + ["-in", str(deck), *args, "-log", str(log), "-screen", f"{log}.screen"]


def peer_vars(code, par, data_file, threads, warmup, steps, problem="column") -> dict:
    """The -var values of one run: for the silo (LIGGGHTS's discharge.in), ``data_file`` is the
    case folder of write_silo_case."""
    if problem == "silo":
        return dict(CASE=data_file, PX=threads, NTRANS=warmup, NSTEADY=steps, SKIN=par["skin"])
    common = dict(DATA=data_file, SKIN=par["skin"], DT=par["dt"], KN=KN, KT=KT, MU=MU, RS=par["silo_radius"],
                  PZ=threads, NWARM=warmup, NSTEPS=steps)
    if code == "lammps-hooke-history":
        return dict(common, GN=par["gn_rate"], GT=par["gt_rate"], GNW=par["gn_rate_wall"], GTW=par["gt_rate_wall"])
    if code == "lammps-granular":
        return dict(common, ETAN=GAMMA_N, XGT=GAMMA_T / GAMMA_N)
    return dict(common, GN=GAMMA_N, GT=GAMMA_T)


def parse_log(text: str):
    """(particle-steps per second, contacts per grain or nan) of the last run in a LAMMPS or
    LIGGGHTS log."""
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", text)
    if not loops:
        raise RuntimeError(f"no 'Loop time' line in the log:\n{text[-2000:]}")
    secs, steps, atoms = loops[-1]
    contacts = float("nan")
    rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$", text, re.M)
    if rows:
        contacts = float(rows[-1][3]) / int(atoms)
    return int(atoms) * int(steps) / float(secs), contacts


def run_silodem(case_file, threads, warmup, steps, env=None):
    """(particle-steps per second, contacts per grain) of silodem on ``case_file`` in a fresh
    process (``env``: its environment, e.g. another PYTHONPATH for the engine)."""
    out = subprocess.run([sys.executable, __file__, "--measure-silodem", str(case_file), "--threads",
                          str(threads), "--warmup", str(warmup), "--steps", str(steps)],
                         capture_output=True, text=True, check=True, env=env).stdout
    fields = dict(kv.split("=") for kv in out.split()[-2:])
    return float(fields["particle_steps_per_s"]), float(fields["contacts_per_grain"])


def run_one(code, case_file, data_file, par, threads, warmup, steps, work, problem="column"):
    """(particle-steps per second, contacts per grain) of one run of ``code`` in a fresh process."""
    if code == "silodem":
        return run_silodem(case_file, threads, warmup, steps)
    log = work / f"{code}.log"
    cmd = peer_command(code, peer_vars(code, par, data_file, threads, warmup, steps, problem), threads, log, problem)
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=work)
    if done.returncode != 0:
        raise RuntimeError(f"{code} failed ({' '.join(cmd)}):\n{done.stdout[-2000:]}{done.stderr[-2000:]}"
                           f"{log.read_text()[-2000:] if log.is_file() else ''}")
    return parse_log(log.read_text())


# ------------------------------------------------------------------ the comparison
def prepare_cases(problems, sizes, work: pathlib.Path) -> dict:
    """{(problem, size): (silodem's case file, the peers' input, parameters)} in ``work``."""
    cases = {}
    for size in sizes:
        data, rs = kit_packing() if size == "10k" else paper_packing()
        par = column_parameters(data, rs)
        ztop = float((data[:, 2] + data[:, 3]).max()) + HEADROOM
        for problem in problems:
            orifice = ORIFICE[size] if problem == "silo" else 0.0
            case_file = work / f"{problem}{size}.npz"
            np.savez(case_file, positions=data[:, :3], radii=data[:, 3], silo_radius=rs, orifice_radius=orifice,
                     ztop=ztop)
            if problem == "column":
                peer_input = work / f"column{size}.data"
                write_data_file(peer_input, data, rs)
            else:
                peer_input = work / f"silo{size}"
                write_silo_case(peer_input, data, rs, orifice, ztop)
            cases[problem, size] = (case_file, peer_input, par)
    return cases


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problems", nargs="+", default=list(PROBLEMS), choices=PROBLEMS)
    ap.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES))
    ap.add_argument("--codes", nargs="+", default=list(CODES), choices=CODES)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--warmup", type=int, help="untimed steps (default: column 1000 at 10k, 200 at 1e5; silo 2000)")
    ap.add_argument("--steps", type=int, help="timed steps (default: 4000 at 10k, 1000 at 1e5)")
    ap.add_argument("--measure-silodem", type=pathlib.Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure_silodem:
        return measure_silodem(args.measure_silodem, args.threads[0], args.warmup, args.steps)
    if "silodem" not in args.codes:
        sys.exit("error: --codes must include silodem (the ratios are silodem's to each code)")
    codes = ["silodem"]
    for code in (c for c in args.codes if c != "silodem"):
        if peer_command(code, {}, 1, "x") is None:
            print(f"note: {code} is not installed, left out (see this script's doc)", file=sys.stderr)
        else:
            codes.append(code)
    results = {}
    with tempfile.TemporaryDirectory(prefix="silodem-peers-") as tmp:
        cases = prepare_cases(args.problems, args.sizes, pathlib.Path(tmp))
        print(f"{'round':>5s} {'problem':>7s} {'size':>5s} {'N':>7s} {'threads':>7s} {'code':>21s} {'steps':>6s} "
              f"{'particle_steps/s':>16s} {'contacts/grain':>14s}", flush=True)
        for rnd in range(args.rounds):
            order = codes[rnd % len(codes):] + codes[:rnd % len(codes)]   # alternate who goes first
            for (problem, size), (case_file, peer_input, par) in cases.items():
                default_warmup = SILO_WARMUP if problem == "silo" else SIZES[size]["warmup"]
                warmup = args.warmup if args.warmup is not None else default_warmup
                steps = args.steps if args.steps is not None else SIZES[size]["steps"]
                for threads in args.threads:
                    for code in order:
                        if problem == "silo" and code not in SILO_CODES:
                            continue
                        speed, contacts = run_one(code, case_file, peer_input, par, threads, warmup, steps,
                                                  pathlib.Path(tmp), problem)
                        results.setdefault((problem, size, threads), {}).setdefault(code, []).append(speed)
                        print(f"{rnd + 1:5d} {problem:>7s} {size:>5s} {par['n']:7d} {threads:7d} {code:>21s} "
                              f"{steps:6d} {speed:16.4g} {contacts:14.3f}", flush=True)
    print()
    print(f"{'problem':>7s} {'size':>5s} {'threads':>7s} {'code':>21s} {'median particle_steps/s':>23s} "
          f"{'silodem / code (median of rounds)':>34s}  rounds")
    for (problem, size, threads), by_code in results.items():
        ours = by_code["silodem"]
        for code, speeds in by_code.items():
            ratios = [a / b for a, b in zip(ours, speeds)]
            print(f"{problem:>7s} {size:>5s} {threads:7d} {code:>21s} {statistics.median(speeds):23.4g} "
                  f"{statistics.median(ratios):34.2f}  {', '.join(f'{r:.2f}' for r in ratios)}")


if __name__ == "__main__":
    main()
