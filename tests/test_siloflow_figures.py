"""siloflow.figures: every figure writes a PDF and a PNG and has the paper's panels, from small
synthetic inputs (tests/figure_data.py) through the real fit stage; missing constants, missing
profile fits and empty selections do not crash."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from conftest import panel, plotted_points, same_points  # noqa: E402
from silodem.presets import CASES  # noqa: E402
from siloflow import figures, models, plotting  # noqa: E402
from siloflow.constants import fit_all  # noqa: E402
from siloflow.models import G  # noqa: E402

import figure_data  # noqa: E402


@pytest.fixture(scope="module")
def data():
    datasets = figure_data.datasets()
    constants, per_run, _ = fit_all(datasets)
    return dict(datasets=datasets, constants=constants, per_run=per_run, snapshot=figure_data.fill_snapshot())


def _call(name, d, path):
    if name == "fig1b":
        return figures.fig1b(path, CASES, figure_data.CASES["A"]["R"])
    if name == "fig1c":
        return figures.fig1c(path, *d["snapshot"])
    if name in ("fig2",):
        return figures.fig2(path, d["datasets"])
    if name == "fig3":
        return figures.fig3(path, d["datasets"], d["constants"])
    if name in ("fig5", "fig6"):
        return getattr(figures, name)(path, d["datasets"], d["constants"])
    return getattr(figures, name)(path, d["per_run"], d["constants"])


def _check(fig, path, n_axes):
    """The figure has the paper's ``n_axes`` panels and was saved as a PDF and a PNG."""
    path = Path(path)
    assert isinstance(fig, Figure)
    assert path.read_bytes()[:4] == b"%PDF"
    assert path.with_suffix(".png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(fig.axes) == n_axes


# panels of each figure: fig2/fig3 one column per case (a over b), fig5 (a) coarse/fine and
# (b) case A/B, fig6 (a) + (b) case A/B, fig7 (a) per case + (b); fig8: main axes + log inset
N_AXES = {"fig1b": 1, "fig1c": 1, "fig2": 4, "fig3": 4, "fig4": 1, "fig5": 4, "fig6": 3, "fig7": 3, "fig8": 1}


@pytest.fixture(scope="module")
def drawn(data, tmp_path_factory):
    """drawn(name) -> (Figure, PDF path), each figure built once (without any warning) for
    the tests of the file and of the plotted data."""
    import warnings
    cache = {}

    def get(name):
        if name not in cache:
            path = tmp_path_factory.mktemp(name) / "sub" / f"{name}.pdf"
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                cache[name] = (_call(name, data, path), path)
        return cache[name]
    return get


@pytest.mark.parametrize("name", sorted(N_AXES))
def test_figure_written(name, drawn):
    """Each figure builds without any warning, writes PDF and PNG, has the paper's panels and
    labelled axes."""
    fig, path = drawn(name)
    _check(fig, path, N_AXES[name])
    for ax in fig.axes:
        if name not in ("fig1b", "fig1c"):
            assert ax.get_xlabel() and ax.get_ylabel(), (name, ax.get_title())
    if name == "fig8":
        assert len(fig.axes[0].child_axes) == 1          # the log-log inset
        assert fig.axes[0].child_axes[0].get_xscale() == "log"
    if name in ("fig2", "fig3", "fig4", "fig7", "fig8"):   # experimental data in the paper
        assert "simulation (silodem)" in fig.get_suptitle()


def test_chi_styles_consistent():
    a, b = plotting.chi_style(0.5), plotting.chi_style(0.5000000001)
    assert a == b
    known = [0.0, 0.02, 0.06, 0.16, 0.25, 0.5, 0.75, 1.0]
    styles = [plotting.chi_style(c) for c in known]
    assert len({s["color"] for s in styles}) == len(known)
    assert len({s["marker"] for s in styles}) == len(known)
    assert plotting.chi_style(0.33)["marker"]                  # unknown chi_f still gets a style


def test_missing_constants_and_fits(data, tmp_path):
    """No constants, a NaN or absent constant, no profile fits, no Omega columns: no crash."""
    per_run = data["per_run"].drop(columns=["Omega", "Omega_err", "a", "a_err", "gamma", "gamma_err"])
    _check(figures.fig3(tmp_path / "f3.pdf", data["datasets"], {}), tmp_path / "f3.pdf", 4)
    _check(figures.fig4(tmp_path / "f4.pdf", per_run, {}), tmp_path / "f4.pdf", 1)
    _check(figures.fig8(tmp_path / "f8.pdf", per_run, None), tmp_path / "f8.pdf", 1)
    partial = {k: v for k, v in data["constants"].items()
               if k not in ("alpha", "saturation_alpha_A_chi0.5", "saturation_phi_inf_B_chi1")}
    partial["phi_inf"] = dict(partial["phi_inf"], value=float("nan"))
    _check(figures.fig7(tmp_path / "f7.pdf", data["per_run"], partial), tmp_path / "f7.pdf", 3)
    _check(figures.fig5(tmp_path / "f5.pdf", data["datasets"], {}), tmp_path / "f5.pdf", 4)


def test_empty_selections(data, tmp_path):
    """One case only, an all-NaN case, one case of per_run, an empty per_run, no radii, no
    grains: the panels say 'no data', nothing fails."""
    _check(figures.fig2(tmp_path / "f2.pdf", {"A": data["datasets"]["A"]}), tmp_path / "f2.pdf", 2)
    nan_b = data["datasets"]["B"].copy(deep=True)
    for v in ("W", "v_S", "phi_B", "V", "phi", "fine_fraction"):
        nan_b[v][:] = np.nan
    both = {"A": data["datasets"]["A"], "B": nan_b}
    _check(figures.fig6(tmp_path / "f6.pdf", both, data["constants"]), tmp_path / "f6.pdf", 3)
    only_b = data["per_run"][data["per_run"].case == "B"]
    _check(figures.fig7(tmp_path / "f7.pdf", only_b, data["constants"]), tmp_path / "f7.pdf", 3)
    _check(figures.fig8(tmp_path / "f8.pdf", data["per_run"].iloc[0:0], data["constants"]), tmp_path / "f8.pdf", 1)
    _check(figures.fig1b(tmp_path / "f1b.pdf", CASES, []), tmp_path / "f1b.pdf", 1)
    _check(figures.fig1c(tmp_path / "f1c.pdf", np.zeros((0, 3)), np.zeros(0), np.zeros(0), 0.15),
           tmp_path / "f1c.pdf", 1)


# ------------------------------------------------------------------ the plotted data
def seed_mean(ds, name, **sel):
    """Mean over seeds of ds[name] weighted by 1 / error^2 over the runs with a finite value
    and error > 0 (the rule of every average), NaN where none."""
    v, e = ds[name].sel(**sel), ds[name + "_err"].sel(**sel)
    w = (1.0 / e**2).where(np.isfinite(v) & np.isfinite(e) & (e > 0))
    return (v * w).sum("seed") / w.sum("seed").where(w.sum("seed") > 0)


def test_fig1_draws_the_orifices_and_grains_to_scale(data, drawn):
    """Fig. 1(b): one outline of radius R [mm] per orifice and the two grains at r_f, r_c;
    Fig. 1(c): every grain the plane y = 0 cuts, with radius sqrt(r^2 - y^2), by species."""
    Rs = figure_data.CASES["A"]["R"]
    fig, _ = drawn("fig1b")
    radii = sorted(p.get_radius() for p in fig.axes[0].patches)
    np.testing.assert_allclose(radii, sorted([1e3 * CASES["A"]["r_fine"], 1e3 * CASES["A"]["r_coarse"],
                                              *(1e3 * np.array(Rs))]), rtol=1e-12)
    pos, rad, spc, _ = data["snapshot"]
    fig, _ = drawn("fig1c")
    cut = np.abs(pos[:, 1]) < rad
    drawn = fig.axes[0].collections
    assert len(drawn) == 2                                  # fine, coarse
    for coll, sid in zip(drawn, (0, 1)):
        m = cut & (spc == sid)
        assert len(coll.get_paths()) == m.sum()
        extent = np.array([np.ptp(p.vertices[:, 0]) / 2 for p in coll.get_paths()])
        np.testing.assert_allclose(np.sort(extent), np.sort(1e3 * np.sqrt(rad[m] ** 2 - pos[m, 1] ** 2)), rtol=1e-6)


def test_fig2_plots_the_seed_means_of_W_and_v_S(data, drawn):
    """Fig. 2: (a) W and (b) 1e3 v_S [mm/s] at R [mm], the seed means of the datasets."""
    fig, _ = drawn("fig2")
    for case, ds in data["datasets"].items():
        R = np.broadcast_to(1e3 * ds.R.values, (ds.sizes["chi_f"], ds.sizes["R"]))
        same_points(panel(fig, f"(a) case {case}"), R, seed_mean(ds, "W").transpose("chi_f", "R").values)
        same_points(panel(fig, f"(b) case {case}"), R, 1e3 * seed_mean(ds, "v_S").transpose("chi_f", "R").values)


def test_fig3_line_slope_is_rho_phi_B_pi_R_S_squared(data, drawn):
    """Fig. 3(a): W against 1e3 v_S (seed means); each chi_f's line through the origin has the
    slope rho phi_B pi R_S^2 of its phi_B_slope constant (per mm/s)."""
    fig, _ = drawn("fig3")
    for case, ds in data["datasets"].items():
        ax = panel(fig, f"(a) case {case}")
        same_points(ax, 1e3 * seed_mean(ds, "v_S").transpose("chi_f", "R").values,
                    seed_mean(ds, "W").transpose("chi_f", "R").values)
        p = figure_data.CASES[case]
        slopes = sorted(np.polyfit(*line.get_data(), 1)[0] for line in ax.lines if len(line.get_xdata()) == 20)
        want = sorted(p["rho"] * data["constants"][f"phi_B_slope_{case}_chi{chi:g}"]["value"] * math.pi
                      * p["silo_radius"] ** 2 / 1e3 for chi in ds.chi_f.values)
        np.testing.assert_allclose(slopes, want, rtol=1e-9)


def test_fig4_collapse_and_beverloo_line(data, drawn):
    """Fig. 4: (W / (rho phi_B sqrt(g) d_e^(5/2)))^(2/5) against D/d_e = R/r_e for every run,
    and the line C^(2/5) (x - k) of the fitted constants."""
    pr, c = data["per_run"], data["constants"]
    fig, _ = drawn("fig4")
    ax = fig.axes[0]
    same_points(ax, pr.R / pr.r_e, (pr.W / (pr.rho * pr.phi_B * math.sqrt(G) * (2 * pr.r_e) ** 2.5)) ** 0.4)
    (line,) = [ln for ln in ax.lines if ln.get_label().startswith("Beverloo")]
    x, y = line.get_data()
    up = x > c["beverloo_k"]["value"]
    np.testing.assert_allclose(y[up], c["beverloo_C"]["value"] ** 0.4 * (x[up] - c["beverloo_k"]["value"]), rtol=1e-12)


def test_fig5_scaled_velocity_profiles(data, drawn):
    """Fig. 5(b): V / sqrt(2 g R) against r / R at each chi_f's largest R, the seed means of
    the dataset's V (here sqrt(gamma) (1 - (r/R)^2)^(1/2), gamma = 1 +- 0.005)."""
    fig, _ = drawn("fig5")
    for case, ds in data["datasets"].items():
        xs, ys = [], []
        for chi in ds.chi_f.values:
            R = float(ds.R.where(np.isfinite(seed_mean(ds, "W", chi_f=chi)), drop=True).max())
            r = ds.r_center.sel(chi_f=chi, R=R).mean("seed").values
            v = seed_mean(ds, "V", chi_f=chi, R=R, species="all").values
            ok = r < R
            xs.append(r[ok] / R)
            ys.append(v[ok] / math.sqrt(2 * G * R))
        same_points(panel(fig, f"(b) case {case}"), np.concatenate(xs), np.concatenate(ys))
        np.testing.assert_allclose(plotted_points(panel(fig, f"(b) case {case}"))[:, 1],
                                   np.sqrt(1 - plotted_points(panel(fig, f"(b) case {case}"))[:, 0] ** 2), rtol=3e-3)


def test_fig6_fine_fraction_and_volume_fraction_profiles(data, drawn):
    """Fig. 6: (a) the fine fraction per annulus at r [mm] of case A; (b) phi against r / R,
    each chi_f at its largest R (seed means)."""
    fig, _ = drawn("fig6")

    def largest_R(ds, chi):
        return float(ds.R.where(np.isfinite(seed_mean(ds, "W", chi_f=chi)), drop=True).max())

    ds = data["datasets"]["A"]
    xs, ys = [], []
    for chi in ds.chi_f.values:
        R = largest_R(ds, chi)
        r = ds.r_center_f.sel(chi_f=chi, R=R).mean("seed").values
        f = seed_mean(ds, "fine_fraction", chi_f=chi, R=R).values
        xs.append(1e3 * r[r < R])
        ys.append(f[r < R])
    same_points(panel(fig, "(a) case A"), np.concatenate(xs), np.concatenate(ys))
    for case, ds in data["datasets"].items():
        xs, ys = [], []
        for chi in ds.chi_f.values:
            R = largest_R(ds, chi)
            r = ds.r_center.sel(chi_f=chi, R=R).mean("seed").values
            p = seed_mean(ds, "phi", chi_f=chi, R=R, species="all").values
            xs.append(r[r < R] / R)
            ys.append(p[r < R])
        ax = panel(fig, f"(b) case {case}")
        same_points(ax, np.concatenate(xs), np.concatenate(ys))
        # the dashed nu = 4 lines are the constants phi_c_nu4 (fitted in the fit stage, not here)
        dashed = {ln.get_label().split(":")[0]: ln for ln in ax.lines if ln.get_linestyle() == "--"}
        assert len(dashed) == 2, sorted(dashed)
        for chi in (0.0, 1.0):
            c = data["constants"][f"phi_c_nu4_{case}_chi{chi:g}"]
            assert (c["quantity"], c["case"], c["chi_f"], c["R"]) == ("phi_c_nu4", case, chi, largest_R(ds, chi))
            x, y = dashed[rf"$\chi_f$ = {chi:g}"].get_data()
            np.testing.assert_allclose(y, models.volume_fraction_profile(x, 1.0, c["value"], 4.0), rtol=1e-12)


def test_fig7_points_are_omega_phi_c_of_the_runs(data, drawn):
    """Fig. 7: (a) Omega phi_c of every run against R [mm], per case; (b) against R' = R / r_e,
    with the Eq. 7 curve of the fitted phi_inf, alpha."""
    pr, c = data["per_run"], data["constants"]
    fig, _ = drawn("fig7")
    for case in ("A", "B"):
        s = pr[pr.case == case]
        same_points(panel(fig, f"(a) case {case}"), 1e3 * s.R, s.omega_phi_c)
    ax = panel(fig, "(b) collapse")
    same_points(ax, pr.R_prime, pr.omega_phi_c)
    (line,) = [ln for ln in ax.lines if ln.get_label() == "Eq. 7, fitted"]
    x, y = line.get_data()
    np.testing.assert_allclose(y, models.collapse_eq7(x, c["phi_inf"]["value"], c["alpha"]["value"]), rtol=1e-12)


def test_fig8_points_are_the_scaled_flow_rates(data, drawn):
    """Fig. 8: W / (rho sqrt(g) r_e^(5/2)) against R / r_e for every run, with Eq. 8,
    pi Omega phi_c(x) x^(5/2), for the fitted and the paper's constants."""
    pr, c = data["per_run"], data["constants"]
    fig, _ = drawn("fig8")
    ax = fig.axes[0]
    same_points(ax, pr.R / pr.r_e, pr.W / (pr.rho * math.sqrt(G) * pr.r_e**2.5))
    lines = {ln.get_label().split("\n")[0]: ln for ln in ax.lines}
    for label, (phi_inf, alpha) in (("Eq. 8, fitted", (c["phi_inf"]["value"], c["alpha"]["value"])),
                                    ("Eq. 8, paper", (models.PUBLISHED["phi_inf"], models.PUBLISHED["alpha"]))):
        x, y = lines[label].get_data()
        np.testing.assert_allclose(y, math.pi * models.collapse_eq7(x, phi_inf, alpha) * x**2.5, rtol=1e-12)


def _lost_points(before, after):
    """The points of ``before`` ((n, 2), plotted_points) that ``after`` does not hold."""
    return [p for p in before if not np.any(np.all(np.isclose(after, p, rtol=1e-12, atol=0), axis=1))]


def test_sparse_annuli_are_not_drawn(data, drawn, tmp_path):
    """Fig. 5(a)'s coarse panel and Fig. 6(a) leave out an annulus with fewer crossings than
    estimators.MIN_ANNULUS_CROSSINGS in every seed (the dataset's n_crossings and
    n_crossings_f; chi_f = 0.5, the largest R) and draw every other point as before."""
    from siloflow.estimators import MIN_ANNULUS_CROSSINGS
    ds = data["datasets"]["A"].copy(deep=True)
    ds["n_crossings"].loc[dict(chi_f=0.5, R=6.5e-3, species="coarse", annulus=1)] = MIN_ANNULUS_CROSSINGS - 1
    ds["n_crossings_f"].loc[dict(chi_f=0.5, R=6.5e-3, annulus_f=2)] = MIN_ANNULUS_CROSSINGS - 1
    datasets = {**data["datasets"], "A": ds}
    fig5 = figures.fig5(tmp_path / "f5.pdf", datasets, data["constants"])
    fig6 = figures.fig6(tmp_path / "f6.pdf", datasets, data["constants"])
    for fig, name, title, r_mm in ((fig5, "fig5", "(a) coarse", 1.5), (fig6, "fig6", "(a) case A", 2.5)):
        before, after = plotted_points(panel(drawn(name)[0], title)), plotted_points(panel(fig, title))
        lost = _lost_points(before, after)
        assert len(after) == len(before) - 1 and len(lost) == 1, (name, len(before), len(after))
        assert lost[0][0] == pytest.approx(r_mm)


def test_fig6a_labels_clear_of_the_points(tmp_path):
    """Fig. 6(a) names the dashed bulk fractions in a legend entry, and neither it nor any
    text of the panel covers a point (within a marker's size), on the shipped case-A profiles
    of the ten points (reference/paper_points/points_A.nc), whose mixtures fill the panel's
    middle."""
    import xarray as xr
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    with xr.open_dataset(Path(__file__).resolve().parents[1] / "reference/paper_points/points_A.nc") as pa:
        ds = pa.load()
    fig = figures.fig6(tmp_path / "f6.pdf", {"A": ds}, {})
    FigureCanvasAgg(fig).draw()
    ax = panel(fig, "(a) case A")
    legend = ax.get_legend()
    assert legend is not None and [t.get_text() for t in legend.get_texts()][0].startswith("bulk fine number fraction")
    assert legend.get_lines()[0].get_linestyle() == "--"
    points = ax.transData.transform(plotted_points(ax))
    assert len(points) > 30
    for artist in [legend, *ax.texts]:
        box = artist.get_window_extent().padded(6.0 * fig.dpi / 72)
        covered = [p for p in points if box.contains(*p)]
        assert not covered, (artist, len(covered))
