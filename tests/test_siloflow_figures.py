"""siloflow.figures: every figure writes a PDF and a PNG and has the paper's panels, from small
synthetic inputs (tests/figure_data.py) through the real fit stage; missing constants, missing
profile fits and empty selections do not crash."""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from silodem.presets import CASES  # noqa: E402
from siloflow import figures  # noqa: E402
from siloflow.constants import fit_all  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
import figure_data  # noqa: E402


@pytest.fixture(scope="module")
def data():
    datasets = figure_data.datasets()
    constants, per_run, profile_fits = fit_all(datasets)
    return dict(datasets=datasets, constants=constants, per_run=per_run, profile_fits=profile_fits,
                snapshot=figure_data.fill_snapshot())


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
        return getattr(figures, name)(path, d["datasets"], d["profile_fits"])
    return getattr(figures, name)(path, d["per_run"], d["constants"])


def _check(fig, path, n_axes):
    path = Path(path)
    assert isinstance(fig, Figure)
    assert path.stat().st_size > 1000
    assert path.read_bytes()[:4] == b"%PDF"
    png = path.with_suffix(".png")
    assert png.stat().st_size > 1000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(fig.axes) == n_axes


# panels of each figure: fig2/fig3 one column per case (a over b), fig5 (a) coarse/fine and
# (b) case A/B, fig6 (a) + (b) case A/B, fig7 (a) per case + (b); fig8: main axes + log inset
N_AXES = {"fig1b": 1, "fig1c": 1, "fig2": 4, "fig3": 4, "fig4": 1, "fig5": 4, "fig6": 3, "fig7": 3, "fig8": 1}


@pytest.mark.parametrize("name", sorted(N_AXES))
def test_figure_written(name, data, tmp_path):
    """Each figure builds without any warning, writes PDF and PNG, has the paper's panels and
    labelled axes."""
    import warnings
    path = tmp_path / "sub" / f"{name}.pdf"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = _call(name, data, path)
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
    a, b = figures.chi_style(0.5), figures.chi_style(0.5000000001)
    assert a == b
    known = [0.0, 0.02, 0.06, 0.16, 0.25, 0.5, 0.75, 1.0]
    styles = [figures.chi_style(c) for c in known]
    assert len({s["color"] for s in styles}) == len(known)
    assert len({s["marker"] for s in styles}) == len(known)
    assert figures.chi_style(0.33)["marker"]                  # unknown chi_f still gets a style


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
    _check(figures.fig6(tmp_path / "f6.pdf", both, data["profile_fits"]), tmp_path / "f6.pdf", 3)
    only_b = data["per_run"][data["per_run"].case == "B"]
    _check(figures.fig7(tmp_path / "f7.pdf", only_b, data["constants"]), tmp_path / "f7.pdf", 3)
    _check(figures.fig8(tmp_path / "f8.pdf", data["per_run"].iloc[0:0], data["constants"]), tmp_path / "f8.pdf", 1)
    _check(figures.fig1b(tmp_path / "f1b.pdf", CASES, []), tmp_path / "f1b.pdf", 1)
    _check(figures.fig1c(tmp_path / "f1c.pdf", np.zeros((0, 3)), np.zeros(0), np.zeros(0), 0.15),
           tmp_path / "f1c.pdf", 1)
