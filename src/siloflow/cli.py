"""Command line: ``siloflow predict`` (the flow rate of a mixture through an orifice from a
results folder's fitted constants or the paper's; siloflow.predict) and ``siloflow
compare-points`` (two paper-points tables of the same runs, run by run:
siloflow.paper_points.protocol_comparison), ``siloflow points-table`` (the README's
point-by-point table of a paper-points table, Markdown: siloflow.paper_points.markdown_table)
``siloflow merge-points`` (one reduction of several seeds' paper-points reductions:
siloflow.paper_points.merge_reductions) and ``siloflow reproduction-table`` (the README's
reproduction table of a reproduction.csv: siloflow.reproduction.markdown_table).

Bad input ends in one line ``siloflow: error: ...`` and exit code 2; warnings (an R' outside
the fitted range) go to stderr as ``siloflow: warning: ...``.
"""
from __future__ import annotations

import argparse
import json
import sys

from . import predict


def _parser():
    ap = argparse.ArgumentParser(prog="siloflow", description="Analysis of silodem silo discharges")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("predict", help="flow rate W [kg/s] of a mixture through an orifice (Eq. 8, Beverloo)",
                       description="W from Eq. 8 (phi_inf, alpha) and Beverloo's Eq. 3 (C, k, phi_B) with "
                                   "the effective radius r_e = chi_f r_f + (1 - chi_f) r_c; errors from the "
                                   "fit covariance.  SI units.")
    p.add_argument("--r-fine", type=float, required=True, help="fine grain radius r_f [m]")
    p.add_argument("--r-coarse", type=float, required=True, help="coarse grain radius r_c [m]")
    p.add_argument("--density", type=float, required=True, help="grain density rho [kg/m^3]")
    p.add_argument("--chi-f", type=float, required=True, help="fine mass fraction chi_f in [0, 1]")
    p.add_argument("--orifice-radius", type=float, required=True, help="orifice radius R [m]")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--results", metavar="PATH", help="a results folder (its constants/constants.json) or a constants.json")
    src.add_argument("--paper", action="store_true", help="the paper's Eq. 8 constants (phi_inf = 0.638, alpha = 8.524)")
    p.add_argument("--phi-B", type=float, default=None, help="bulk volume fraction for Beverloo (default: the constant phi_B_mean)")
    p.add_argument("--json", action="store_true", help="print the predictions as JSON")
    c = sub.add_parser("compare-points", help="two paper-points tables (points.csv) of the same runs, run by run",
                       description="Each run and quantity of POINTS against BASELINE (matched by run name): "
                                   "the difference, its pull and the relative difference; per quantity the "
                                   "mean relative difference over the runs and the chi^2 of the pulls per run.")
    c.add_argument("points", help="points.csv to compare")
    c.add_argument("baseline", help="points.csv to compare it with")
    c.add_argument("--groups", nargs="+", metavar="GROUP", help="only the runs of these point groups (e.g. A)")
    c.add_argument("--out", metavar="CSV", help="also write the table here (with the provenance of both)")
    t = sub.add_parser("points-table", help="the README's point-by-point table (Markdown) of a points.csv",
                       description="One Markdown line per run of POINTS: W, W / Eq. 8, Omega phi_c, "
                                   "V_c / sqrt(2 g R), the exponents, phi_c, phi_B, the fine fraction, each "
                                   "with its standard error, and the settled fill's overlaps.")
    t.add_argument("points", help="points.csv of a paper-points reduction")
    t.add_argument("--config", metavar="YAML",
                   help="the paper-points config that made it (default: config.yaml beside POINTS)")
    m = sub.add_parser("merge-points", help="one paper-points reduction of several seeds' reductions",
                       description="Joins paper-points reductions of other seeds of the same points (each a "
                                   "folder with points.csv and points_<group>.nc) into OUT: points.csv "
                                   "concatenated, comparison.csv remade, the datasets joined along seed.")
    m.add_argument("out", help="folder to write (created)")
    m.add_argument("folders", nargs="+", help="reduction folders (e.g. reference/paper_points results/paper_points)")
    m.add_argument("--config", metavar="YAML", help="the paper-points config the merged runs belong to, recorded in "
                                                    "the provenance (default: the first folder's)")
    r = sub.add_parser("reproduction-table", help="the README's reproduction table (Markdown) of a reproduction.csv",
                       description="One Markdown line per claim in REPRODUCTION (results/"
                                   "reproduction.csv): the paper's value, the rule, the default campaign's and "
                                   "the ten points' values, the verdict; the claims of the paper first, the "
                                   "project's own comparisons after them, the reasons below.")
    r.add_argument("reproduction", help="reproduction.csv (rule reproduction)")
    return ap


def _reproduction_table(args) -> int:
    from .reproduction import markdown_table, read_frame
    try:
        text = markdown_table(read_frame(args.reproduction))
    except (OSError, ValueError, KeyError) as exc:
        print(f"siloflow: error: reproduction-table: {exc}", file=sys.stderr)
        return 2
    print(text, end="")
    return 0


def _points_table(args) -> int:
    import pathlib

    import yaml

    from .io import read_table
    from .paper_points import markdown_table
    config = pathlib.Path(args.config) if args.config else pathlib.Path(args.points).parent / "config.yaml"
    try:
        text = markdown_table(read_table(args.points), yaml.safe_load(config.read_text()))
    except (OSError, ValueError, KeyError, yaml.YAMLError) as exc:
        print(f"siloflow: error: points-table: {exc}", file=sys.stderr)
        return 2
    print(text, end="")
    return 0


def _compare_points(args) -> int:
    import pandas as pd

    from .io import provenance_lines, read_table
    from .paper_points import protocol_comparison
    try:
        table = protocol_comparison(read_table(args.points), read_table(args.baseline), args.groups)
    except (OSError, ValueError, KeyError) as exc:
        print(f"siloflow: error: compare-points: {exc}", file=sys.stderr)
        return 2
    with pd.option_context("display.width", 160, "display.max_rows", 500):
        print(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    if args.out:
        from silodem.provenance import write_csv_atomic
        extra = {}
        for role, path in (("points", args.points), ("baseline", args.baseline)):
            extra[role] = path
            extra[f"{role}_git_revision"] = provenance_lines(path).get("git_revision", "unknown")
        extra["groups"] = " ".join(args.groups) if args.groups else "all"
        write_csv_atomic(table, args.out, extra=extra)
    return 0


def _merge_points(args) -> int:
    import pathlib

    import yaml

    from .paper_points import merge_reductions
    try:
        config = yaml.safe_load(pathlib.Path(args.config).read_text()) if args.config else None
        points = merge_reductions(args.folders, args.out, config)
    except (OSError, ValueError, KeyError, yaml.YAMLError) as exc:
        print(f"siloflow: error: merge-points: {exc}", file=sys.stderr)
        return 2
    print(f"{args.out}: {len(points)} runs, seeds {sorted(points.seed.unique().tolist())}")
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "compare-points":
        return _compare_points(args)
    if args.command == "points-table":
        return _points_table(args)
    if args.command == "reproduction-table":
        return _reproduction_table(args)
    if args.command == "merge-points":
        return _merge_points(args)
    mixture = (args.r_fine, args.r_coarse, args.density, args.chi_f, args.orifice_radius)
    try:
        if args.paper:
            where = "the paper"
            out = [predict.predict_eq8(*mixture)]
        else:
            constants, where = predict.load_constants(args.results)
            out = [predict.predict_eq8(*mixture, constants=constants, where=where),
                   predict.predict_beverloo(*mixture, constants, where, phi_B=args.phi_B)]
    except predict.PredictError as exc:
        print(f"siloflow: error: {exc}", file=sys.stderr)
        return 2
    for p in out:
        for w in p["warnings"]:
            print(f"siloflow: warning: {p['model']}: {w}", file=sys.stderr)
    if args.json:
        print(json.dumps({"constants": where, "predictions": out}, indent=1, default=float))
    else:
        for p in out:
            print(predict.format_prediction(p, where))
    return 0
