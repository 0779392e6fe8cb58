"""Command line: ``silodem run``, ``silodem fill``, ``silodem info``, ``silodem snapshot``."""
from __future__ import annotations

import argparse
import json
import sys

from .silo import BlowUpError
from .spec import SpecError, load_spec


def _common(p):
    p.add_argument("spec", help="run spec (YAML); keys and defaults in silodem.spec.DEFAULTS")
    p.add_argument("--out", required=True, help="output file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one spec key, e.g. --set chi_f=0.16 --set discharge.max_time=2 (repeatable)")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="silodem", description="DEM silo discharge of binary granular mixtures "
                                 "(Madrid, Asencio & Maza, PRE 96, 022904, 2017)")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="fill (or load a fill), discharge with reinsertion, write the netCDF run file")
    _common(p)
    p.add_argument("--fill", help="settled fill made by 'silodem fill' with the same material spec")
    p.add_argument("--fresh", action="store_true", help="ignore an existing checkpoint of --out")
    p = sub.add_parser("fill", help="make and save the settled fill of a spec")
    _common(p)
    p = sub.add_parser("info", help="short summary of a run file")
    p.add_argument("run", help="netCDF file written by 'silodem run'")
    p = sub.add_parser("snapshot", help="export a fill's grains to extended XYZ (OVITO, ParaView)")
    p.add_argument("fill", help="fill file written by 'silodem fill'")
    p.add_argument("--out", required=True, help="output .xyz file")
    args = ap.parse_args(argv)
    try:
        if args.command == "info":
            print(info(args.run))
            return 0
        if args.command == "snapshot":
            from .checkpoint import load_state
            from .snapshot import write_xyz
            f = load_state(args.fill, "fill")
            write_xyz(args.out, f.system.positions, f.system.radii, f.species, f.system.time)
            return 0
        from . import set_threads
        from .progress import Progress
        from . import runner
        spec = load_spec(args.spec, args.overrides)
        for w in spec.warnings:
            print(f"warning: {w}", file=sys.stderr)
        if args.threads is not None:
            set_threads(args.threads)
        progress = Progress(quiet=args.quiet)
        if args.command == "fill":
            runner.fill(spec, args.out, progress)
        else:
            runner.run(spec, args.out, fill_path=args.fill, progress=progress, fresh=args.fresh)
        return 0
    except (SpecError, ValueError, FileNotFoundError) as exc:
        print(f"silodem: error: {exc}", file=sys.stderr)
        return 2
    except BlowUpError as exc:
        print(f"silodem: the simulation blew up: {exc}; the last checkpoint (if any) is kept",
              file=sys.stderr)
        return 3


def info(path) -> str:
    """Human summary of a run file: grains, crossings, W with its error, clog status."""
    import xarray as xr
    from .summary import flow_rate
    with xr.open_dataset(path) as ds:
        a = ds.attrs
        d = json.loads(a["derived"])
        lines = [f"{path}: {a['status']}, {a['n_particles']} grains ({d['n_fine']} fine, {d['n_coarse']} coarse), "
                 f"chi_f = {d['fine_mass_fraction_actual']:.3f}, R/r_e = {d['R_over_r_e']:.2f}",
                 f"discharge {a['discharge_time_s']:.4f} s, {ds.sizes['crossing']} crossings, "
                 f"{a['steady_crossings']} in the steady window from {a['steady_start_s']:.4f} s"]
        t, m, down = ds.crossing_time.values, ds.mass.values, ds.direction.values < 0
        if a["steady_crossings"] >= 10 and a["steady_end_s"] > a["steady_start_s"]:
            w, err, _ = flow_rate(t[down], m[down], a["steady_start_s"], a["steady_end_s"])
            lines.append(f"W = {w:.5g} +- {err:.2g} kg/s (5 block averages)")
        lines.append(f"clogs: {a['n_clogs']}" + (" (run ended clogged)" if a["clogged"] else ""))
        lines.append(f"speed: {a['particle_steps_per_s']:.3g} particle-steps/s, {a['wall_clock_s']:.1f} s wall; "
                     f"silodem {a['silodem_version']} (results version {a['results_version']}), git {a['git_revision']}")
        warnings = json.loads(a["warnings"])
        lines += [f"warning: {w}" for w in warnings]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
