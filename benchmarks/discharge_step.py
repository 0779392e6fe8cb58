"""A paper point's discharge job in developed flow: the protocol's chunks over a fixed number of
steps, engine and protocol (crossings, reinsertion, probes, checks) together, as a job runs.

The discharge of a point of config/paper_points.yaml (default A_chi1_s1: case A's pure fines,
120,144 grains, R = 15 mm) is run once from its settled fill to ``--from-time`` seconds after
the orifice opened (0.04 s: past the start-up, grains reinserted at the steady rate) and kept
as a run checkpoint in benchmarks/.cache with its provenance (a JSON file beside it); every
later call, of this tree or of another revision (``compare_revisions.py --discharge``),
starts from it.  Making it pours the fill (about 4 min on 2 cores; ``--fill`` takes one
already made, e.g. results/paper_points/fills/A_chi1_s1.fill) and steps the discharge on one
thread (about 4 min).

Prints one line: grains, steps, the job's particle-steps per second (wall time of the chunks),
the engine's alone (its steps), and neighbour rebuilds per 1000 steps.  The first chunk is
not timed (on a cold kernel cache it compiles).

    python benchmarks/discharge_step.py --steps 6000
    python benchmarks/discharge_step.py --point A_chi0.5_s1 --from-time 0.05 --steps 3000
"""
import argparse
import datetime
import json
import pathlib
import platform
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parent
CACHE = HERE / ".cache"


def checkpoint_path(point: str, from_time: float) -> pathlib.Path:
    return CACHE / f"discharge_{point}_t{from_time:g}.checkpoint"


def point_spec(point: str):
    """The run spec of ``point`` in config/paper_points.yaml."""
    import yaml
    from silodem.spec import load_spec
    from siloflow.studies import paper_points_table

    config = yaml.safe_load((REPO / "config" / "paper_points.yaml").read_text())
    rows = {r["name"]: r for r in paper_points_table(config)}
    if point not in rows:
        sys.exit(f"error: --point {point!r} is not a point of config/paper_points.yaml: allowed are {sorted(rows)}")
    return load_spec(rows[point]["spec"]), rows[point]["spec"]


def make_checkpoint(point: str, from_time: float, fill_file, path: pathlib.Path) -> None:
    """Run ``point``'s discharge from its fill to ``from_time`` [s] and save it at ``path``."""
    import silodem
    from silodem.checkpoint import save_state
    from silodem.discharge import Discharge
    from silodem.filling import make_fill
    from silodem.provenance import provenance
    from silodem.runner import load_fill

    spec, values = point_spec(point)
    start = time.perf_counter()
    if fill_file is not None:
        fill = load_fill(fill_file, spec)
    else:
        print(f"pouring the fill of {point} (about 4 min on 2 cores)", flush=True)
        silodem.set_threads(2)
        fill = make_fill(spec)
    fill_s = time.perf_counter() - start
    silodem.set_threads(1)
    disc = Discharge(spec, fill)
    print(f"discharging {fill.system.n_particles} grains to t = {from_time} s on one thread, once", flush=True)
    start = time.perf_counter()
    while disc.t < from_time and disc.status == "running":
        disc.run_chunk()
    if disc.status != "running":
        sys.exit(f"error: the discharge ended ({disc.status}) at t = {disc.t:.4f} s, before --from-time")
    CACHE.mkdir(exist_ok=True)
    save_state(path, "checkpoint", spec.digest(), {"run": disc, "fill_wall_s": fill.wall_s})
    info = dict(provenance(), point=point, spec=values, from_time=from_time, fill_file=str(fill_file),
                fill_wall_s=round(fill_s, 1), discharge_wall_s=round(time.perf_counter() - start, 1),
                host=platform.node(), date=datetime.date.today().isoformat())
    path.with_suffix(".json").write_text(json.dumps(info, indent=1, default=str))


def measure(path: pathlib.Path, threads: int, steps: int) -> dict:
    """Job and engine particle-steps per second over ``steps`` steps of the saved discharge,
    after one untimed chunk."""
    import silodem
    from silodem.checkpoint import load_state

    silodem.set_threads(threads)
    disc = load_state(path, "checkpoint")["run"]
    sim = disc.sim
    engine = [0.0]
    step = sim.step

    def timed_step(n=1):
        t = time.perf_counter()
        step(n)
        engine[0] += time.perf_counter() - t

    disc.run_chunk()                 # untimed: compiles the kernels if the cache is cold
    sim.step = timed_step
    first, rebuilds, wall_first = disc.steps_run, sim.rebuilds, disc.wall_s
    while disc.steps_run - first < steps and disc.status == "running":
        disc.run_chunk()
    wall = disc.wall_s - wall_first                # the chunks' own wall time, as the run file's
    done = disc.steps_run - first
    return dict(grains=sim.n_particles, steps=done, job_particle_steps_per_s=sim.n_particles * done / wall,
                engine_particle_steps_per_s=sim.n_particles * done / engine[0],
                rebuilds_per_1000_steps=1000.0 * (sim.rebuilds - rebuilds) / done)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--point", default="A_chi1_s1", help="a point of config/paper_points.yaml")
    ap.add_argument("--from-time", type=float, default=0.04, help="discharge time [s] the timed steps start from")
    ap.add_argument("--steps", type=int, default=6000, help="timed steps (whole chunks)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--fill", type=pathlib.Path, help="the point's settled fill, if already made")
    ap.add_argument("--prepare", action="store_true", help="only make the checkpoint (if missing)")
    args = ap.parse_args()
    if args.fill is not None and not args.fill.is_file():
        sys.exit(f"error: fill file {args.fill} not found")
    if not args.from_time > 0:
        sys.exit(f"error: --from-time {args.from_time} must be > 0 s")
    path = checkpoint_path(args.point, args.from_time)
    if not path.is_file():
        make_checkpoint(args.point, args.from_time, args.fill, path)
    if args.prepare:
        return
    out = measure(path, args.threads, args.steps)
    print(" ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in out.items()))


if __name__ == "__main__":
    main()
