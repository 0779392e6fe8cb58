"""Command line: ``silodem run``, ``silodem fill``, ``silodem info``, ``silodem snapshot``.

Every expected fault ends in one line ``silodem: error: ...`` (or ``silodem: interrupted:``)
and an exit code listed in ``EPILOG``, never in a traceback.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

from .spec import load_spec

class RunFileError(ValueError):
    """A file given to 'silodem info' that is not a complete run file."""


EPILOG = """\
'silodem run' and 'silodem fill' write OUT.checkpoint every checkpoint.interval_wall_s (60 s)
of wall time; the same command started again (after kill -9, Ctrl-C, a time limit) resumes
from it and ends with the same file as an uninterrupted one (--fresh ignores it; a run that
makes its own fill checkpoints only its discharge).
exit codes: 0 done; 2 bad input (spec, paths, files, memory) or a file that could not be
written; 3 the simulation failed (blow-up, fill not settled); 130 interrupted (Ctrl-C)."""


def _common(p):
    p.add_argument("spec", help="run spec (YAML); keys and defaults in silodem.spec.DEFAULTS")
    p.add_argument("--out", required=True, help="output file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one spec key, e.g. --set chi_f=0.16 --set discharge.max_time=2 (repeatable)")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def main(argv=None) -> int:
    from . import __version__
    ap = argparse.ArgumentParser(prog="silodem", description="DEM silo discharge of binary granular mixtures "
                                 "(Madrid, Asencio & Maza, PRE 96, 022904, 2017)", epilog=EPILOG,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"silodem {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="fill (or load a fill), discharge with reinsertion, write the netCDF run file",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    _common(p)
    p.add_argument("--fill", help="settled fill made by 'silodem fill' with the same material spec")
    p.add_argument("--fresh", action="store_true", help="ignore an existing checkpoint of --out")
    p = sub.add_parser("fill", help="make and save the settled fill of a spec",
                       epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    _common(p)
    p.add_argument("--fresh", action="store_true", help="ignore an existing checkpoint of --out")
    p = sub.add_parser("info", help="short summary of a run file")
    p.add_argument("run", help="netCDF file written by 'silodem run'")
    p = sub.add_parser("snapshot", help="export a fill's grains to extended XYZ (OVITO, ParaView)")
    p.add_argument("fill", help="fill file written by 'silodem fill'")
    p.add_argument("--out", required=True, help="output .xyz file")
    args = ap.parse_args(argv)
    try:
        _command(args)
        return 0
    except BaseException as exc:
        text, code = describe(exc)
        if code is None:
            raise
        print(text, file=sys.stderr)
        return code


def describe(exc: BaseException) -> tuple[str, int | None]:
    """The one-line message and exit code of an expected fault (code None: unexpected)."""
    from .silo import BlowUpError
    if isinstance(exc, KeyboardInterrupt):
        return f"silodem: interrupted: {exc or 'nothing is kept'}", getattr(exc, "code", 130)
    if isinstance(exc, BlowUpError):
        return f"silodem: the simulation blew up: {exc}; the last checkpoint (if any) is kept", 3
    if isinstance(exc, RuntimeError):
        return f"silodem: error: {exc}", 3
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        return f"silodem: error: {exc.strerror}: {exc.filename}", 2
    if isinstance(exc, (OSError, ValueError)):
        return f"silodem: error: {exc}", 2
    return "", None


def _command(args) -> None:
    if args.command == "info":
        print(info(args.run))
        return
    if args.command == "snapshot":
        from .checkpoint import load_state
        from .preflight import check_writable
        from .snapshot import write_xyz
        check_writable(args.out, "snapshot")
        f = load_state(args.fill, "fill")
        write_xyz(args.out, f.system.positions, f.system.radii, f.species, f.system.time)
        return
    from . import runner, set_threads
    from .progress import Progress
    spec = load_spec(args.spec, args.overrides)
    for w in spec.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.threads is not None:
        set_threads(args.threads)
    progress = Progress(quiet=args.quiet)
    if args.command == "fill":
        runner.fill(spec, args.out, progress, fresh=args.fresh)
    else:
        runner.run(spec, args.out, fill_path=args.fill, progress=progress, fresh=args.fresh)


def info(path) -> str:
    """Human summary of a run file: grains, crossings, W with its error, clog status; raises
    ValueError for a file that is not a complete run file."""
    import xarray as xr
    from .output import RUN_TITLE
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"run file {path} not found")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            if ds.attrs.get("title") != RUN_TITLE:
                raise RunFileError(f"{path} is a netCDF file but not a silodem run file (its title is not "
                                 f"{RUN_TITLE!r}); 'silodem info' reads files written by 'silodem run'")
            return _summary(path, ds)
    except RunFileError:
        raise
    except (OSError, RuntimeError, KeyError, AttributeError, TypeError, ValueError) as exc:
        raise RunFileError(f"{path} is not a complete silodem run file ({type(exc).__name__}: {exc}); "
                         "'silodem info' reads files written by 'silodem run'") from None


def _summary(path, ds) -> str:
    from .summary import flow_rate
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
