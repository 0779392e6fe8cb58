"""The paper's figures (Madrid, Asencio & Maza, PRE 96, 022904 (2017), Figs. 1(b)-8) from the
silodem simulations: one public function per figure.

Every function takes the data it needs and ``path``, the output PDF; it also writes the PNG
next to it (same stem, ``.png``, 200 dpi) and returns the matplotlib Figure (not registered
with pyplot, so nothing is left open).  Inputs are those of :mod:`siloflow.datasets` (case
Datasets, SI units) and :func:`siloflow.constants.fit_all` (constants, per_run).
Lengths are plotted in mm, velocities in m/s or mm/s, W in kg/s.

Styles (siloflow.plotting): one colour (Okabe-Ito, colour-blind safe) and one marker per
chi_f, the same in every figure; where both cases share a panel, case A is drawn with filled and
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

import math

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import NullFormatter

from . import models, overlays
from .constants import select
from .models import G
from .plot_data import (case_names, column, constant_value, finite_rows, largest_radius, profile,
                        scalar_vs_R, seed_mean_and_error, seed_last)
from .plotting import (COARSE_COLOUR, FINE_COLOUR, MM, SIM, case_filled, case_handles, chi_handles, chi_style,
                       clean_errors, errorbar, figure_function, marker_style, new_figure, no_data, plus_minus)

__all__ = ["fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8"]


# ---------------------------------------------------------------------------- Fig. 1
def _preset_of(cases_presets, case="A"):
    if cases_presets is None:
        return {}
    if "r_fine" in cases_presets:
        return cases_presets
    if case in cases_presets:
        return cases_presets[case]
    return next(iter(cases_presets.values()), {})


@figure_function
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
    fig = new_figure(6.4, 6.0)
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
        no_data(ax, "no orifice radii")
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


@figure_function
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
    fig = new_figure(max(w_ax + 1.4, 5.6), min(max(w_ax * aspect + 1.8, 4.2), 10.5))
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
            no_data(ax, "no grain cuts the plane y = 0")
    else:
        no_data(ax)
    _draw_silo_section(ax, Rs, top, orifice_radius)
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


def _draw_silo_section(ax, Rs: float, top: float, orifice_radius=None) -> None:
    """The silo's walls up to ``top`` [m] and its base, with the orifice's gap if given [m]."""
    wall = dict(color="k", lw=2.2, solid_capstyle="butt")
    ax.plot([-Rs * MM, -Rs * MM], [0, top * MM], **wall)
    ax.plot([Rs * MM, Rs * MM], [0, top * MM], **wall)
    if orifice_radius and np.isfinite(orifice_radius) and 0 < orifice_radius < Rs:
        Ro = float(orifice_radius)
        ax.plot([-Rs * MM, -Ro * MM], [0, 0], **wall)
        ax.plot([Ro * MM, Rs * MM], [0, 0], **wall)
    else:
        ax.plot([-Rs * MM, Rs * MM], [0, 0], **wall)


# ---------------------------------------------------------------------------- Fig. 2
@figure_function
def fig2(datasets, paper_points=None):
    """Fig. 2: (a) W against R and (b) the bulk downward velocity v_S against R, per chi_f;
    one column per case (seed means, error bars: standard errors; lines guide the eye); stars:
    the paper's ten simulations (``paper_points``: siloflow.paper_points.read_reference)."""
    cases = case_names(datasets) or ["-"]
    fig = new_figure(4.3 * len(cases) + 1.9, 7.4)
    axes = fig.subplots(2, len(cases), squeeze=False)
    chis, pp_drawn = set(), False
    for j, case in enumerate(cases):
        ds = (datasets or {}).get(case)
        for i, (name, scale, ylabel) in enumerate((("W", 1.0, r"$W$ [kg/s]"), ("v_S", MM, r"$v_S$ [mm/s]"))):
            ax = axes[i, j]
            drawn = False
            if ds is not None and name in ds:
                for chi in ds.chi_f.values:
                    R, m, e = scalar_vs_R(ds, name, chi)
                    if errorbar(ax, R * MM, m * scale, e * scale, chi=chi, line=True) is not None:
                        drawn = True
                        chis.add(float(chi))
            pp = overlays.case_dataset(paper_points, case)
            if pp is not None and name in pp:
                for chi in pp.chi_f.values:
                    R, m, e = scalar_vs_R(pp, name, chi)
                    if overlays.errorbar(ax, R * MM, m * scale, e * scale, chi):
                        drawn = pp_drawn = True
                        chis.add(float(chi))
            if not drawn:
                no_data(ax)
            ax.set_xlabel(r"$R$ [mm]")
            ax.set_ylabel(ylabel)
            ax.set_title(f"({'ab'[i]}) case {case}")
    if chis:
        fig.legend(handles=chi_handles(chis, line=True) + ([overlays.handle()] if pp_drawn else []),
                   loc="outside right center")
    fig.suptitle(f"Fig. 2: flow rate and bulk velocity against R, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 3
@figure_function
def fig3(datasets, constants):
    """Fig. 3: (a) W against v_S per chi_f with the line through the origin of slope
    rho phi_B pi R_S^2 (phi_B from the phi_B_slope constants); (b) box plots of the runs'
    phi_B per chi_f (box 25-75 %, whiskers 10-90 %), crosses: the mean per orifice R, grey
    circles: the slope estimates.  One column per case."""
    cases = case_names(datasets) or ["-"]
    fig = new_figure(4.4 * len(cases) + 2.4, 7.8)
    axes = fig.subplots(2, len(cases), squeeze=False)
    chis, box_legend = set(), False
    for j, case in enumerate(cases):
        ds = (datasets or {}).get(case)
        _fig3_flow_panel(axes[0, j], ds, case, constants, chis)
        box_legend |= _fig3_packing_panel(axes[1, j], ds, case, constants, chis)
    if chis:
        fig.legend(handles=chi_handles(chis), loc="outside right center")
    if box_legend:
        handles = [Patch(facecolor="0.85", edgecolor="k", label=r"(b) runs' $\phi_B$: box 25-75 %, whiskers 10-90 %"),
                   Line2D([], [], ls="none", marker="x", color="k", markersize=8, mew=1.6, label="mean per orifice R"),
                   Line2D([], [], ls="none", marker="o", color="0.55", markeredgecolor="0.3", markersize=9,
                          label=r"slope of $W(v_S)$ (a)")]
        fig.legend(handles=handles, loc="outside lower center", ncols=3)
    fig.suptitle(f"Fig. 3: W against $v_S$ and the bulk volume fraction, {SIM}")
    return fig


def _fig3_flow_panel(ax, ds, case, constants, chis: set) -> None:
    """Fig. 3(a) of one case: W against v_S per chi_f and the line of slope rho phi_B pi R_S^2;
    adds the chi_f drawn to ``chis``."""
    drawn, missing = False, []
    if ds is not None:
        for chi in ds.chi_f.values:
            _, w, we = scalar_vs_R(ds, "W", chi)
            _, v, ve = scalar_vs_R(ds, "v_S", chi)
            if errorbar(ax, v * MM, w, we, xerr=ve * MM, chi=chi) is None:
                continue
            drawn = True
            chis.add(float(chi))
            c = constant_value(constants, "phi_B_slope", case, chi)
            rho = np.nanmean(seed_last(ds, "rho", chi_f=chi)) if "rho" in ds else np.nan
            Rs = np.nanmean(seed_last(ds, "silo_radius", chi_f=chi)) if "silo_radius" in ds else np.nan
            if c is None or not (np.isfinite(rho) and np.isfinite(Rs)):
                missing.append(f"{float(chi):g}")
                continue
            vv = np.linspace(0, np.nanmax(v) * 1.08, 20)
            ax.plot(vv * MM, rho * c[0] * math.pi * Rs**2 * vv, color=chi_style(chi)["color"], lw=1.3)
    if not drawn:
        no_data(ax)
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


def _fig3_packing_panel(ax, ds, case, constants, chis: set) -> bool:
    """Fig. 3(b) of one case: box plots of the runs' phi_B per chi_f, the mean per R and the
    slope estimate; adds the chi_f drawn to ``chis``; True if any box was drawn."""
    groups, labels, means, slopes = [], [], [], []
    if ds is not None and "phi_B" in ds:
        for chi in ds.chi_f.values:
            v = seed_last(ds, "phi_B", chi_f=chi)
            if v is None:
                continue
            v = np.atleast_2d(v)
            per_R, _ = seed_mean_and_error(v, None)
            flat = v[np.isfinite(v)]
            if flat.size == 0:
                continue
            groups.append(flat)
            labels.append(f"{float(chi):g}")
            means.append(per_R[np.isfinite(per_R)])
            slopes.append(constant_value(constants, "phi_B_slope", case, chi))
            chis.add(float(chi))
    ax.set_xlabel(r"$\chi_f$")
    ax.set_ylabel(r"bulk volume fraction $\phi_B$")
    ax.set_title(f"(b) case {case}")
    if not groups:
        no_data(ax)
        return False
    pos = np.arange(len(groups))
    bp = ax.boxplot(groups, positions=pos, widths=0.55, whis=(10, 90), showfliers=False,
                    patch_artist=True, medianprops=dict(color="k", lw=1.5))
    for patch, lab in zip(bp["boxes"], labels):
        patch.set_facecolor(chi_style(float(lab))["color"])
        patch.set_alpha(0.35)
    for x, m in zip(pos, means):
        ax.plot(np.full(m.size, x), m, ls="none", marker="x", color="k", markersize=8, mew=1.6)
    for x, slope in zip(pos, slopes):
        if slope is not None:
            ax.errorbar([x + 0.33], [slope[0]], yerr=[clean_errors([slope[1]])[0]], ls="none", marker="o",
                        markersize=9, color="0.55", markeredgecolor="0.3", elinewidth=1.2)
    ax.set_xticks(pos, labels)
    ax.set_xlim(-0.6, len(groups) - 0.4)
    return True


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
        h = errorbar(ax, np.asarray(xs, float), np.asarray(ys, float), None if ye is None else np.asarray(ye, float),
                      xerr=None if xe is None else np.asarray(xe, float), chi=chi, filled=case_filled(case))
        if h is not None:
            chis.add(float(chi))
            if case not in cases:
                cases.append(case)
    return chis, cases


def _runs_legend(ax, chis, cases, extra=()):
    """One legend right of the axes (inside the layout): lines, chi_f styles, case fills."""
    filled = case_filled(cases[0]) if len(cases) == 1 else True
    handles = list(extra) + chi_handles(chis, filled) + (case_handles(cases) if len(cases) > 1 else [])
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)


@figure_function
def fig4(per_run, constants):
    """Fig. 4: dimensionless Beverloo collapse, (W / (rho_B sqrt(g) d_e^(5/2)))^(2/5) against
    D/d_e (rho_B = rho phi_B, d_e = 2 r_e, D = 2 R), every run; the line C^(2/5)(D/d_e - k)
    with the fitted C and k (beverloo_C, beverloo_k)."""
    fig = new_figure(8.6, 5.6)
    ax = fig.add_subplot()
    df = finite_rows(per_run, ["W", "rho", "phi_B", "r_e", "R"]) if per_run is not None else None

    def y(s):
        return (column(s, "W") / (column(s, "rho") * column(s, "phi_B") * math.sqrt(G) * (2 * column(s, "r_e")) ** 2.5)) ** 0.4

    def yerr(s):
        rel = np.hypot(clean_errors(column(s, "W_err")) / column(s, "W"), clean_errors(column(s, "phi_B_err")) / column(s, "phi_B"))
        return 0.4 * y(s) * rel

    chis, cases = _plot_runs(ax, df, lambda s: column(s, "R") / column(s, "r_e"), y, yerr)
    extra = []
    C, k = constant_value(constants, "beverloo_C"), constant_value(constants, "beverloo_k")
    if chis:
        xs = df.R.to_numpy(float) / df.r_e.to_numpy(float)
        lo, hi = np.nanmin(xs), np.nanmax(xs)
        if C is not None and k is not None and C[0] > 0:
            xx = np.linspace(min(k[0], lo) if k[0] > 0 else 0.0, hi * 1.05, 100)
            extra.append(ax.plot(xx, C[0] ** 0.4 * np.clip(xx - k[0], 0, None), color="k", lw=1.6,
                                 label="Beverloo, Eq. 3:\n" + r"$C^{2/5}(D/d_e - k)$" + f"\nC = {plus_minus(*C)}\nk = {plus_minus(*k)}")[0])
        else:
            extra.append(Line2D([], [], color="k", ls=":", label="Beverloo fit: constants missing"))
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
    else:
        no_data(ax)
    ax.set_xlabel(r"$D/d_e$")
    ax.set_ylabel(r"$\left(W / \rho_B \sqrt{g}\, d_e^{5/2}\right)^{2/5}$")
    _runs_legend(ax, chis, cases, extra)
    fig.suptitle(f"Fig. 4: Beverloo collapse with the effective size $d_e$, {SIM}")
    return fig


# ---------------------------------------------------------------------------- Fig. 5


def _velocity_panel(ax, ds, chi, R, species, constants, case):
    """V(r) of one species with the sqrt(2gR)(1-(r/R)^2)^(1/2) line and the fit; True if drawn."""
    r, v, e = profile(ds, "V", chi, R, species)
    colour = FINE_COLOUR if species == "fine" else COARSE_COLOUR
    if r.size == 0:
        no_data(ax)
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


@figure_function
def fig5(datasets, constants, paper_points=None):
    """Fig. 5: (a) V(r) of the coarse and the fine grains of case A at the chi_f closest to 0.5
    and the largest R, with sqrt(2gR)(1-(r/R)^2)^(1/2) and the per-species fit (dashed; the
    constants gamma_fine, a_fine, gamma_coarse, a_coarse);
    (b) V / sqrt(2gR) against r/R for every chi_f (species 'all', largest R), case A and B;
    stars: the paper's ten simulations (``paper_points``)."""
    fig = new_figure(11.6, 8.8)
    axes = fig.subplot_mosaic([["coarse", "fine"], ["A", "B"]])
    ds = (datasets or {}).get("A")
    chi_sel, R_sel = None, None
    if ds is not None:
        mixed = [float(c) for c in ds.chi_f.values if 0 < float(c) < 1 and largest_radius(ds, c) is not None]
        pool = mixed or [float(c) for c in ds.chi_f.values if largest_radius(ds, c) is not None]
        if pool:
            chi_sel = min(pool, key=lambda c: abs(c - 0.5))
            R_sel = largest_radius(ds, chi_sel)
    for sp in ("coarse", "fine"):
        ax = axes[sp]
        if chi_sel is None:
            no_data(ax)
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
                R = largest_radius(d, chi)
                if R is None:
                    continue
                r, v, e = profile(d, "V", chi, R, "all")
                scale = math.sqrt(2 * G * R)
                if errorbar(ax, r / R, v / scale, e / scale, chi=chi) is not None:
                    drawn = True
                    chis.add(float(chi))
                    Rs.add(R)
        pp = overlays.draw_profiles(ax, paper_points, case, "V", lambda r, R: r / R, lambda R: math.sqrt(2 * G * R))
        if pp:
            pp_drawn = drawn = True
            Rs |= {float(R) for R in overlays.case_dataset(paper_points, case).R.values}
        xx = np.linspace(0, 1, 200)
        if drawn:
            ax.plot(xx, np.sqrt(1 - xx**2), color="k", lw=1.6, label=r"$[1-(r/R)^2]^{1/2}$")
            ax.legend(loc="lower left")
            ax.set_xlim(0, 1.03)
            ax.set_ylim(bottom=0)
        else:
            no_data(ax)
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
        fig.legend(handles=chi_handles(chis) + ([overlays.handle()] if paper_points_drawn else []),
                   loc="outside right center")
    fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------- Fig. 6
@figure_function
def fig6(datasets, constants, paper_points=None):
    """Fig. 6: (a) fraction of fine crossings per annulus (width r_f) against r, case A, each
    chi_f at its largest R, dashed lines: the bulk fine number fraction; (b) phi(r) against
    r/R for case A and case B with phi_c (1 - (r/R)^2)^(1/4) (dashed; the constant phi_c_nu4,
    fitted with nu = 4) for the monodisperse limits chi_f = 0 and 1; stars: the paper's ten
    simulations (``paper_points``; in (a) at their own R)."""
    fig = new_figure(12.0, 8.8)
    axes = fig.subplot_mosaic([["a", "a"], ["A", "B"]], height_ratios=[1, 1.15])
    chis = set()
    pp_drawn = _fig6_fine_fraction_panel(axes["a"], (datasets or {}).get("A"), paper_points, chis)
    for case in ("A", "B"):
        pp_drawn |= _fig6_volume_fraction_panel(axes[case], (datasets or {}).get(case), case, constants,
                                                paper_points, chis)
    return _finish(fig, chis, f"Fig. 6: fine fraction and volume fraction at the outlet, {SIM}", pp_drawn)


def _fig6_fine_fraction_panel(ax, ds, paper_points, chis: set) -> bool:
    """Fig. 6(a): case A's fine fraction per annulus at each chi_f's largest R, the bulk
    fraction dashed, the paper points' mixtures as stars; adds the chi_f drawn to ``chis``;
    True if a star was drawn."""
    drawn, pp_drawn, Rs = False, False, set()
    if ds is not None and "fine_fraction" in ds:
        for chi in ds.chi_f.values:
            R = largest_radius(ds, chi)
            if R is None:
                continue
            r, f, e = profile(ds, "fine_fraction", chi, R)
            if errorbar(ax, r * MM, f, e, chi=chi, line=False) is None:
                continue
            drawn = True
            Rs.add(R)
            chis.add(float(chi))
            if "fine_number_fraction" in ds:
                bulk = np.nanmean(seed_last(ds, "fine_number_fraction", chi_f=chi, R=R))
                if np.isfinite(bulk):
                    ax.axhline(bulk, color=chi_style(chi)["color"], ls="--", lw=1.3)
    pp = overlays.case_dataset(paper_points, "A")
    if pp is not None and "fine_fraction" in pp:
        for chi in pp.chi_f.values:
            R = largest_radius(pp, chi)
            if R is not None and 0 < float(chi) < 1:
                r, f, e = profile(pp, "fine_fraction", chi, R)
                if overlays.errorbar(ax, r * MM, f, e, chi, size=9):
                    drawn = pp_drawn = True
                    Rs.add(R)
                    chis.add(float(chi))
    if drawn:
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlim(left=0)
        # the dashed lines named in a legend entry, placed where it covers the fewest points
        ax.legend(handles=[Line2D([], [], color="0.3", ls="--", lw=1.3,
                                  label=r"bulk fine number fraction (each $\chi_f$'s colour)")],
                  loc="best")
    else:
        no_data(ax)
    rtxt = ", ".join(f"{R * MM:.3g}" for R in sorted(Rs))
    ax.set_title("(a) case A" + (f", R = {rtxt} mm" if Rs else "") + r", annuli of width $r_f$")
    ax.set_xlabel(r"$r$ [mm]")
    ax.set_ylabel(r"fine fraction $N_f/N$")
    return pp_drawn


def _fig6_volume_fraction_panel(ax, d, case, constants, paper_points, chis: set) -> bool:
    """Fig. 6(b) of one case: phi(r) against r/R at each chi_f's largest R, the fits with
    nu = 4 of the monodisperse limits dashed, the paper points as stars; adds the chi_f
    drawn to ``chis``; True if a star was drawn."""
    drawn, pp_drawn, Rs, fit_lines = False, False, set(), []
    if d is not None and "phi" in d:
        for chi in d.chi_f.values:
            R = largest_radius(d, chi)
            if R is None:
                continue
            r, p, e = profile(d, "phi", chi, R, "all")
            if errorbar(ax, r / R, p, e, chi=chi) is None:
                continue
            drawn = True
            Rs.add(R)
            chis.add(float(chi))
            if float(chi) in (0.0, 1.0):
                row = select(constants, "phi_c_nu4", case, chi)
                pc = constant_value(constants, "phi_c_nu4", case, chi)
                if pc is not None and row.get("R") is not None and abs(float(row["R"]) - R) < 1e-12:
                    xx = np.linspace(0, 1, 200)
                    fit_lines.append(ax.plot(xx, models.volume_fraction_profile(xx, 1.0, pc[0], 4.0),
                                             color=chi_style(chi)["color"], ls="--", lw=1.5,
                                             label=rf"$\chi_f$ = {float(chi):g}: $\phi_c$ = "
                                                   f"{plus_minus(*pc, digits=3)}")[0])
    if overlays.draw_profiles(ax, paper_points, case, "phi", lambda r, R: r / R):
        pp_drawn = drawn = True
        Rs |= {float(R) for R in overlays.case_dataset(paper_points, case).R.values}
    if drawn:
        ax.set_xlim(0, 1.03)
        ax.set_ylim(0, min(1.05, ax.get_ylim()[1]))      # phi <= 1; noisier points are clipped
        if fit_lines:
            ax.legend(handles=fit_lines, loc="lower left", title=r"$\phi_c[1-(r/R)^2]^{1/4}$")
    else:
        no_data(ax)
    _label_scaled_panel(ax, case, Rs, r"volume fraction $\phi$")
    return pp_drawn


# ---------------------------------------------------------------------------- Fig. 7
@figure_function
def fig7(per_run, constants, paper_points=None):
    """Fig. 7: (a) Omega phi_c = W / (rho pi sqrt(g) R^(5/2)) against R per chi_f with the
    per-chi_f saturation fits phi_inf (1 - exp(-R/alpha)) (one panel per case); (b) the
    collapse against R' = R/r_e with the Eq. 7 fit (solid) and the paper's curve (dash-dot);
    the inset lists the fitted phi_inf, alpha next to the paper's 0.638 and 8.524; stars: the
    paper's ten simulations (``paper_points``), not part of the fits."""
    df = finite_rows(per_run, ["omega_phi_c", "R", "R_prime"]) if per_run is not None else None
    cases = sorted(df.case.unique()) if df is not None and len(df) else []
    panel_cases = ["A", "B"] + [c for c in cases if c not in ("A", "B")]
    fig = new_figure(12.6, 9.2)
    layout = [[f"a{c}" for c in panel_cases], ["b"] * len(panel_cases)]
    axes = fig.subplot_mosaic(layout)
    all_chis = set()
    for case in panel_cases:
        s = df[df.case == case] if df is not None and len(df) else None
        _fig7_saturation_panel(axes[f"a{case}"], s, case, constants, paper_points, all_chis)
    _fig7_collapse_panel(axes["b"], df, constants, paper_points)
    fig.suptitle(f"Fig. 7: dimensionless flow rate, {SIM}")
    return fig


def _fig7_saturation_panel(ax, s, case, constants, paper_points, all_chis: set) -> None:
    """Fig. 7(a) of one case: Omega phi_c against R per chi_f (``s``: the case's runs) with the
    per-chi_f saturation fits, the paper points as stars; adds the chi_f drawn to ``all_chis``."""
    handles = []
    if s is not None and len(s):
        Rmin, Rmax = s.R.min(), s.R.max()
        RR = np.linspace(0.6 * Rmin, 1.15 * Rmax, 150)
        for chi, t in s.groupby("chi_f", sort=True):
            h = errorbar(ax, t.R * MM, t.omega_phi_c, column(t, "omega_phi_c_err"), chi=chi,
                         filled=case_filled(case))
            if h is None:
                continue
            all_chis.add(float(chi))
            pi_, al = (constant_value(constants, f"saturation_{n}", case, chi) for n in ("phi_inf", "alpha"))
            st = chi_style(chi)
            fitted = pi_ is not None and al is not None and al[0] > 0
            if fitted:
                ax.plot(RR * MM, models.saturation(RR, pi_[0], al[0]), color=st["color"], lw=1.3)
                lab = rf"{st['label']}: $\phi_\infty$ = {pi_[0]:.3f}, $\alpha$ = {al[0] * MM:.3g} mm"
            else:
                lab = st["label"] + ": no fit"
            handles.append(Line2D([], [], ls="-" if fitted else "none", lw=1.3,
                                  **marker_style(chi, case_filled(case)), label=lab))
    pp = overlays.case_rows(paper_points, case)
    if pp is not None:
        for chi, t in pp.groupby("chi_f", sort=True):
            if overlays.errorbar(ax, t.R * MM, t.omega_phi_c, t.omega_phi_c_err, chi):
                all_chis.add(float(chi))
                if not any(h.get_label() == overlays.LABEL for h in handles):
                    handles.append(overlays.handle())
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=1, frameon=False,
                  title=r"fits $\phi_\infty(1 - e^{-R/\alpha})$")
    else:
        no_data(ax)
    ax.set_xlabel(r"$R$ [mm]")
    ax.set_ylabel(r"$\Omega\phi_c = W/(\rho\pi\sqrt{g}R^{5/2})$")
    ax.set_title(f"(a) case {case}")


def _fig7_collapse_panel(ax, df, constants, paper_points) -> None:
    """Fig. 7(b): every run against R' = R/r_e, Eq. 7 fitted and the paper's, the inset with
    phi_inf and alpha beside the paper's, the paper points as stars."""
    drawn_chis, drawn_cases = _plot_runs(ax, df, "R_prime", "omega_phi_c",
                                         (lambda s: column(s, "omega_phi_c_err")) if df is not None else None)
    lines = []
    if overlays.draw_runs(ax, paper_points, lambda t: column(t, "R_prime"), lambda t: column(t, "omega_phi_c"),
                          lambda t: column(t, "omega_phi_c_err")):
        lines.append(overlays.handle())
    if drawn_chis:
        ten = overlays.ten_points(paper_points)
        pp_R = [] if ten is None else ten.R_prime
        xmax = float(max(df.R_prime.max(), np.nanmax(pp_R) if len(pp_R) else 0.0))
        xx = np.linspace(0, 1.1 * xmax, 200)
        pi_, al = constant_value(constants, "phi_inf"), constant_value(constants, "alpha")
        if pi_ is not None and al is not None and al[0] > 0:
            lines.append(ax.plot(xx, models.collapse_eq7(xx, pi_[0], al[0]), color="k", lw=1.7,
                                 label="Eq. 7, fitted")[0])
        pub = models.PUBLISHED
        lines.append(ax.plot(xx, models.collapse_eq7(xx, pub["phi_inf"], pub["alpha"]), color="0.45", lw=1.5,
                             ls="-.", label="Eq. 7, paper")[0])
        txt = (r"$\phi_\infty$ = " + (plus_minus(*pi_) if pi_ else "n/a") + f" (paper {pub['phi_inf']})\n"
               + r"$\alpha$ = " + (plus_minus(*al) if al else "n/a") + f" (paper {pub['alpha']})")
        ax.text(0.98, 0.05, txt, transform=ax.transAxes, ha="right", va="bottom", fontsize=12,
                bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.5"))
        ax.set_xlim(0, 1.1 * xmax)
        ax.set_ylim(bottom=0)
        _runs_legend(ax, drawn_chis, drawn_cases, lines)
    else:
        no_data(ax)
    ax.set_xlabel(r"$R' = R/r_e$")
    ax.set_ylabel(r"$\Omega\phi_c$")
    ax.set_title(r"(b) collapse, Eq. 7: $\Omega\phi_c = \phi_\infty(1 - e^{-R'/\alpha})$")


# ---------------------------------------------------------------------------- Fig. 8
@figure_function
def fig8(per_run, constants, paper_points=None):
    """Fig. 8: W / (rho sqrt(g) r_e^(5/2)) against R/r_e, every run, with Eq. 8
    pi phi_inf (1 - exp(-x/alpha)) x^(5/2) for the fitted (solid) and the paper's (dash-dot)
    phi_inf, alpha, and Beverloo (dashed) in the same variables, 2^(5/2) C <phi_B> (x - k)^(5/2)
    (rho_B / rho = the constant phi_B_mean); inset: the same on log-log axes; stars: the paper's ten
    simulations (``paper_points``), not part of the fits."""
    fig = new_figure(9.4, 6.4)
    ax = fig.add_subplot()
    ins = ax.inset_axes([0.09, 0.50, 0.36, 0.44])
    df = finite_rows(per_run, ["W", "rho", "r_e", "R"]) if per_run is not None else None

    def y(s):
        return column(s, "W") / (column(s, "rho") * math.sqrt(G) * column(s, "r_e") ** 2.5)

    def yerr(s):
        return clean_errors(column(s, "W_err")) / (column(s, "rho") * math.sqrt(G) * column(s, "r_e") ** 2.5)

    def x(s):
        return column(s, "R") / column(s, "r_e")

    chis, cases = _plot_runs(ax, df, x, y, yerr)
    _plot_runs(ins, df, x, y, None)
    extra = []
    pp_x = pp_y = np.zeros(0)
    if overlays.draw_runs(ax, paper_points, x, y, yerr):
        overlays.draw_runs(ins, paper_points, x, y)
        extra.append(overlays.handle())
        ten = overlays.ten_points(paper_points)
        pp_x, pp_y = x(ten), y(ten)
    if chis:
        xs, ys = np.concatenate([x(df), pp_x]), np.concatenate([y(df), pp_y])
        lo, hi = float(np.nanmin(xs)), float(np.nanmax(xs))
        xx = np.linspace(0.0, 1.08 * hi, 300)
        xl = np.geomspace(0.85 * lo, 1.15 * hi, 200)
        for f, style, label in _fig8_curves(constants, extra):
            extra.append(ax.plot(xx, f(xx), label=label, **style)[0])
            yl = f(xl)
            okl = yl > 0
            ins.plot(xl[okl], yl[okl], **style)
        ax.set_xlim(0, 1.08 * hi)
        ax.set_ylim(0, 1.1 * float(np.nanmax(ys)))
        _fig8_log_inset(ins, lo, hi)
    else:
        no_data(ax)
        ins.set_visible(False)
    ax.set_xlabel(r"$R/r_e$")
    ax.set_ylabel(r"$W / (\rho\sqrt{g}\, r_e^{5/2})$")
    _runs_legend(ax, chis, cases, extra)
    fig.suptitle(f"Fig. 8: collapsed flow rate, Eq. 8 and Beverloo, {SIM}")
    return fig


def _fig8_curves(constants, missing: list) -> list:
    """(function of R/r_e, line style, label) of Eq. 8 fitted and the paper's, and of Beverloo
    in the same variables; a curve whose constants are missing adds a note to ``missing``."""
    pub = models.PUBLISHED
    curves = []
    pi_, al = constant_value(constants, "phi_inf"), constant_value(constants, "alpha")
    if pi_ is not None and al is not None and al[0] > 0:
        curves.append((lambda t: math.pi * models.collapse_eq7(t, pi_[0], al[0]) * t**2.5,
                       dict(color="k", lw=1.8, ls="-"),
                       "Eq. 8, fitted\n" + rf"($\phi_\infty$ = {pi_[0]:.3f}, $\alpha$ = {al[0]:.3g})"))
    else:
        missing.append(Line2D([], [], color="k", ls=":", label="Eq. 8 fit: constants missing"))
    curves.append((lambda t: math.pi * models.collapse_eq7(t, pub["phi_inf"], pub["alpha"]) * t**2.5,
                   dict(color="0.45", lw=1.6, ls="-."),
                   "Eq. 8, paper\n" + rf"($\phi_\infty$ = {pub['phi_inf']}, $\alpha$ = {pub['alpha']})"))
    C, k = constant_value(constants, "beverloo_C"), constant_value(constants, "beverloo_k")
    phib = (constant_value(constants, "phi_B_mean") or (math.nan,))[0]
    if C is not None and k is not None and np.isfinite(phib):
        curves.append((lambda t: 2**2.5 * C[0] * phib * np.clip(t - k[0], 0, None) ** 2.5,
                       dict(color="k", lw=1.6, ls="--"),
                       "Beverloo, Eq. 3\n" + rf"($C$ = {C[0]:.3g}, $k$ = {k[0]:.3g}," + "\n"
                       + rf"$\rho_B/\rho = \langle\phi_B\rangle$ = {phib:.3f})"))
    else:
        missing.append(Line2D([], [], color="k", ls=":", label="Beverloo: constants missing"))
    return curves


def _fig8_log_inset(ins, lo: float, hi: float) -> None:
    """Log-log axes of Fig. 8's inset over R/r_e from ``lo`` to ``hi``."""
    ins.set_xscale("log")
    ins.set_yscale("log")
    nice = [v for v in (1, 2, 3, 5, 10, 20, 30, 50, 100, 200, 300, 500) if 0.85 * lo <= v <= 1.15 * hi]
    if len(nice) >= 2:
        ins.set_xticks(nice, [f"{v:g}" for v in nice])
        ins.xaxis.set_minor_formatter(NullFormatter())
    ins.set_xlabel(r"$R/r_e$", fontsize=11, labelpad=1)
    ins.tick_params(labelsize=10, which="both")
    ins.set_title("log-log", fontsize=11, pad=3)
