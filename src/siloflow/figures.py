"""The paper's figures (Madrid, Asencio & Maza, PRE 96, 022904 (2017), Figs. 1(b)-8) from the
silodem simulations: one public function per figure.

Every function takes the data it needs and ``path``, the output PDF; it also writes the PNG
next to it (same stem, ``.png``, 200 dpi) and returns the matplotlib Figure (not registered
with pyplot, so nothing is left open).  Inputs are those of :mod:`siloflow.datasets` (case
Datasets, SI units) and :func:`siloflow.constants.fit_all` (constants, per_run).
Lengths are plotted in mm, velocities in m/s or mm/s, W in kg/s.

Styles: one colour (Okabe-Ito, colour-blind safe) and one marker per chi_f, the same in every
figure (:func:`chi_style`); where both cases share a panel, case A is drawn with filled and
case B with open markers.  A panel whose selection is empty says 'no data'; a missing
constant drops its line (the legend or the inset says so); NaN entries (runs that did not
reach a steady flow) are skipped.  Where the paper shows experimental data the figure title
says 'simulation (silodem)'.

Averages over seeds (Dataset figures) follow the rule of every constant
(siloflow.estimators.seed_mean).  per_run figures plot every run.  Every fitted number a
figure draws or prints is a row of the constants (siloflow.constants.select), none is fitted
here.
"""
from __future__ import annotations

import functools
import math
import warnings
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import NullFormatter

from . import models
from .constants import seed_mean_profile, select
from .estimators import seed_mean
from .models import G

__all__ = ["chi_style", "fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "sensitivity"]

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


# ----------------------------------------------------------------------------- helpers
def chi_style(chi) -> dict:
    """{'color', 'marker', 'label'} of a fine mass fraction chi_f (the same in every figure)."""
    chi = float(chi)
    for known, (colour, marker) in _CHI_STYLES.items():
        if abs(chi - known) < 1e-6:
            return dict(color=colour, marker=marker, label=rf"$\chi_f = {chi:g}$")
    colour = matplotlib.colormaps["viridis"](min(max(chi, 0.0), 1.0) * 0.9)
    marker = _EXTRA_MARKERS[int(round(chi * 1000)) % len(_EXTRA_MARKERS)]
    return dict(color=colour, marker=marker, label=rf"$\chi_f = {chi:g}$")


def _case_filled(case) -> bool:
    return CASE_FILLED.get(str(case), True)


def _marker_kw(chi, filled=True, size=None):
    st = chi_style(chi)
    kw = dict(color=st["color"], marker=st["marker"], markeredgecolor=st["color"],
              markerfacecolor=st["color"] if filled else "white", markeredgewidth=1.3)
    if size is not None:
        kw["markersize"] = size
    return kw


def _chi_handles(chis, filled=True, line=False):
    return [Line2D([], [], linestyle="-" if line else "none", **_marker_kw(c, filled), label=chi_style(c)["label"])
            for c in sorted(set(float(c) for c in chis))]


def _case_handles(cases):
    return [Line2D([], [], linestyle="none", marker="o", color="0.3", markeredgecolor="0.3",
                   markerfacecolor="0.3" if _case_filled(c) else "white", markeredgewidth=1.3,
                   label=f"case {c} ({'filled' if _case_filled(c) else 'open'})") for c in cases]


def _no_data(ax, text="no data"):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=13, color="0.4")


def _clean_err(err, n=None):
    e = np.abs(np.asarray(err, dtype=float)) if err is not None else np.zeros(n or 0)
    return np.where(np.isfinite(e), e, 0.0)


def _errorbar(ax, x, y, yerr=None, xerr=None, chi=0.0, filled=True, line=False, label=None, **extra):
    """Error bars of the finite points (x, y) in the style of chi; returns the container or None."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return None
    ye = None if yerr is None else _clean_err(yerr)[ok]
    xe = None if xerr is None else _clean_err(xerr)[ok]
    order = np.argsort(x[ok])
    kw = _marker_kw(chi, filled)
    kw.update(extra)
    return ax.errorbar(x[ok][order], y[ok][order], yerr=None if ye is None else ye[order],
                       xerr=None if xe is None else xe[order], linestyle="-" if line else "none",
                       linewidth=1.0, elinewidth=1.0, label=label, **kw)


def _seed_mean(values, errors):
    """(mean, error) over the last axis (seeds), siloflow.estimators.seed_mean."""
    m, e, _ = seed_mean(values, errors)
    return m, e


def _var(ds, name, **sel):
    """ds[name] selected and ordered with 'seed' last, as a numpy array (NaN if absent)."""
    if name not in ds:
        return None
    da = ds[name]
    sel = {k: v for k, v in sel.items() if k in da.dims}
    da = da.sel(**sel) if sel else da
    dims = [d for d in da.dims if d != "seed"] + (["seed"] if "seed" in da.dims else [])
    return da.transpose(*dims).values.astype(float)


def _scalar_vs_R(ds, name, chi):
    """(R [m], seed-mean, error) of the scalar ``name`` at chi_f = chi."""
    R = ds.R.values.astype(float)
    v, e = _var(ds, name, chi_f=chi), _var(ds, name + "_err", chi_f=chi)
    if v is None:
        return R, np.full(R.size, np.nan), np.full(R.size, np.nan)
    if v.ndim == 1:
        v = v[:, None]
        e = None if e is None else e[:, None]
    m, err = _seed_mean(v, e)
    return R, m, err


def _R_with_data(ds, chi):
    """Orifice radii [m] where chi_f = chi has at least one steady run, ascending."""
    R, w, _ = _scalar_vs_R(ds, "W", chi)
    return np.sort(R[np.isfinite(w)])


def _profile(ds, name, chi, R, species="all"):
    """(r_center [m], seed-mean, error) of an outlet profile at (chi, R, species); finite, r < R
    (siloflow.constants.seed_mean_profile, the profiles the constants are fitted to)."""
    if name not in ds:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    return seed_mean_profile(ds, name, chi, R, species)


def _const(constants, quantity, case=None, chi_f=None):
    """(value, error) of the constant of ``quantity`` at (case, chi_f), or None when it is
    missing or not finite."""
    c = select(constants, quantity, case, chi_f)
    if not c:
        return None
    try:
        v = float(c["value"])
    except (KeyError, TypeError, ValueError):
        return None
    if not math.isfinite(v):
        return None
    try:
        e = float(c.get("error", math.nan))
    except (TypeError, ValueError):
        e = math.nan
    return v, e


def _pm(value, error, digits=3):
    """'value ± error', both rounded to the error's second significant digit."""
    if error is None or not math.isfinite(error) or error <= 0:
        return f"{value:.{digits}g}"
    decimals = int(min(max(1 - math.floor(math.log10(error)), 0), 8))
    return f"{value:.{decimals}f} ± {error:.{decimals}f}"


def _finite_rows(df, cols):
    """Rows of per_run with finite values in cols (and a case and chi_f), or None / empty."""
    if df is None:
        return None
    if len(df) == 0 or any(c not in df for c in list(cols) + ["case", "chi_f"]):
        return df.iloc[0:0]
    ok = np.ones(len(df), dtype=bool)
    for c in cols:
        ok &= np.isfinite(df[c].to_numpy(dtype=float))
    return df[ok]


def _cases(obj):
    return list(obj.keys()) if obj else []


def _save(fig, path):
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


def _figure_function(func):
    """Run the figure function under the talk rcParams, save PDF + PNG, return the Figure."""
    @functools.wraps(func)
    def wrapper(path, *args, **kwargs):
        with matplotlib.rc_context(RC), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            fig = func(*args, **kwargs)
            return _save(fig, path)
    return wrapper


def _new_figure(width, height):
    return Figure(figsize=(width, height), layout="constrained")


# ---------------------------------------------------------------------------- Fig. 1
def _preset_of(cases_presets, case="A"):
    if cases_presets is None:
        return {}
    if "r_fine" in cases_presets:
        return cases_presets
    if case in cases_presets:
        return cases_presets[case]
    return next(iter(cases_presets.values()), {})


@_figure_function
def fig1b(cases_presets, radii_list):
    """Fig. 1(b): the orifices of case A to scale with a fine (r_f) and a coarse (r_c) grain.

    cases_presets: silodem.presets.CASES (or one preset with r_fine, r_coarse); radii_list:
    the orifice radii R [m] of case A (or {case: radii}).  Arrows mark the smallest and
    largest R.
    """
    preset = _preset_of(cases_presets)
    if isinstance(radii_list, dict):
        radii_list = radii_list.get("A", next(iter(radii_list.values()), []))
    radii = np.sort(np.unique([float(r) for r in (radii_list or []) if np.isfinite(float(r)) and float(r) > 0]))
    r_f, r_c = preset.get("r_fine"), preset.get("r_coarse")
    fig = _new_figure(6.4, 6.0)
    ax = fig.add_subplot()
    ax.set_aspect("equal")
    extent = (radii.max() if radii.size else (2.5 * (r_c or 1e-3))) * MM
    for R in radii:
        ax.add_patch(Circle((0, 0), R * MM, fill=False, lw=1.4, color="0.25"))
    handles = []
    if r_f and r_c:
        gap = 0.15 * r_f
        for r, x, colour, name in ((r_f, -(r_f + gap / 2), FINE_COLOUR, "fine"),
                                   (r_c, r_c + gap / 2, COARSE_COLOUR, "coarse")):
            ax.add_patch(Circle((x * MM, 0), r * MM, color=colour, alpha=0.9))
            handles.append(Line2D([], [], ls="none", marker="o", markersize=12, color=colour,
                                  label=f"{name}: r = {r * MM:.2g} mm"))
    else:
        ax.text(0, -0.5 * extent, "grain radii missing", ha="center", color="0.4")
    if radii.size:
        for R, angle, label in ((radii[0], -60.0, "smallest"), (radii[-1], 60.0, "largest")):
            if label == "largest" and radii.size == 1:
                break
            t = math.radians(angle)
            tip = (R * MM * math.cos(t), R * MM * math.sin(t))
            text = (1.42 * extent * math.cos(t), 1.42 * extent * math.sin(t))
            ax.annotate(f"{label}: R = {R * MM:.3g} mm", xy=tip, xytext=text, ha="center",
                        va="bottom" if angle > 0 else "top",
                        arrowprops=dict(arrowstyle="-|>", color="k", lw=1.3, shrinkA=2, shrinkB=0))
    else:
        _no_data(ax, "no orifice radii")
    lim = 1.75 * extent
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    if handles:
        ax.legend(handles=handles, loc="upper left", title="grains (to scale)")
    rs = ", ".join(f"{R * MM:.3g}" for R in radii)
    ax.set_title(f"orifices simulated, case A: R = {rs} mm" if radii.size else "orifices, case A")
    fig.suptitle("Fig. 1(b): orifice outlines to scale with the grains")
    return fig


@_figure_function
def fig1c(positions, radii, species, silo_radius, orifice_radius=None):
    """Fig. 1(c): a packing (case B) coloured by species, cut by the plane y = 0.

    positions (N, 3) [m], radii (N,) [m], species (N,) 0 fine 1 coarse, silo_radius [m].
    Every grain the plane cuts (|y| < r: a slab of half width r_coarse, a few fine radii) is
    drawn in the x-z plane as a circle of its true cross-section radius sqrt(r^2 - y^2);
    the silo walls and the base (with the orifice gap if ``orifice_radius`` is given).
    """
    pos = np.asarray(positions, dtype=float)
    if pos.ndim == 2 and pos.shape[0] == 3 and pos.shape[1] != 3:
        pos = pos.T
    rad = np.asarray(radii, dtype=float).ravel()
    spc = np.asarray(species).ravel()
    Rs = float(silo_radius)
    ok = pos.ndim == 2 and pos.shape[0] == rad.size == spc.size and rad.size > 0
    top = 2 * Rs
    if ok:
        finite = np.all(np.isfinite(pos), axis=1) & np.isfinite(rad)
        if finite.any():
            top = max(float(np.max(pos[finite, 2] + rad[finite])) * 1.08, 0.2 * Rs)
    aspect = (top + 0.12 * Rs) / (2.12 * Rs)          # height / width of the data box
    w_ax = min(6.0, 8.0 / aspect)
    fig = _new_figure(max(w_ax + 1.4, 5.6), min(max(w_ax * aspect + 1.8, 4.2), 10.5))
    ax = fig.add_subplot()
    ax.set_aspect("equal")
    if ok:
        y = pos[:, 1]
        cut = finite & (np.abs(y) < rad)
        sec = np.sqrt(np.clip(rad**2 - y**2, 0.0, None))
        for sid, colour, name in ((0, FINE_COLOUR, "fine"), (1, COARSE_COLOUR, "coarse")):
            m = cut & (spc == sid)
            patches = [Circle((x * MM, z * MM), s * MM) for x, z, s in zip(pos[m, 0], pos[m, 2], sec[m])]
            if patches:
                ax.add_collection(PatchCollection(patches, facecolor=colour, edgecolor="k", linewidth=0.3,
                                                  alpha=0.95))
            n_total = int(np.sum(finite & (spc == sid)))
            ax.plot([], [], ls="none", marker="o", markersize=11, color=colour,
                    label=f"{name}: {int(m.sum())} cut of {n_total}")
        if not cut.any():
            _no_data(ax, "no grain cuts the plane y = 0")
    else:
        _no_data(ax)
    wall = dict(color="k", lw=2.2, solid_capstyle="butt")
    ax.plot([-Rs * MM, -Rs * MM], [0, top * MM], **wall)
    ax.plot([Rs * MM, Rs * MM], [0, top * MM], **wall)
    if orifice_radius and np.isfinite(orifice_radius) and 0 < orifice_radius < Rs:
        Ro = float(orifice_radius)
        ax.plot([-Rs * MM, -Ro * MM], [0, 0], **wall)
        ax.plot([Ro * MM, Rs * MM], [0, 0], **wall)
    else:
        ax.plot([-Rs * MM, Rs * MM], [0, 0], **wall)
    pad = 0.06 * Rs * MM
    ax.set_xlim(-Rs * MM - pad, Rs * MM + pad)
    ax.set_ylim(-pad, top * MM + pad)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    if ok:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2, frameon=False)
    ax.set_title(r"section $y = 0$ (grains with $|y| < r$, radius $\sqrt{r^2 - y^2}$)")
    fig.suptitle(f"Fig. 1(c): settled fill, case B, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 2
@_figure_function
def fig2(datasets, paper_points=None):
    """Fig. 2: (a) W against R and (b) the bulk downward velocity v_S against R, per chi_f;
    one column per case (seed means, error bars: standard errors; lines guide the eye); stars:
    the paper's ten simulations (``paper_points``: siloflow.paper_points.read_reference)."""
    cases = _cases(datasets) or ["-"]
    fig = _new_figure(4.3 * len(cases) + 1.9, 7.4)
    axes = fig.subplots(2, len(cases), squeeze=False)
    chis, pp_drawn = set(), False
    for j, case in enumerate(cases):
        ds = (datasets or {}).get(case)
        for i, (name, scale, ylabel) in enumerate((("W", 1.0, r"$W$ [kg/s]"), ("v_S", MM, r"$v_S$ [mm/s]"))):
            ax = axes[i, j]
            drawn = False
            if ds is not None and name in ds:
                for chi in ds.chi_f.values:
                    R, m, e = _scalar_vs_R(ds, name, chi)
                    if _errorbar(ax, R * MM, m * scale, e * scale, chi=chi, line=True) is not None:
                        drawn = True
                        chis.add(float(chi))
            pp = _pp_dataset(paper_points, case)
            if pp is not None and name in pp:
                for chi in pp.chi_f.values:
                    R, m, e = _scalar_vs_R(pp, name, chi)
                    if _pp_errorbar(ax, R * MM, m * scale, e * scale, chi):
                        drawn = pp_drawn = True
                        chis.add(float(chi))
            if not drawn:
                _no_data(ax)
            ax.set_xlabel(r"$R$ [mm]")
            ax.set_ylabel(ylabel)
            ax.set_title(f"({'ab'[i]}) case {case}")
    if chis:
        fig.legend(handles=_chi_handles(chis, line=True) + ([_pp_handle()] if pp_drawn else []),
                   loc="outside right center")
    fig.suptitle(f"Fig. 2: flow rate and bulk velocity against R, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 3
@_figure_function
def fig3(datasets, constants):
    """Fig. 3: (a) W against v_S per chi_f with the line through the origin of slope
    rho phi_B pi R_S^2 (phi_B from the phi_B_slope constants); (b) box plots of the runs'
    phi_B per chi_f (box 25-75 %, whiskers 10-90 %), crosses: the mean per orifice R, grey
    circles: the slope estimates.  One column per case."""
    cases = _cases(datasets) or ["-"]
    fig = _new_figure(4.4 * len(cases) + 2.4, 7.8)
    axes = fig.subplots(2, len(cases), squeeze=False)
    chis, box_legend = set(), False
    for j, case in enumerate(cases):
        ds = (datasets or {}).get(case)
        ax = axes[0, j]
        drawn, missing = False, []
        if ds is not None:
            for chi in ds.chi_f.values:
                _, w, we = _scalar_vs_R(ds, "W", chi)
                _, v, ve = _scalar_vs_R(ds, "v_S", chi)
                if _errorbar(ax, v * MM, w, we, xerr=ve * MM, chi=chi) is None:
                    continue
                drawn = True
                chis.add(float(chi))
                c = _const(constants, "phi_B_slope", case, chi)
                rho = np.nanmean(_var(ds, "rho", chi_f=chi)) if "rho" in ds else np.nan
                Rs = np.nanmean(_var(ds, "silo_radius", chi_f=chi)) if "silo_radius" in ds else np.nan
                if c is None or not (np.isfinite(rho) and np.isfinite(Rs)):
                    missing.append(f"{float(chi):g}")
                    continue
                vmax = np.nanmax(v) * 1.08
                vv = np.linspace(0, vmax, 20)
                ax.plot(vv * MM, rho * c[0] * math.pi * Rs**2 * vv, color=chi_style(chi)["color"], lw=1.3)
        if not drawn:
            _no_data(ax)
        else:
            ax.set_xlim(left=0)
            ax.set_ylim(bottom=0)
            note = r"lines: $W = \rho\,\phi_B\,\pi R_S^2\,v_S$"
            if missing:
                note += "\n(no slope fit: " + r"$\chi_f$ = " + ", ".join(missing) + ")"
            ax.text(0.04, 0.96, note, transform=ax.transAxes, va="top", ha="left", fontsize=11)
        ax.set_xlabel(r"$v_S$ [mm/s]")
        ax.set_ylabel(r"$W$ [kg/s]")
        ax.set_title(f"(a) case {case}")

        ax = axes[1, j]
        groups, labels, means, slopes = [], [], [], []
        if ds is not None and "phi_B" in ds:
            for chi in ds.chi_f.values:
                v = _var(ds, "phi_B", chi_f=chi)
                if v is None:
                    continue
                v = np.atleast_2d(v)
                per_R, _ = _seed_mean(v, None)
                flat = v[np.isfinite(v)]
                if flat.size == 0:
                    continue
                groups.append(flat)
                labels.append(f"{float(chi):g}")
                means.append(per_R[np.isfinite(per_R)])
                slopes.append(_const(constants, "phi_B_slope", case, chi))
                chis.add(float(chi))
        if groups:
            pos = np.arange(len(groups))
            bp = ax.boxplot(groups, positions=pos, widths=0.55, whis=(10, 90), showfliers=False,
                            patch_artist=True, medianprops=dict(color="k", lw=1.5))
            for patch, lab in zip(bp["boxes"], labels):
                patch.set_facecolor(chi_style(float(lab))["color"])
                patch.set_alpha(0.35)
            for p, m in zip(pos, means):
                ax.plot(np.full(m.size, p), m, ls="none", marker="x", color="k", markersize=8, mew=1.6)
            for p, s in zip(pos, slopes):
                if s is not None:
                    ax.errorbar([p + 0.33], [s[0]], yerr=[_clean_err([s[1]])[0]], ls="none", marker="o",
                                markersize=9, color="0.55", markeredgecolor="0.3", elinewidth=1.2)
            ax.set_xticks(pos, labels)
            ax.set_xlim(-0.6, len(groups) - 0.4)
            box_legend = True
        else:
            _no_data(ax)
        ax.set_xlabel(r"$\chi_f$")
        ax.set_ylabel(r"bulk volume fraction $\phi_B$")
        ax.set_title(f"(b) case {case}")
    if chis:
        fig.legend(handles=_chi_handles(chis), loc="outside right center")
    if box_legend:
        handles = [Patch(facecolor="0.85", edgecolor="k", label=r"(b) runs' $\phi_B$: box 25-75 %, whiskers 10-90 %"),
                   Line2D([], [], ls="none", marker="x", color="k", markersize=8, mew=1.6, label="mean per orifice R"),
                   Line2D([], [], ls="none", marker="o", color="0.55", markeredgecolor="0.3", markersize=9,
                          label=r"slope of $W(v_S)$ (a)")]
        fig.legend(handles=handles, loc="outside lower center", ncols=3)
    fig.suptitle(f"Fig. 3: W against $v_S$ and the bulk volume fraction, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 4
def _plot_runs(ax, df, x, y, yerr=None, xerr=None):
    """All runs of a per_run table, styled per (case, chi_f); returns (chis, cases) drawn."""
    chis, cases = set(), []
    if df is None or len(df) == 0:
        return chis, cases
    for (case, chi), s in df.groupby(["case", "chi_f"], sort=True):
        xs = x(s) if callable(x) else s[x]
        ys = y(s) if callable(y) else s[y]
        ye = None if yerr is None else (yerr(s) if callable(yerr) else s[yerr])
        xe = None if xerr is None else (xerr(s) if callable(xerr) else s[xerr])
        h = _errorbar(ax, np.asarray(xs, float), np.asarray(ys, float), None if ye is None else np.asarray(ye, float),
                      xerr=None if xe is None else np.asarray(xe, float), chi=chi, filled=_case_filled(case))
        if h is not None:
            chis.add(float(chi))
            if case not in cases:
                cases.append(case)
    return chis, cases


def _runs_legend(ax, chis, cases, extra=()):
    """One legend right of the axes (inside the layout): lines, chi_f styles, case fills."""
    filled = _case_filled(cases[0]) if len(cases) == 1 else True
    handles = list(extra) + _chi_handles(chis, filled) + (_case_handles(cases) if len(cases) > 1 else [])
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)


def _col(df, name):
    return df[name].to_numpy(dtype=float) if name in df else np.full(len(df), np.nan)


# ------------------------------------------------------- the paper's ten simulations
#: the paper's own simulations at its scale (siloflow.paper_points.read_reference): stars
#: coloured by chi_f, black edge, in every figure that shows them
PP_MARKER = dict(marker="*", markeredgecolor="k", markeredgewidth=0.7)
PP_LABEL = "the paper's ten simulations\n(its R and grains; case B stiffened)"


def _pp_handle():
    return Line2D([], [], ls="none", color="0.6", markerfacecolor="0.6", markersize=14, label=PP_LABEL, **PP_MARKER)


def _pp_errorbar(ax, x, y, yerr, chi, size=14):
    """Error bars of the finite points in the paper-points style; True if any was drawn."""
    x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        return False
    colour = chi_style(chi)["color"]
    ye = None if yerr is None else _clean_err(np.atleast_1d(yerr))[ok]
    ax.errorbar(x[ok], y[ok], ye, ls="none", elinewidth=1.0, color=colour, markerfacecolor=colour,
                markersize=size, zorder=6, **PP_MARKER)
    return True


def _pp_rows(paper_points, case):
    """Rows of the paper-points table of one case's ten-point group (not the extra runs)."""
    if paper_points is None:
        return None
    table = paper_points[0]
    rows = table[table.group == case]
    return rows if len(rows) else None


def _pp_ten(paper_points):
    """Rows of the paper-points table of the ten points (groups A and B, not the extra runs)."""
    if paper_points is None:
        return None
    table = paper_points[0]
    return table[table.group.isin(("A", "B"))]


def _pp_dataset(paper_points, case):
    return None if paper_points is None else paper_points[1].get(case)


def _pp_runs(ax, paper_points, x, y, yerr=None):
    """Every one of the ten points (both cases) on a per-run axis; True if any was drawn."""
    drawn = False
    for case in ("A", "B"):
        rows = _pp_rows(paper_points, case)
        if rows is None:
            continue
        for chi, s in rows.groupby("chi_f", sort=True):
            drawn |= _pp_errorbar(ax, x(s), y(s), None if yerr is None else yerr(s), chi)
    return drawn


def _pp_profiles(ax, paper_points, case, name, scale_x, scale_y=None):
    """The case's points' outlet profile ``name`` (largest, i.e. only, R); True if drawn."""
    d = _pp_dataset(paper_points, case)
    drawn = False
    if d is None or name not in d:
        return drawn
    for chi in d.chi_f.values:
        R = _largest_R(d, chi)
        if R is None:
            continue
        r, v, e = _profile(d, name, chi, R, "all")
        sy = 1.0 if scale_y is None else scale_y(R)
        drawn |= _pp_errorbar(ax, scale_x(r, R), v / sy, e / sy, chi, size=9)
    return drawn


@_figure_function
def fig4(per_run, constants):
    """Fig. 4: dimensionless Beverloo collapse, (W / (rho_B sqrt(g) d_e^(5/2)))^(2/5) against
    D/d_e (rho_B = rho phi_B, d_e = 2 r_e, D = 2 R), every run; the line C^(2/5)(D/d_e - k)
    with the fitted C and k (beverloo_C, beverloo_k)."""
    fig = _new_figure(8.6, 5.6)
    ax = fig.add_subplot()
    df = _finite_rows(per_run, ["W", "rho", "phi_B", "r_e", "R"]) if per_run is not None else None

    def y(s):
        return (_col(s, "W") / (_col(s, "rho") * _col(s, "phi_B") * math.sqrt(G) * (2 * _col(s, "r_e")) ** 2.5)) ** 0.4

    def yerr(s):
        rel = np.hypot(_clean_err(_col(s, "W_err")) / _col(s, "W"), _clean_err(_col(s, "phi_B_err")) / _col(s, "phi_B"))
        return 0.4 * y(s) * rel

    chis, cases = _plot_runs(ax, df, lambda s: _col(s, "R") / _col(s, "r_e"), y, yerr)
    extra = []
    C, k = _const(constants, "beverloo_C"), _const(constants, "beverloo_k")
    if chis:
        xs = df.R.to_numpy(float) / df.r_e.to_numpy(float)
        lo, hi = np.nanmin(xs), np.nanmax(xs)
        if C is not None and k is not None and C[0] > 0:
            xx = np.linspace(min(k[0], lo) if k[0] > 0 else 0.0, hi * 1.05, 100)
            extra.append(ax.plot(xx, C[0] ** 0.4 * np.clip(xx - k[0], 0, None), color="k", lw=1.6,
                                 label="Beverloo, Eq. 3:\n" + r"$C^{2/5}(D/d_e - k)$" + f"\nC = {_pm(*C)}\nk = {_pm(*k)}")[0])
        else:
            extra.append(Line2D([], [], color="k", ls=":", label="Beverloo fit: constants missing"))
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
    else:
        _no_data(ax)
    ax.set_xlabel(r"$D/d_e$")
    ax.set_ylabel(r"$\left(W / \rho_B \sqrt{g}\, d_e^{5/2}\right)^{2/5}$")
    _runs_legend(ax, chis, cases, extra)
    fig.suptitle(f"Fig. 4: Beverloo collapse with the effective size $d_e$, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 5
def _largest_R(ds, chi):
    R = _R_with_data(ds, chi)
    return float(R[-1]) if R.size else None


def _velocity_panel(ax, ds, chi, R, species, constants, case):
    """V(r) of one species with the sqrt(2gR)(1-(r/R)^2)^(1/2) line and the fit; True if drawn."""
    r, v, e = _profile(ds, "V", chi, R, species)
    colour = FINE_COLOUR if species == "fine" else COARSE_COLOUR
    if r.size == 0:
        _no_data(ax)
        return False
    ax.errorbar(r * MM, v, e, ls="none", marker="o" if species == "coarse" else "s", color=colour,
                markeredgecolor=colour, label=f"{species}, data")
    rr = np.linspace(0, R, 200)
    ax.plot(rr * MM, models.velocity_profile(rr, R, 1.0, 0.5), color="k", lw=1.6,
            label=r"$\sqrt{2gR}\,[1-(r/R)^2]^{1/2}$")
    fit = _species_fit(constants, case, chi, R, species)
    if fit is not None:
        gamma, a = fit
        ax.plot(rr * MM, models.velocity_profile(rr, R, gamma, a), color=colour, ls="--", lw=1.4,
                label=rf"fit: $\gamma$ = {gamma:.2f}, $a$ = {a:.2f}")
    ax.set_xlim(0, R * MM * 1.03)
    ax.set_ylim(bottom=0)
    ax.legend(loc="lower left")
    return True


def _species_fit(constants, case, chi, R, species):
    """(gamma, a) of the species' velocity fit at (case, chi_f) if the constants hold it for
    orifice R, or None."""
    rows = [select(constants, f"{par}_{species}", case, chi) for par in ("gamma", "a")]
    if any(c is None or c.get("R") is None or abs(float(c["R"]) - R) > 1e-12 for c in rows):
        return None
    g, a = (float(c["value"]) for c in rows)
    return (g, a) if np.isfinite(g) and np.isfinite(a) and g > 0 else None


@_figure_function
def fig5(datasets, constants, paper_points=None):
    """Fig. 5: (a) V(r) of the coarse and the fine grains of case A at the chi_f closest to 0.5
    and the largest R, with sqrt(2gR)(1-(r/R)^2)^(1/2) and the per-species fit (dashed; the
    constants gamma_fine, a_fine, gamma_coarse, a_coarse);
    (b) V / sqrt(2gR) against r/R for every chi_f (species 'all', largest R), case A and B;
    stars: the paper's ten simulations (``paper_points``)."""
    fig = _new_figure(11.6, 8.8)
    axes = fig.subplot_mosaic([["coarse", "fine"], ["A", "B"]])
    ds = (datasets or {}).get("A")
    chi_sel, R_sel = None, None
    if ds is not None:
        mixed = [float(c) for c in ds.chi_f.values if 0 < float(c) < 1 and _largest_R(ds, c) is not None]
        pool = mixed or [float(c) for c in ds.chi_f.values if _largest_R(ds, c) is not None]
        if pool:
            chi_sel = min(pool, key=lambda c: abs(c - 0.5))
            R_sel = _largest_R(ds, chi_sel)
    for sp in ("coarse", "fine"):
        ax = axes[sp]
        if chi_sel is None:
            _no_data(ax)
            ax.set_title(f"(a) {sp}, case A")
        else:
            _velocity_panel(ax, ds, chi_sel, R_sel, sp, constants, "A")
            ax.set_title(rf"(a) {sp}, case A, $\chi_f$ = {chi_sel:g}, $R$ = {R_sel * MM:.3g} mm")
        ax.set_xlabel(r"$r$ [mm]")
        ax.set_ylabel(r"$V$ [m/s]")
    chis, pp_drawn = set(), False
    for case in ("A", "B"):
        ax = axes[case]
        d = (datasets or {}).get(case)
        drawn, Rs = False, set()
        if d is not None:
            for chi in d.chi_f.values:
                R = _largest_R(d, chi)
                if R is None:
                    continue
                r, v, e = _profile(d, "V", chi, R, "all")
                scale = math.sqrt(2 * G * R)
                if _errorbar(ax, r / R, v / scale, e / scale, chi=chi) is not None:
                    drawn = True
                    chis.add(float(chi))
                    Rs.add(R)
        pp = _pp_profiles(ax, paper_points, case, "V", lambda r, R: r / R, lambda R: math.sqrt(2 * G * R))
        if pp:
            pp_drawn = drawn = True
            Rs |= {float(R) for R in _pp_dataset(paper_points, case).R.values}
        xx = np.linspace(0, 1, 200)
        if drawn:
            ax.plot(xx, np.sqrt(1 - xx**2), color="k", lw=1.6, label=r"$[1-(r/R)^2]^{1/2}$")
            ax.legend(loc="lower left")
            ax.set_xlim(0, 1.03)
            ax.set_ylim(bottom=0)
        else:
            _no_data(ax)
        _label_scaled_panel(ax, case, Rs, r"$V/\sqrt{2gR}$")
    return _finish(fig, chis, f"Fig. 5: outlet velocity profiles, {SIM}", pp_drawn)


def _label_scaled_panel(ax, case, Rs, ylabel):
    """Title (case, orifice radii) and axis labels of a panel against r/R."""
    rtxt = ", ".join(f"{R * MM:.3g}" for R in sorted(Rs))
    ax.set_title(f"(b) case {case}" + (f", R = {rtxt} mm" if Rs else ""))
    ax.set_xlabel(r"$r/R$")
    ax.set_ylabel(ylabel)


def _finish(fig, chis, title, paper_points_drawn=False):
    """Shared chi_f legend on the right (with the paper points' entry) and the figure title."""
    if chis:
        fig.legend(handles=_chi_handles(chis) + ([_pp_handle()] if paper_points_drawn else []),
                   loc="outside right center")
    fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------- Fig. 6
@_figure_function
def fig6(datasets, constants, paper_points=None):
    """Fig. 6: (a) fraction of fine crossings per annulus (width r_f) against r, case A, each
    chi_f at its largest R, dashed lines: the bulk fine number fraction; (b) phi(r) against
    r/R for case A and case B with phi_c (1 - (r/R)^2)^(1/4) (dashed; the constant phi_c_nu4,
    fitted with nu = 4) for the monodisperse limits chi_f = 0 and 1; stars: the paper's ten
    simulations (``paper_points``; in (a) at their own R)."""
    fig = _new_figure(12.0, 8.8)
    axes = fig.subplot_mosaic([["a", "a"], ["A", "B"]], height_ratios=[1, 1.15])
    chis, pp_drawn = set(), False
    ax = axes["a"]
    ds = (datasets or {}).get("A")
    drawn, Rs = False, set()
    if ds is not None and "fine_fraction" in ds:
        for chi in ds.chi_f.values:
            R = _largest_R(ds, chi)
            if R is None:
                continue
            r, f, e = _profile(ds, "fine_fraction", chi, R)
            if _errorbar(ax, r * MM, f, e, chi=chi, line=False) is None:
                continue
            drawn = True
            Rs.add(R)
            chis.add(float(chi))
            if "fine_number_fraction" in ds:
                bulk = np.nanmean(_var(ds, "fine_number_fraction", chi_f=chi, R=R))
                if np.isfinite(bulk):
                    ax.axhline(bulk, color=chi_style(chi)["color"], ls="--", lw=1.3)
    pp = _pp_dataset(paper_points, "A")
    if pp is not None and "fine_fraction" in pp:
        for chi in pp.chi_f.values:
            R = _largest_R(pp, chi)
            if R is not None and 0 < float(chi) < 1:
                r, f, e = _profile(pp, "fine_fraction", chi, R)
                if _pp_errorbar(ax, r * MM, f, e, chi, size=9):
                    drawn = pp_drawn = True
                    Rs.add(R)
                    chis.add(float(chi))
    if drawn:
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlim(left=0)
        ax.text(0.99, 0.5, "dashed: bulk fine number fraction", transform=ax.transAxes, ha="right",
                va="center", fontsize=11, color="0.3",
                bbox=dict(facecolor="white", edgecolor="none", alpha=0.8))
    else:
        _no_data(ax)
    rtxt = ", ".join(f"{R * MM:.3g}" for R in sorted(Rs))
    ax.set_title("(a) case A" + (f", R = {rtxt} mm" if Rs else "") + r", annuli of width $r_f$")
    ax.set_xlabel(r"$r$ [mm]")
    ax.set_ylabel(r"fine fraction $N_f/N$")
    for case in ("A", "B"):
        ax = axes[case]
        d = (datasets or {}).get(case)
        drawn, Rs, fit_lines = False, set(), []
        if d is not None and "phi" in d:
            for chi in d.chi_f.values:
                R = _largest_R(d, chi)
                if R is None:
                    continue
                r, p, e = _profile(d, "phi", chi, R, "all")
                if _errorbar(ax, r / R, p, e, chi=chi) is None:
                    continue
                drawn = True
                Rs.add(R)
                chis.add(float(chi))
                if float(chi) in (0.0, 1.0):
                    row = select(constants, "phi_c_nu4", case, chi)
                    pc = _const(constants, "phi_c_nu4", case, chi)
                    if pc is not None and row.get("R") is not None and abs(float(row["R"]) - R) < 1e-12:
                        xx = np.linspace(0, 1, 200)
                        fit_lines.append(ax.plot(xx, models.volume_fraction_profile(xx, 1.0, pc[0], 4.0),
                                                 color=chi_style(chi)["color"], ls="--", lw=1.5,
                                                 label=rf"$\chi_f$ = {float(chi):g}: $\phi_c$ = {_pm(*pc, digits=3)}")[0])
        if _pp_profiles(ax, paper_points, case, "phi", lambda r, R: r / R):
            pp_drawn = drawn = True
            Rs |= {float(R) for R in _pp_dataset(paper_points, case).R.values}
        if drawn:
            ax.set_xlim(0, 1.03)
            ax.set_ylim(0, min(1.05, ax.get_ylim()[1]))      # phi <= 1; noisier points are clipped
            if fit_lines:
                ax.legend(handles=fit_lines, loc="lower left", title=r"$\phi_c[1-(r/R)^2]^{1/4}$")
        else:
            _no_data(ax)
        _label_scaled_panel(ax, case, Rs, r"volume fraction $\phi$")
    return _finish(fig, chis, f"Fig. 6: fine fraction and volume fraction at the outlet, {SIM}", pp_drawn)


# ---------------------------------------------------------------------------- Fig. 7
@_figure_function
def fig7(per_run, constants, paper_points=None):
    """Fig. 7: (a) Omega phi_c = W / (rho pi sqrt(g) R^(5/2)) against R per chi_f with the
    per-chi_f saturation fits phi_inf (1 - exp(-R/alpha)) (one panel per case); (b) the
    collapse against R' = R/r_e with the Eq. 7 fit (solid) and the paper's curve (dash-dot);
    the inset lists the fitted phi_inf, alpha next to the paper's 0.638 and 8.524; stars: the
    paper's ten simulations (``paper_points``), not part of the fits."""
    df = _finite_rows(per_run, ["omega_phi_c", "R", "R_prime"]) if per_run is not None else None
    cases = sorted(df.case.unique()) if df is not None and len(df) else []
    panel_cases = ["A", "B"] + [c for c in cases if c not in ("A", "B")]
    fig = _new_figure(12.6, 9.2)
    layout = [[f"a{c}" for c in panel_cases], ["b"] * len(panel_cases)]
    axes = fig.subplot_mosaic(layout)
    all_chis = set()
    for case in panel_cases:
        ax = axes[f"a{case}"]
        s = df[df.case == case] if df is not None and len(df) else None
        handles = []
        if s is not None and len(s):
            Rmin, Rmax = s.R.min(), s.R.max()
            RR = np.linspace(0.6 * Rmin, 1.15 * Rmax, 150)
            for chi, t in s.groupby("chi_f", sort=True):
                h = _errorbar(ax, t.R * MM, t.omega_phi_c, _col(t, "omega_phi_c_err"), chi=chi,
                              filled=_case_filled(case))
                if h is None:
                    continue
                all_chis.add(float(chi))
                pi_, al = (_const(constants, f"saturation_{n}", case, chi) for n in ("phi_inf", "alpha"))
                st = chi_style(chi)
                fitted = pi_ is not None and al is not None and al[0] > 0
                if fitted:
                    ax.plot(RR * MM, models.saturation(RR, pi_[0], al[0]), color=st["color"], lw=1.3)
                    lab = rf"{st['label']}: $\phi_\infty$ = {pi_[0]:.3f}, $\alpha$ = {al[0] * MM:.3g} mm"
                else:
                    lab = st["label"] + ": no fit"
                handles.append(Line2D([], [], ls="-" if fitted else "none", lw=1.3,
                                      **_marker_kw(chi, _case_filled(case)), label=lab))
        pp = _pp_rows(paper_points, case)
        if pp is not None:
            for chi, t in pp.groupby("chi_f", sort=True):
                if _pp_errorbar(ax, t.R * MM, t.omega_phi_c, t.omega_phi_c_err, chi):
                    all_chis.add(float(chi))
                    if not any(h.get_label() == PP_LABEL for h in handles):
                        handles.append(_pp_handle())
        if handles:
            ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=1, frameon=False,
                      title=r"fits $\phi_\infty(1 - e^{-R/\alpha})$")
        else:
            _no_data(ax)
        ax.set_xlabel(r"$R$ [mm]")
        ax.set_ylabel(r"$\Omega\phi_c = W/(\rho\pi\sqrt{g}R^{5/2})$")
        ax.set_title(f"(a) case {case}")
    ax = axes["b"]
    drawn_chis, drawn_cases = _plot_runs(ax, df, "R_prime", "omega_phi_c",
                                         (lambda s: _col(s, "omega_phi_c_err")) if df is not None else None)
    lines = []
    if _pp_runs(ax, paper_points, lambda t: _col(t, "R_prime"), lambda t: _col(t, "omega_phi_c"),
                lambda t: _col(t, "omega_phi_c_err")):
        lines.append(_pp_handle())
    if drawn_chis:
        ten = _pp_ten(paper_points)
        pp_R = [] if ten is None else ten.R_prime
        xmax = float(max(df.R_prime.max(), np.nanmax(pp_R) if len(pp_R) else 0.0))
        xx = np.linspace(0, 1.1 * xmax, 200)
        pi_, al = _const(constants, "phi_inf"), _const(constants, "alpha")
        if pi_ is not None and al is not None and al[0] > 0:
            lines.append(ax.plot(xx, models.collapse_eq7(xx, pi_[0], al[0]), color="k", lw=1.7,
                                 label="Eq. 7, fitted")[0])
        pub = models.PUBLISHED
        lines.append(ax.plot(xx, models.collapse_eq7(xx, pub["phi_inf"], pub["alpha"]), color="0.45", lw=1.5,
                             ls="-.", label="Eq. 7, paper")[0])
        txt = (r"$\phi_\infty$ = " + (_pm(*pi_) if pi_ else "n/a") + f" (paper {pub['phi_inf']})\n"
               + r"$\alpha$ = " + (_pm(*al) if al else "n/a") + f" (paper {pub['alpha']})")
        ax.text(0.98, 0.05, txt, transform=ax.transAxes, ha="right", va="bottom", fontsize=12,
                bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.5"))
        ax.set_xlim(0, 1.1 * xmax)
        ax.set_ylim(bottom=0)
        _runs_legend(ax, drawn_chis, drawn_cases, lines)
    else:
        _no_data(ax)
    ax.set_xlabel(r"$R' = R/r_e$")
    ax.set_ylabel(r"$\Omega\phi_c$")
    ax.set_title(r"(b) collapse, Eq. 7: $\Omega\phi_c = \phi_\infty(1 - e^{-R'/\alpha})$")
    fig.suptitle(f"Fig. 7: dimensionless flow rate, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 8
@_figure_function
def fig8(per_run, constants, paper_points=None):
    """Fig. 8: W / (rho sqrt(g) r_e^(5/2)) against R/r_e, every run, with Eq. 8
    pi phi_inf (1 - exp(-x/alpha)) x^(5/2) for the fitted (solid) and the paper's (dash-dot)
    phi_inf, alpha, and Beverloo (dashed) in the same variables, 2^(5/2) C <phi_B> (x - k)^(5/2)
    (rho_B / rho = the constant phi_B_mean); inset: the same on log-log axes; stars: the paper's ten
    simulations (``paper_points``), not part of the fits."""
    fig = _new_figure(9.4, 6.4)
    ax = fig.add_subplot()
    ins = ax.inset_axes([0.09, 0.50, 0.36, 0.44])
    df = _finite_rows(per_run, ["W", "rho", "r_e", "R"]) if per_run is not None else None

    def y(s):
        return _col(s, "W") / (_col(s, "rho") * math.sqrt(G) * _col(s, "r_e") ** 2.5)

    def yerr(s):
        return _clean_err(_col(s, "W_err")) / (_col(s, "rho") * math.sqrt(G) * _col(s, "r_e") ** 2.5)

    def x(s):
        return _col(s, "R") / _col(s, "r_e")

    chis, cases = _plot_runs(ax, df, x, y, yerr)
    _plot_runs(ins, df, x, y, None)
    extra = []
    pp_x = pp_y = np.zeros(0)
    if _pp_runs(ax, paper_points, x, y, yerr):
        _pp_runs(ins, paper_points, x, y)
        extra.append(_pp_handle())
        ten = _pp_ten(paper_points)
        pp_x, pp_y = x(ten), y(ten)
    if chis:
        xs, ys = np.concatenate([x(df), pp_x]), np.concatenate([y(df), pp_y])
        lo, hi = float(np.nanmin(xs)), float(np.nanmax(xs))
        xx = np.linspace(0.0, 1.08 * hi, 300)
        xl = np.geomspace(0.85 * lo, 1.15 * hi, 200)
        pub = models.PUBLISHED
        curves = []
        pi_, al = _const(constants, "phi_inf"), _const(constants, "alpha")
        if pi_ is not None and al is not None and al[0] > 0:
            curves.append((lambda t: math.pi * models.collapse_eq7(t, pi_[0], al[0]) * t**2.5,
                           dict(color="k", lw=1.8, ls="-"),
                           "Eq. 8, fitted\n" + rf"($\phi_\infty$ = {pi_[0]:.3f}, $\alpha$ = {al[0]:.3g})"))
        else:
            extra.append(Line2D([], [], color="k", ls=":", label="Eq. 8 fit: constants missing"))
        curves.append((lambda t: math.pi * models.collapse_eq7(t, pub["phi_inf"], pub["alpha"]) * t**2.5,
                       dict(color="0.45", lw=1.6, ls="-."),
                       "Eq. 8, paper\n" + rf"($\phi_\infty$ = {pub['phi_inf']}, $\alpha$ = {pub['alpha']})"))
        C, k = _const(constants, "beverloo_C"), _const(constants, "beverloo_k")
        phib = (_const(constants, "phi_B_mean") or (math.nan,))[0]
        if C is not None and k is not None and np.isfinite(phib):
            curves.append((lambda t: 2**2.5 * C[0] * phib * np.clip(t - k[0], 0, None) ** 2.5,
                           dict(color="k", lw=1.6, ls="--"),
                           "Beverloo, Eq. 3\n" + rf"($C$ = {C[0]:.3g}, $k$ = {k[0]:.3g}," + "\n"
                           + rf"$\rho_B/\rho = \langle\phi_B\rangle$ = {phib:.3f})"))
        else:
            extra.append(Line2D([], [], color="k", ls=":", label="Beverloo: constants missing"))
        for f, style, label in curves:
            extra.append(ax.plot(xx, f(xx), label=label, **style)[0])
            yl = f(xl)
            okl = yl > 0
            ins.plot(xl[okl], yl[okl], **style)
        ax.set_xlim(0, 1.08 * hi)
        ax.set_ylim(0, 1.1 * float(np.nanmax(ys)))
        ins.set_xscale("log")
        ins.set_yscale("log")
        nice = [v for v in (1, 2, 3, 5, 10, 20, 30, 50, 100, 200, 300, 500) if 0.85 * lo <= v <= 1.15 * hi]
        if len(nice) >= 2:
            ins.set_xticks(nice, [f"{v:g}" for v in nice])
            ins.xaxis.set_minor_formatter(NullFormatter())
        ins.set_xlabel(r"$R/r_e$", fontsize=11, labelpad=1)
        ins.tick_params(labelsize=10, which="both")
        ins.set_title("log-log", fontsize=11, pad=3)
    else:
        _no_data(ax)
        ins.set_visible(False)
    ax.set_xlabel(r"$R/r_e$")
    ax.set_ylabel(r"$W / (\rho\sqrt{g}\, r_e^{5/2})$")
    _runs_legend(ax, chis, cases, extra)
    fig.suptitle(f"Fig. 8: collapsed flow rate, Eq. 8 and Beverloo, {SIM}")
    return fig


# ------------------------------------------------------------------- sensitivity study
@_figure_function
def sensitivity(ds):
    """What moves the flow rate (siloflow.sensitivity.level_table): one panel per quantity,
    the relative change level / base - 1 [%] of every factor's levels with its error bar
    (seed means), rows sorted by the size of the change of W (largest at the top); filled
    markers where the change exceeds two standard errors."""
    from .sensitivity import QUANTITIES, significant

    rows = np.arange(1, ds.sizes["level"])
    order = rows[np.argsort(-np.nan_to_num(np.abs(ds.W_rel.values[rows]), nan=-1.0), kind="stable")][::-1]
    labels = [f"{ds.factor_label.values[i]}: {ds.level_value.values[i]} (base {ds.base_value.values[i]})"
              for i in order]
    fig = _new_figure(17, 0.42 * len(order) + 3.0)
    axes = fig.subplots(2, 4, sharey=True)
    y = np.arange(len(order))
    for ax, (q, (label, _)) in zip(axes.flat, QUANTITIES.items()):
        rel, err = 100 * ds[q + "_rel"].values[order], 100 * ds[q + "_rel_err"].values[order]
        sig = significant(ds, q)[order]
        ok = np.isfinite(rel)
        ax.axvline(0.0, color="0.5", lw=1)
        for filled in (True, False):
            sel = ok & (sig == filled)
            ax.errorbar(rel[sel], y[sel], xerr=_clean_err(err[sel]), linestyle="none", marker="o",
                        color="#0072B2", markerfacecolor="#0072B2" if filled else "white", markeredgewidth=1.3)
        if not ok.any():
            _no_data(ax)
        base, base_err = float(ds[q].values[0]), float(ds[q + "_err"].values[0])
        ax.set_title(f"{label}\nbase {_pm(base, base_err)}", fontsize=11)
        ax.set_xlabel("change against the base [%]")
        ax.set_yticks(y, labels)
        ax.grid(axis="x", color="0.9")
    w8, w8e = float(ds.W_over_eq8.values[0]), float(ds.W_over_eq8_err.values[0])
    fig.suptitle(f"{SIM}: one factor at a time around the base point; base W / Eq. 8 (paper's constants) = "
                 f"{_pm(w8, w8e)}; filled: change > 2 standard errors")
    return fig
