"""The figures' plotting toolkit: one colour and marker per chi_f (the same in every figure),
filled markers for case A and open ones for case B, error bars of the finite points, the talk
rcParams, and ``figure_function``, which saves a figure function's Figure as PDF and PNG."""
from __future__ import annotations

import functools
import math
import warnings
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

#: Okabe-Ito colours (yellow replaced by grey, which is hard to see on white) and one marker
#: per chi_f.  Case A: 0, 0.25, 0.5, 0.75, 1; case B: 0, 0.02, 0.06, 0.16, 1.  Pure coarse
#: (chi_f = 0) is vermillion and pure fine (chi_f = 1) blue, like the coarse/fine grains.
_CHI_STYLES = {
    0.0: ("#D55E00", "o"),
    0.02: ("#CC79A7", "<"),
    0.06: ("#000000", ">"),
    0.16: ("#999999", "p"),
    0.25: ("#E69F00", "s"),
    0.5: ("#009E73", "D"),
    0.75: ("#56B4E9", "^"),
    1.0: ("#0072B2", "v"),
}


_EXTRA_MARKERS = ("h", "*", "X", "P", "8", "d", "H")


FINE_COLOUR, COARSE_COLOUR = "#0072B2", "#D55E00"


CASE_FILLED = {"A": True, "B": False}


RC = {
    "font.size": 12, "axes.titlesize": 12, "axes.labelsize": 13, "xtick.labelsize": 11,
    "ytick.labelsize": 11, "legend.fontsize": 11, "figure.titlesize": 13, "lines.markersize": 7,
    "lines.linewidth": 1.6, "errorbar.capsize": 2.5, "legend.framealpha": 0.85,
    "axes.grid": False,
}


SIM = "simulation (silodem)"


MM = 1e3


def chi_style(chi) -> dict:
    """{'color', 'marker', 'label'} of a fine mass fraction chi_f (the same in every figure)."""
    chi = float(chi)
    for known, (colour, marker) in _CHI_STYLES.items():
        if abs(chi - known) < 1e-6:
            return dict(color=colour, marker=marker, label=rf"$\chi_f = {chi:g}$")
    colour = matplotlib.colormaps["viridis"](min(max(chi, 0.0), 1.0) * 0.9)
    marker = _EXTRA_MARKERS[int(round(chi * 1000)) % len(_EXTRA_MARKERS)]
    return dict(color=colour, marker=marker, label=rf"$\chi_f = {chi:g}$")


def case_filled(case) -> bool:
    return CASE_FILLED.get(str(case), True)


def marker_style(chi, filled=True, size=None):
    st = chi_style(chi)
    kw = dict(color=st["color"], marker=st["marker"], markeredgecolor=st["color"],
              markerfacecolor=st["color"] if filled else "white", markeredgewidth=1.3)
    if size is not None:
        kw["markersize"] = size
    return kw


def chi_handles(chis, filled=True, line=False):
    return [Line2D([], [], linestyle="-" if line else "none", **marker_style(c, filled), label=chi_style(c)["label"])
            for c in sorted(set(float(c) for c in chis))]


def case_handles(cases):
    return [Line2D([], [], linestyle="none", marker="o", color="0.3", markeredgecolor="0.3",
                   markerfacecolor="0.3" if case_filled(c) else "white", markeredgewidth=1.3,
                   label=f"case {c} ({'filled' if case_filled(c) else 'open'})") for c in cases]


def no_data(ax, text="no data"):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=13, color="0.4")


def clean_errors(err, n=None):
    e = np.abs(np.asarray(err, dtype=float)) if err is not None else np.zeros(n or 0)
    return np.where(np.isfinite(e), e, 0.0)


def errorbar(ax, x, y, yerr=None, xerr=None, chi=0.0, filled=True, line=False, label=None, **extra):
    """Error bars of the finite points (x, y) in the style of chi; returns the container or None."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return None
    ye = None if yerr is None else clean_errors(yerr)[ok]
    xe = None if xerr is None else clean_errors(xerr)[ok]
    order = np.argsort(x[ok])
    kw = marker_style(chi, filled)
    kw.update(extra)
    return ax.errorbar(x[ok][order], y[ok][order], yerr=None if ye is None else ye[order],
                       xerr=None if xe is None else xe[order], linestyle="-" if line else "none",
                       linewidth=1.0, elinewidth=1.0, label=label, **kw)


def plus_minus(value, error, digits=3):
    """'value ± error', both rounded to the error's second significant digit."""
    if error is None or not math.isfinite(error) or error <= 0:
        return f"{value:.{digits}g}"
    decimals = int(min(max(1 - math.floor(math.log10(error)), 0), 8))
    return f"{value:.{decimals}f} ± {error:.{decimals}f}"


def save(fig, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    fig.savefig(path.with_suffix(".png"), dpi=200)
    try:
        import matplotlib.pyplot as plt
        plt.close(fig)
    except Exception:  # pragma: no cover - pyplot unavailable
        pass
    return fig


def figure_function(func):
    """Run the figure function under the talk rcParams, save PDF + PNG, return the Figure."""
    @functools.wraps(func)
    def wrapper(path, *args, **kwargs):
        with matplotlib.rc_context(RC), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            fig = func(*args, **kwargs)
            return save(fig, path)
    return wrapper


def new_figure(width, height):
    return Figure(figsize=(width, height), layout="constrained")
