"""Flow rate W of the benchmark kit's silo10k problem in silodem, LIGGGHTS 3.8 and YADE, against Eq. 8.

Each code runs the kit's problem (benchmarks/kit/README.md: 10,000 spheres r = 1 mm from the
shipped packing, orifice R = 7.5 mm open from t = 0, the paper's contact law, dt = t_c/50,
re-feeding below z = -20 mm) on 1 thread / 1 MPI rank, one code after the other, and records
the net crossings of z = 0 every 1000 steps (silodem: from its crossing log; LIGGGHTS: the
thermo rows of the kit's discharge.in; YADE: the HIST lines of the kit's discharge.py; both
through the kit's run.sh with KEEP_LOGS).

    python benchmarks/peer_flow_rate.py --codes silodem liggghts yade --crossings 1000 --yade-steps 120000 \
        --out reference/peer_flow_rate

(the shipped reduction, reference/peer_flow_rate/, ran it as two invocations into the same OUT:
``--codes yade --yade-steps 120000`` and ``--codes silodem liggghts --crossings 1000``; its
README names them).

Start-up rule, the same for every code: the series is cut into bins of RATE_BIN_STEPS
(5000 steps = 0.0157 s, about 50 crossings) and silodem's crossing-rate rule
(``silodem.discharge.steady_window_start``, the rule of ``discharge.transient_rate_bin``, with
at least RATE_MIN_CROSSINGS = 100 crossings in its earlier interval) opens the steady window
once the rate has stopped rising; everything before is dropped.  The steady window ends at the
last record that splits it into BLOCKS = 10 blocks of whole records.  W is the crossed mass
over the window's length (``silodem.summary.flow_rate``, the estimator of every W of the
project, here on the net crossings of each 1000-step interval), its error the standard error
of the 10 block rates.  Eq. 8 is ``siloflow.models.flow_rate_eq8`` at R' = R / r = 7.5.

Each code's series goes to OUT/series_<code>.csv (provenance on its '#' lines), and the
reduction of every series found in OUT to OUT/flow_rate.csv; ``--reduce-only`` rewrites that
from the series already there.  ``--crossings N`` sizes the runs: silodem runs until its steady
window holds N net crossings; LIGGGHTS and YADE run a fixed number of steps (``--steps``, by
default the steps silodem needed, from this invocation or from OUT/series_silodem.csv, plus
5 %; ``--yade-steps`` for YADE alone, which steps about 18 times slower).  The codes can also
run one per invocation into the same OUT (each series keeps its own command).
particle_steps_per_s counts the steps after the first WARM_STEPS = 2000 (run.sh's split), on
whatever load the machine carried.
"""
from __future__ import annotations

import argparse
import datetime
import math
import os
import pathlib
import platform
import re
import shlex
import subprocess
import sys
import tempfile
import time

import numpy as np

from silo_bench import DEFAULT_BENCH, load_case, make_system

CODES = ("silodem", "liggghts", "yade")
#: the codes' names in flow_rate.csv (siloflow.claims reads YADE's row as the paper's code)
NAME = {"silodem": "silodem", "liggghts": "LIGGGHTS", "yade": "YADE"}
RECORD_STEPS = 1000       # the decks' thermo / HIST period
WARM_STEPS = 2000         # steps before the timed part (run.sh's TRANSIENT_STEPS)
RATE_BIN_STEPS = 5000     # bin of the start-up rule
RATE_MIN_CROSSINGS = 100  # crossings its earlier interval must hold
BLOCKS = 10
CASE = "10k"
ORIFICE_RADIUS, GRAIN_RADIUS, RHO = 7.5e-3, 1.0e-3, 2400.0
GRAIN_MASS = 4.0 / 3.0 * math.pi * GRAIN_RADIUS**3 * RHO
HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
COLUMNS = ("code", "version", "steps", "t_start_s", "t_end_s", "steady_crossings", "W_kg_s", "W_err_kg_s",
           "W_over_eq8", "W_over_eq8_err", "particle_steps_per_s")


# ------------------------------------------------------------------------------ estimator
def eq8():
    """Eq. 8's W [kg/s] of the kit's problem (R' = R / r, r_e = r, the paper's phi_inf, alpha)."""
    from siloflow.models import flow_rate_eq8
    return float(flow_rate_eq8(ORIFICE_RADIUS / GRAIN_RADIUS, RHO, GRAIN_RADIUS))


def steady_start_index(net, bin_records=RATE_BIN_STEPS // RECORD_STEPS, min_crossings=RATE_MIN_CROSSINGS):
    """Index of the record that opens the steady window by silodem's crossing-rate rule, or None.

    net: net crossings at records 0, 1, ... (equally spaced, record 0 at the opening).  Bins of
    ``bin_records`` records; each bin's crossings stand for its mass (one grain size) and, as
    Poisson counts, for its sum of squared masses."""
    from silodem.discharge import steady_window_start
    net = np.asarray(net, dtype=float)
    nbins = (len(net) - 1) // bin_records
    counts = np.diff(net[: nbins * bin_records + 1 : bin_records])
    h = steady_window_start(counts, np.abs(counts), min_crossings=min_crossings)
    return None if h is None else h * bin_records


def flow_rate_series(t, net, start, mass=GRAIN_MASS, blocks=BLOCKS):
    """W [kg/s], its block error and the window (t_start, t_end, net crossings) of a net-crossing
    series from record ``start`` on.

    t, net: record times [s] (equally spaced) and net crossings there.  The window ends at the
    last record that leaves a whole number of records in each of ``blocks`` blocks; each
    interval's net crossings count as one event at its midpoint for silodem.summary.flow_rate."""
    from silodem.summary import flow_rate
    t, net = np.asarray(t, dtype=float), np.asarray(net, dtype=float)
    per_block = (len(t) - 1 - start) // blocks
    if per_block < 1:
        raise ValueError(f"{len(t) - 1 - start} records after the start-up: fewer than {blocks} blocks")
    end = start + blocks * per_block
    mid = 0.5 * (t[start:end] + t[start + 1 : end + 1])
    w, err, _ = flow_rate(mid, mass * np.diff(net[start : end + 1]), t[start], t[end], blocks)
    return w, err, (float(t[start]), float(t[end]), int(round(net[end] - net[start])))


def reduce_series(t, net):
    """The row of one series: start-up cut by the rule, W, error, W / Eq. 8."""
    start = steady_start_index(net)
    if start is None:
        raise RuntimeError("the crossing rate is still rising at the end of the series: run longer")
    w, err, (t0, t1, n) = flow_rate_series(t, net, start)
    ref = eq8()
    return dict(t_start_s=t0, t_end_s=t1, steady_crossings=n, W_kg_s=w, W_err_kg_s=err,
                W_over_eq8=w / ref, W_over_eq8_err=err / ref)


# ------------------------------------------------------------------------------ the codes
def run_silodem(bench, crossings, max_steps):
    """Net crossings every RECORD_STEPS steps of silodem on 1 thread until the steady window
    holds ``crossings`` (or ``max_steps``); returns (steps, t, net, particle-steps/s)."""
    import silodem
    silodem.set_threads(1)
    data, zlo, ztop = load_case(bench, CASE)
    sim = make_system(data, zlo, ztop)
    steps, net = [0], [0]
    wall = 0.0
    while steps[-1] < max_steps:
        t0 = time.perf_counter()
        sim.step(RECORD_STEPS)
        if steps[-1] >= WARM_STEPS:
            wall += time.perf_counter() - t0
        steps.append(sim.steps)
        net.append(net[-1] - int(np.sum(sim.pop_crossings()["direction"])))
        if steps[-1] % RATE_BIN_STEPS == 0:
            start = steady_start_index(net)
            if start is not None and net[-1] - net[start] >= crossings and (len(net) - 1 - start) % BLOCKS == 0:
                break
    steps = np.array(steps)
    return steps, steps * sim.dt, np.array(net), sim.n_particles * (steps[-1] - WARM_STEPS) / wall


def run_kit(bench, code, steps):
    """Net crossings every RECORD_STEPS steps of one reference code through the kit's run.sh
    (1 thread / 1 rank); returns (steps, t, net, particle-steps/s, run.sh's line)."""
    with tempfile.TemporaryDirectory() as keep:
        out = subprocess.run(["bash", str(bench / "run.sh"), code, CASE, "1", str(WARM_STEPS), str(steps - WARM_STEPS)],
                             capture_output=True, text=True, check=True, env={**os.environ, "KEEP_LOGS": keep}).stdout
        log = pathlib.Path(keep, "log.lammps" if code == "liggghts" else "screen.out").read_text()
    line = out.strip().splitlines()[-1]
    psps = float(re.search(r"particle_steps_per_s=([0-9.eE+-]+)", line).group(1))
    s, t, n = parse_liggghts(log) if code == "liggghts" else parse_yade(log)
    return s, t, n, psps, line


def _records(rows):
    """Rows (step, t, net) sorted by step, each step once, on the RECORD_STEPS grid from 0."""
    seen = {}
    for s, t, n in rows:
        if s % RECORD_STEPS == 0:
            seen[s] = (t, n)
    steps = np.array(sorted(seen))
    if len(steps) < 2 or steps[0] != 0 or np.any(np.diff(steps) != RECORD_STEPS):
        raise RuntimeError(f"records not every {RECORD_STEPS} steps from 0: {steps[:5]} ... {steps[-5:]}")
    return steps, np.array([seen[s][0] for s in steps]), np.array([seen[s][1] for s in steps])


def parse_liggghts(text):
    """(steps, t, net) from the thermo rows of discharge.in (step v_t atoms ke v_ncross cpu)."""
    num = r"[-+0-9.eE]+"
    rows = re.findall(rf"^\s*(\d+)\s+({num})\s+\d+\s+{num}\s+({num})\s+{num}\s*$", text, re.M)
    return _records((int(s), float(t), int(float(n))) for s, t, n in rows)


def parse_yade(text):
    """(steps, t, net) from discharge.py's HIST lines (iter time ncross walltime)."""
    rows = re.findall(r"^HIST (\d+) ([-+0-9.eE]+) (\d+) ", text, re.M)
    return _records((int(s), float(t), int(n)) for s, t, n in rows)


def version(code):
    if code == "silodem":
        return "silodem " + _git("rev-parse", "--short", "HEAD")
    out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", code], capture_output=True, text=True)
    return f"{NAME[code]} {out.stdout.strip() or 'unknown'} (Debian)"


def _git(*args):
    out = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


def machine():
    """`uname -a`, lscpu's model name and the number of logical CPUs."""
    uname = subprocess.run(["uname", "-a"], capture_output=True, text=True).stdout.strip() or " ".join(platform.uname())
    lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = re.search(r"^Model name:\s*(.+)$", lscpu, re.M)
    return f"{uname}; {model.group(1).strip() if model else 'unknown'}; {os.cpu_count()} logical CPUs"


# ------------------------------------------------------------------------------ files
def write_series(path, code, steps, t, net, psps, command, wall_s):
    head = [f"code={code}", f"version={version(code)}", f"command={command}",
            f"date={datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')}",
            f"git={_git('rev-parse', 'HEAD')}", f"machine={machine()}", f"particle_steps_per_s={psps:.4g}",
            f"wall_s={wall_s:.0f}"]
    with open(path, "w") as f:
        f.writelines(f"# {h}\n" for h in head)
        f.write("step,t_s,net_crossings\n")
        f.writelines(f"{s},{x:.9g},{n}\n" for s, x, n in zip(steps, t, net))


def read_series(path):
    """(meta dict from the '#' lines, steps, t, net)."""
    meta, rows = {}, []
    for line in open(path):
        if line.startswith("#"):
            k, _, v = line[2:].rstrip("\n").partition("=")
            meta[k] = v
        elif not line.startswith("step"):
            s, x, n = line.split(",")
            rows.append((int(s), float(x), int(n)))
    a = np.array(rows, dtype=float)
    return meta, a[:, 0].astype(int), a[:, 1], a[:, 2].astype(int)


def write_reduction(out):
    """OUT/flow_rate.csv from every OUT/series_<code>.csv; returns the rows."""
    rows, head = [], [f"Eq. 8 W = {eq8():.6g} kg/s (siloflow.models.flow_rate_eq8, R' = 7.5, r_e = 1 mm, rho = 2400)",
                      f"start-up: silodem.discharge.steady_window_start on bins of {RATE_BIN_STEPS} steps, "
                      f"min_crossings {RATE_MIN_CROSSINGS}; W: silodem.summary.flow_rate, {BLOCKS} blocks",
                      f"reduced by: python benchmarks/peer_flow_rate.py --reduce-only --out {out}"]
    for code in CODES:
        p = out / f"series_{code}.csv"
        if not p.is_file():
            continue
        meta, steps, t, net = read_series(p)
        name = NAME[code]
        rows.append(dict(code=name, version=f"{name} {meta['version'].split(' ', 1)[1]}", steps=int(steps[-1]),
                         **reduce_series(t, net), particle_steps_per_s=float(meta["particle_steps_per_s"])))
        head += [f"{name}: {k}={meta[k]}" for k in ("command", "date", "git", "machine", "wall_s")]
    with open(out / "flow_rate.csv", "w") as f:
        f.writelines(f"# {h}\n" for h in head)
        f.write(",".join(COLUMNS) + "\n")
        for r in rows:
            f.write(",".join(_fmt(r[c]) for c in COLUMNS) + "\n")
    return rows


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def window_study(t, net):
    """Relative block error of W over the first quarter, half, ... of the steady window."""
    start = steady_start_index(net)
    out = []
    for frac in (0.25, 0.5, 0.75, 1.0):
        end = start + int(frac * (len(t) - 1 - start))
        if end - start >= BLOCKS:
            w, err, (_, _, n) = flow_rate_series(t[: end + 1], net[: end + 1], start)
            out.append(f"{n} crossings: {100 * err / w:.2f} %")
    return "; ".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--codes", nargs="+", choices=CODES, default=list(CODES))
    ap.add_argument("--crossings", type=int, default=1000, help="net crossings in silodem's steady window")
    ap.add_argument("--steps", type=int, default=None,
                    help="steps of the LIGGGHTS and YADE runs (default: silodem's steps + 5 %%)")
    ap.add_argument("--yade-steps", type=int, default=None, help="steps of the YADE run (default: as --steps)")
    ap.add_argument("--max-steps", type=int, default=600_000, help="silodem's limit")
    ap.add_argument("--out", type=pathlib.Path, default=REPO / "reference" / "peer_flow_rate")
    ap.add_argument("--bench-dir", type=pathlib.Path, default=DEFAULT_BENCH)
    ap.add_argument("--reduce-only", action="store_true", help="only rewrite OUT/flow_rate.csv from the series in OUT")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    command = "python benchmarks/peer_flow_rate.py " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    if not args.reduce_only:
        for code in [c for c in CODES if c in args.codes]:     # one code at a time
            t0 = time.time()
            if code == "silodem":
                steps, t, net, psps = run_silodem(args.bench_dir, args.crossings, args.max_steps)
            else:
                n = args.yade_steps if code == "yade" and args.yade_steps else args.steps
                if n is None:
                    sil = args.out / "series_silodem.csv"
                    if not sil.is_file():
                        sys.exit("error: give --steps or run silodem first (its steps size the other runs)")
                    n = int(math.ceil(1.05 * read_series(sil)[1][-1] / RATE_BIN_STEPS)) * RATE_BIN_STEPS
                steps, t, net, psps, line = run_kit(args.bench_dir, code, n)
                print(line, flush=True)
            wall = time.time() - t0
            write_series(args.out / f"series_{code}.csv", code, steps, t, net, psps, command, wall)
            r = reduce_series(t, net)
            print(f"{code}: {steps[-1]} steps in {wall:.0f} s; window {r['t_start_s']:.4f}-{r['t_end_s']:.4f} s, "
                  f"{r['steady_crossings']} crossings, W = {r['W_kg_s']:.5f} +- {r['W_err_kg_s']:.5f} kg/s "
                  f"({100 * r['W_err_kg_s'] / r['W_kg_s']:.2f} %), W / Eq. 8 = {r['W_over_eq8']:.4f} "
                  f"+- {r['W_over_eq8_err']:.4f}; by window length: {window_study(t, net)}", flush=True)
    for r in write_reduction(args.out):
        print(",".join(_fmt(r[c]) for c in COLUMNS))


if __name__ == "__main__":
    main()
