"""The paper's ten simulations at its scale (siloflow.paper_points.read_reference) drawn over
the figures of the default campaign: stars coloured by chi_f, black edge, in every figure that
shows them."""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from .plot_data import largest_radius, profile
from .plotting import chi_style, clean_errors


#: the stars' marker (their colour is their chi_f's)
MARKER = dict(marker="*", markeredgecolor="k", markeredgewidth=0.7)
#: the stars' legend entry
LABEL = "the paper's ten simulations\n(its R and grains; case B stiffened)"


def handle():
    """The legend handle of the stars."""
    return Line2D([], [], ls="none", color="0.6", markerfacecolor="0.6", markersize=14, label=LABEL, **MARKER)


def errorbar(ax, x, y, yerr, chi, size=14):
    """Error bars of the finite points in the paper-points style; True if any was drawn."""
    x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return False
    colour = chi_style(chi)["color"]
    ye = None if yerr is None else clean_errors(np.atleast_1d(yerr))[ok]
    ax.errorbar(x[ok], y[ok], ye, ls="none", elinewidth=1.0, color=colour, markerfacecolor=colour,
                markersize=size, zorder=6, **MARKER)
    return True


def case_rows(paper_points, case):
    """Rows of the paper-points table of one case's ten-point group (not the extra runs)."""
    if paper_points is None:
        return None
    table = paper_points.table
    rows = table[table.group == case]
    return rows if len(rows) else None


def ten_points(paper_points):
    """Rows of the paper-points table of the ten points (groups A and B, not the extra runs)."""
    if paper_points is None:
        return None
    table = paper_points.table
    return table[table.group.isin(("A", "B"))]


def case_dataset(paper_points, case):
    """The outlet-profile Dataset of one case's points, or None."""
    return None if paper_points is None else paper_points.datasets.get(case)


def draw_runs(ax, paper_points, x, y, yerr=None):
    """Every one of the ten points (both cases) on a per-run axis; True if any was drawn."""
    drawn = False
    for case in ("A", "B"):
        rows = case_rows(paper_points, case)
        if rows is None:
            continue
        for chi, s in rows.groupby("chi_f", sort=True):
            drawn |= errorbar(ax, x(s), y(s), None if yerr is None else yerr(s), chi)
    return drawn


def draw_profiles(ax, paper_points, case, name, scale_x, scale_y=None):
    """The case's points' outlet profile ``name`` (largest, i.e. only, R); True if drawn."""
    d = case_dataset(paper_points, case)
    drawn = False
    if d is None or name not in d:
        return drawn
    for chi in d.chi_f.values:
        R = largest_radius(d, chi)
        if R is None:
            continue
        r, v, e = profile(d, name, chi, R, "all")
        sy = 1.0 if scale_y is None else scale_y(R)
        drawn |= errorbar(ax, scale_x(r, R), v / sy, e / sy, chi, size=9)
    return drawn
