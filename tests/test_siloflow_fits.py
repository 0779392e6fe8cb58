"""siloflow.models (Eqs. 3-8 of the paper, checked analytically) and siloflow.fits (parameter
recovery from noisy synthetic data, error sizes from pull distributions, input validation)."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from siloflow import fits, models
from siloflow.models import G, PUBLISHED

RHO = 2400.0


# ------------------------------------------------------------------------------- models
@pytest.mark.parametrize("gamma,nu", [(1.0, 4.0), (0.6, 2.0), (1.3, 7.5), (0.25, 1.0)])
def test_omega_matches_disc_integral_of_profiles(gamma, nu):
    """Integrating rho phi(r) V(r) 2 pi r dr over the orifice (quad) with a = 1/2 gives Eq. 6
    with the paper's Omega = sqrt(2 gamma)/((2+nu)/(2 nu) + 1); for another a, the integral
    needs Omega = sqrt(2 gamma)/(a + 1/nu + 1) (omega_general) and the paper's one is off."""
    R, phi_c = 0.015, 0.55

    def integral(a):
        f = lambda r: RHO * models.volume_fraction_profile(r, R, phi_c, nu) * \
            models.velocity_profile(r, R, gamma, a) * 2 * math.pi * r  # noqa: E731
        return quad(f, 0.0, R, epsabs=0, epsrel=1e-12, limit=200)[0]

    w6 = models.flow_rate_eq6(R, phi_c, gamma, nu, RHO)
    assert integral(0.5) == pytest.approx(w6, rel=1e-9)
    assert models.omega(gamma, nu) == pytest.approx(models.omega_general(gamma, nu, 0.5), rel=1e-14)
    w_a = RHO * math.pi * math.sqrt(G) * models.omega_general(gamma, nu, 0.7) * phi_c * R**2.5
    assert integral(0.7) == pytest.approx(w_a, rel=1e-9)
    assert abs(integral(0.7) / w6 - 1) > 0.05


def test_eq8_is_eq6_with_eq7_and_omega_phi_c_inverts_eq6():
    """Eq. 8 equals rho pi sqrt(g) Omega phi_c(R') R^(5/2) with Eq. 7; omega_phi_c (exponent
    5/2, not the text's 2/5) inverts Eq. 6; Eq. 4 and Beverloo's W^(2/5) linear in D."""
    r_e = models.effective_radius(0.5, 1.0e-3, 1.5e-3)
    assert r_e == pytest.approx(1.25e-3)
    R = np.linspace(2e-3, 2e-2, 7)
    w8 = models.flow_rate_eq8(R / r_e, RHO, r_e)
    w6 = RHO * math.pi * math.sqrt(G) * models.collapse_eq7(R / r_e) * R**2.5
    np.testing.assert_allclose(w8, w6, rtol=1e-13)
    np.testing.assert_allclose(models.omega_phi_c(w8, RHO, R), models.collapse_eq7(R / r_e), rtol=1e-13)
    w6b = models.flow_rate_eq6(R, 0.6, 1.1, 4.0, RHO)
    np.testing.assert_allclose(models.omega_phi_c(w6b, RHO, R), models.omega(1.1, 4.0) * 0.6, rtol=1e-13)
    D = 2 * R
    y = models.beverloo(D, 0.58, 1.5, 1500.0, 2 * r_e) ** 0.4
    assert np.allclose(np.diff(y, 2), 0, atol=1e-12)
    assert PUBLISHED == {"phi_inf": 0.638, "alpha": 8.524, "nu": 4, "velocity_exponent": 0.5, "gamma": 1.0,
                         "W_ratio_fine_over_coarse": 1.2}
    with pytest.raises(ValueError, match="chi_f"):
        models.effective_radius(1.2, 1e-3, 1.5e-3)


# --------------------------------------------------------------------------------- fits
def within(res, truth, n=3.0):
    """Every fitted parameter within n standard errors of its true value."""
    for name, value in truth.items():
        assert abs(res.value(name) - value) < n * res.error(name), (name, res.value(name), res.error(name), value)


def test_fit_collapse_recovers_and_pulls_have_unit_width():
    """Eq. 7 fit on noisy synthetic Omega phi_c(R'): parameters within 3 errors, chi2/dof ~ 1,
    and over 50 realisations the pulls of phi_inf and alpha have std in 0.7..1.4."""
    rng = np.random.default_rng(11)
    x = np.linspace(2.0, 30.0, 12)
    truth = {"phi_inf": PUBLISHED["phi_inf"], "alpha": PUBLISHED["alpha"]}
    y0 = models.collapse_eq7(x)
    sigma = 0.01 * np.ones_like(x)
    pulls = []
    for i in range(50):
        res = fits.fit_collapse(x, y0 + sigma * rng.standard_normal(x.size), sigma)
        pulls.append([(res.value(k) - v) / res.error(k) for k, v in truth.items()])
        if i == 0:
            within(res, truth)
            assert 0.2 < res.chi2_dof < 2.5
            assert res.n_points == 12 and res.names == ("phi_inf", "alpha")
            np.testing.assert_allclose(res.curve(x), models.collapse_eq7(x, *res.values))
    pulls = np.array(pulls)
    assert np.all((pulls.std(axis=0) > 0.7) & (pulls.std(axis=0) < 1.4)), pulls.std(axis=0)


def test_fit_saturation_per_chi_f_in_metres():
    """Per-chi_f saturation in R [m]: alpha comes out in metres (alpha' r_e)."""
    rng = np.random.default_rng(2)
    r_e = 1.2e-3
    R = np.linspace(3e-3, 2.5e-2, 9)
    y = models.saturation(R, 0.62, 9.0 * r_e)
    sigma = 0.008 * np.ones_like(R)
    res = fits.fit_saturation(R, y + sigma * rng.standard_normal(R.size), sigma)
    within(res, {"phi_inf": 0.62, "alpha": 9.0 * r_e})
    assert res.covariance.shape == (2, 2)


def test_fit_beverloo_recovers_C_k_with_mixed_d():
    """Beverloo with per-point effective diameters (several mixtures) and 2 % noise on W."""
    rng = np.random.default_rng(5)
    d = np.repeat([2.0e-3, 2.5e-3, 3.0e-3], 6)
    D = np.tile(np.linspace(1.5e-2, 4.0e-2, 6), 3)
    rho_B = 0.6 * RHO
    W0 = models.beverloo(D, 0.58, 1.6, rho_B, d)
    sigma = 0.02 * W0
    res = fits.fit_beverloo(D, W0 + sigma * rng.standard_normal(D.size), rho_B, d, sigma=sigma)
    within(res, {"C": 0.58, "k": 1.6})
    assert res.error("C") < 0.05 and res.error("k") < 0.5
    np.testing.assert_allclose(res.curve(D), models.beverloo(D, *res.values, rho_B, d))
    one = fits.fit_beverloo(D[:6], W0[:6], rho_B, 2.0e-3)  # exact data, scalar d, no sigma
    assert one.value("C") == pytest.approx(0.58, rel=1e-6) and one.value("k") == pytest.approx(1.6, rel=1e-5)


def test_profile_fits_and_omega_with_propagated_error():
    """Velocity and volume-fraction profile fits recover (gamma, a) and (phi_c, nu); the
    propagated Omega error matches the spread of Omega over realisations within 40 %."""
    rng = np.random.default_rng(9)
    R = 1.5e-2
    r = (np.arange(15) + 0.5) * 1e-3
    V0 = models.velocity_profile(r, R, 1.0, 0.5)
    phi0 = models.volume_fraction_profile(r, R, 0.58, 4.0)
    sV, sphi = 0.01 * V0 + 1e-3, 0.01 * np.ones_like(r)
    oms, errs = [], []
    for i in range(40):
        fv = fits.fit_velocity_profile(r, V0 + sV * rng.standard_normal(r.size), sV, R)
        fp = fits.fit_volume_fraction_profile(r, phi0 + sphi * rng.standard_normal(r.size), sphi, R)
        om, err = fits.omega_from_fit(fv, fp)
        oms.append(om)
        errs.append(err)
        if i == 0:
            within(fv, {"gamma": 1.0, "a": 0.5})
            within(fp, {"phi_c": 0.58, "nu": 4.0})
            assert abs(om - models.omega(1.0, 4.0)) < 3 * err
    assert 0.6 < np.std(oms, ddof=1) / np.mean(errs) < 1.4
    fixed = fits.fit_velocity_profile(r, V0, sV, R, a=0.5)
    assert fixed.names == ("gamma",) and fixed.value("gamma") == pytest.approx(1.0, rel=1e-8)
    fixed = fits.fit_volume_fraction_profile(r, phi0, sphi, R, nu=4.0)
    assert fixed.names == ("phi_c",) and fixed.value("phi_c") == pytest.approx(0.58, rel=1e-8)
    om, err = fits.omega_from_fit(1.0, 4.0, gamma_err=0.02)
    assert err == pytest.approx(om / 2 * 0.02)


def test_fit_bulk_volume_fraction_slope_through_origin():
    """phi_B from W = rho phi_B pi R_S^2 v_S: recovered within 3 errors; pulls over 50
    realisations have std in 0.7..1.4; the FitResult is frozen."""
    rng = np.random.default_rng(4)
    R_S, phi_B = 0.045, 0.61
    v = np.linspace(2e-3, 1e-2, 8)
    W0 = RHO * phi_B * math.pi * R_S**2 * v
    sigma = 0.02 * W0
    pulls = []
    for _ in range(50):
        res = fits.fit_bulk_volume_fraction(v, W0 + sigma * rng.standard_normal(v.size), sigma, RHO, R_S)
        pulls.append((res.value("phi_B") - phi_B) / res.error("phi_B"))
    assert abs(pulls[0]) < 3
    assert 0.7 < np.std(pulls) < 1.4
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.n_points = 3
    assert set(res.as_dict()) == {"phi_B", "phi_B_err", "n_points", "chi2_dof"}


def test_fits_reject_bad_input():
    """Clear ValueErrors for too few points, mismatched lengths, non-positive values, NaN,
    radii outside [0, R) and missing constants."""
    x = np.linspace(2.0, 30.0, 6)
    y = models.collapse_eq7(x)
    with pytest.raises(ValueError, match="too few points"):
        fits.fit_collapse(x[:2], y[:2])
    with pytest.raises(ValueError, match="mismatched lengths"):
        fits.fit_collapse(x, y[:-1])
    with pytest.raises(ValueError, match="sigma must be positive"):
        fits.fit_collapse(x, y, np.zeros_like(x))
    with pytest.raises(ValueError, match="R_prime must be positive"):
        fits.fit_collapse(-x, y)
    with pytest.raises(ValueError, match="non-finite"):
        fits.fit_collapse(x, np.where(x > 10, np.nan, y))
    with pytest.raises(ValueError, match="d must be positive"):
        fits.fit_beverloo(x * 1e-3, y, 1500.0, -1e-3)
    with pytest.raises(ValueError, match="one value per point"):
        fits.fit_beverloo(x * 1e-3, y, 1500.0, np.ones(3) * 1e-3)
    with pytest.raises(ValueError, match=r"\[0, R\)"):
        fits.fit_velocity_profile([0.0, 1e-3, 2e-3], [1.0, 0.9, 0.5], None, R=1.5e-3)
    with pytest.raises(ValueError, match="R .* required"):
        fits.fit_volume_fraction_profile([0.0, 1e-3, 2e-3], [0.6, 0.5, 0.4])
    with pytest.raises(ValueError, match="rho"):
        fits.fit_bulk_volume_fraction([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="gamma and nu must be positive"):
        fits.omega_from_fit(-1.0, 4.0)


def test_phi_profile_fit_ignores_the_band_coarse_grains_cannot_cross():
    """Within r_c of the rim the centre-based phi(r) of a mixture holds fines only and drops
    by geometry; the profile fits use the annuli inside r = R - r_c and still recover
    nu = 4 and each run's phi_c, however precisely that drop is measured."""
    import figure_data
    from siloflow.constants import fit_all
    ds = figure_data.case_dataset("B")
    r_f, r_c = 5e-3, 12.5e-3
    band = (ds.r_center + 0.5 * r_f > ds.R - r_c + 1e-12) & (ds.chi_f < 1)
    ds["phi"] = ds.phi.where(~band, 1e-3)
    ds["phi_err"] = ds.phi_err.where(~band, 1e-4)
    _, per_run, _ = fit_all({"B": ds})
    mixed = per_run[(per_run.chi_f < 1) & np.isfinite(per_run.nu)]
    assert len(mixed) >= 4
    # noise-free profiles: the fit is exact up to the optimiser's tolerance (1e-8 relative)
    np.testing.assert_allclose(mixed.nu, 4.0, rtol=1e-6)
    np.testing.assert_allclose(mixed.phi_c, mixed.apply(_truth_phi_c, axis=1), rtol=1e-6)


def _truth_phi_c(row):
    """phi_c of a run of tests/figure_data.py: Eq. 7 at R' times the run's wobble, over Omega."""
    import figure_data
    wobble = 1 + 0.01 * (row.seed - 1.5) + 0.005 * math.sin(7 * row.R / row.r_e)
    return models.collapse_eq7(row.R / row.r_e) * wobble / figure_data.OMEGA


def test_fit_all_recovers_the_constants_of_a_synthetic_campaign():
    """fit_all on the two synthetic cases of tests/figure_data.py (W from Eq. 8 with the
    paper's phi_inf, alpha and a <= 1.5 % wobble, 1 % errors; profiles with a = 1/2,
    gamma = 1 +- 0.005, nu = 4, exact Omega phi_c) recovers phi_inf, alpha, a, gamma, nu and
    Omega within 3 of their errors, with R' = R / r_e, r_e = chi_f r_f + (1 - chi_f) r_c,
    Omega phi_c = W / (rho pi sqrt(g) R^(5/2)) and the bulk check on R_S; with W replaced by
    Beverloo's law in D = 2 R and d = 2 r_e (C = 0.58, k = 1.5, rho_B = rho phi_B, no noise)
    it returns C and k exactly."""
    import figure_data
    from siloflow.constants import fit_all
    datasets = figure_data.datasets()
    constants, per_run, _ = fit_all(datasets)
    truth = {"phi_inf": PUBLISHED["phi_inf"], "alpha": PUBLISHED["alpha"], "velocity_exponent": 0.5,
             "gamma": 1.0, "nu": 4.0, "Omega": figure_data.OMEGA}
    for name, value in truth.items():
        c = constants[name]
        assert 0 < c["error"] < 0.05 * value, (name, c)      # an error that can fail the next line
        assert abs(c["value"] - value) < 3 * c["error"], (name, c, value)
    assert len(per_run) == 2 * 3 * 3 * 2 - 2                 # every run but the two NaN ones
    for case, p in figure_data.CASES.items():
        s = per_run[per_run.case == case]
        np.testing.assert_allclose(s.r_e, s.chi_f * p["r_f"] + (1 - s.chi_f) * p["r_c"], rtol=1e-12)
        np.testing.assert_allclose(s.R_prime, s.R / s.r_e, rtol=1e-12)
    np.testing.assert_allclose(per_run.omega_phi_c, per_run.W / (per_run.rho * math.pi * math.sqrt(G) * per_run.R**2.5),
                               rtol=1e-12)
    # the synthetic profiles carry the run's exact phi_c: omega_phi_c = Omega phi_c (Eq. 6)
    np.testing.assert_allclose(per_run.omega_phi_c, figure_data.OMEGA * per_run.apply(_truth_phi_c, axis=1),
                               rtol=1e-12)
    np.testing.assert_allclose(per_run.bulk_check, 0.0, atol=1e-12)   # v_S = W / (rho phi_B pi R_S^2)
    bev = {}
    for case, ds in datasets.items():
        ds = ds.copy(deep=True)
        D = (2 * ds.R).broadcast_like(ds.W).transpose(*ds.W.dims)
        ds["W"] = ds.W.dims, models.beverloo(D.values, 0.58, 1.5, (ds.rho * ds.phi_B).values, 2 * ds.r_e.values)
        ds["W_err"] = 0.01 * ds.W
        bev[case] = ds
    constants, _, _ = fit_all(bev)
    assert constants["beverloo_C"]["value"] == pytest.approx(0.58, rel=1e-6)
    assert constants["beverloo_k"]["value"] == pytest.approx(1.5, rel=1e-6)


def test_constants_are_structured_rows_figures_select_from():
    """Every constant carries quantity, case, chi_f, R, value, error, n_runs and the paper's
    value; its name is constant_name(quantity, case, chi_f); select finds it by those fields
    (chi_f within 1e-9) and returns None for a missing one; Fig. 6b's phi_c at nu = 4 is a
    constant at the largest R, equal to the nu = 4 fit of the seed-mean profile (noise-free
    synthetic profiles with nu = 4: the fit returns their phi_c)."""
    import figure_data
    from siloflow.constants import constant_name, select
    constants, _, _ = fit_all_synthetic()
    fields = {"quantity", "case", "chi_f", "R", "value", "error", "n_runs", "published", "units", "description"}
    for name, c in constants.items():
        assert set(c) == fields, name
        assert name == constant_name(c["quantity"], c["case"], c["chi_f"])
    assert constants["phi_inf"]["published"] == PUBLISHED["phi_inf"] and constants["phi_inf"]["case"] is None
    c = select(constants, "phi_B_slope", "B", 0.16 + 1e-12)
    assert c is constants["phi_B_slope_B_chi0.16"] and (c["case"], c["chi_f"]) == ("B", 0.16)
    assert select(constants, "phi_B_slope", "B", 0.5) is None and select(constants, "phi_inf", "A") is None
    for case, p in figure_data.CASES.items():
        for chi in (0.0, 1.0):
            c = select(constants, "phi_c_nu4", case, chi)
            assert c["R"] == max(p["R"]) and c["n_runs"] == 2
            truth = np.mean([_truth_phi_c(pd_row(case, chi, c["R"], seed, p)) for seed in (1, 2)])
            assert c["value"] == pytest.approx(truth, rel=2e-2) and 0 < c["error"] < 0.05 * c["value"]


def fit_all_synthetic():
    import figure_data
    from siloflow.constants import fit_all
    return fit_all(figure_data.datasets())


def pd_row(case, chi, R, seed, p):
    import types
    r_e = chi * p["r_f"] + (1 - chi) * p["r_c"]
    return types.SimpleNamespace(seed=seed, R=R, r_e=r_e)


def test_one_seed_averaging_rule():
    """estimators.seed_mean: 1/error^2 weights over the finite values with errors > 0, error
    the larger of the formal one and std/sqrt(n); plain mean and scatter without errors;
    weighted_mean is its 1-D form."""
    from siloflow.estimators import seed_mean, weighted_mean
    v = np.array([[1.0, 2.0, np.nan, 5.0], [1.0, 1.1, 0.9, 1.0]])
    e = np.array([[0.1, 0.2, 0.1, -1.0], [1.0, 1.0, 1.0, 1.0]])
    m, err, n = seed_mean(v, e)
    w = np.array([100.0, 25.0])
    assert m[0] == pytest.approx((100 * 1 + 25 * 2) / 125) and n.tolist() == [2, 4]
    dev = np.array([1.0, 2.0]) - m[0]
    assert err[0] == pytest.approx(max(1 / math.sqrt(w.sum()), math.sqrt(np.sum(dev**2) / 1 / 2)))
    assert m[1] == pytest.approx(1.0) and err[1] == pytest.approx(0.5)       # formal 1/sqrt(4) > scatter
    m, err, n = seed_mean(v)
    assert m[0] == pytest.approx(8 / 3) and err[0] == pytest.approx(np.std([1, 2, 5], ddof=1) / math.sqrt(3))
    assert weighted_mean(v[0], e[0]) == (pytest.approx((100 + 50) / 125), pytest.approx(seed_mean(v, e)[1][0]), 2)
    assert math.isnan(weighted_mean([np.nan], [1.0])[0]) and weighted_mean([np.nan], [1.0])[2] == 0


def test_sparse_annulus_is_neither_fitted_nor_averaged():
    """An annulus of the coarse grains with fewer crossings than
    estimators.MIN_ANNULUS_CROSSINGS, its V 10 % high with a 0.1 % error (a sparse annulus's
    collapsed block error): by the dataset's n_crossings alone, each run's velocity fit is the
    one without that annulus, and the seed-mean profile (the figures' points, Fig. 6b's fits)
    leaves it out and keeps the other annuli as they were; with the minimum count itself it
    is fitted, and pulls gamma by more than 3 errors."""
    import figure_data
    from siloflow.constants import profile_fit, seed_mean_profile
    from siloflow.datasets import inside_coarse_free_edge
    from siloflow.estimators import MIN_ANNULUS_CROSSINGS
    ds = figure_data.case_dataset("A")
    chi, R, at = 0.5, 6.5e-3, dict(chi_f=0.5, R=6.5e-3, species="coarse", annulus=1)

    def changed(count, v_factor=1.1):
        d = ds.copy(deep=True)
        d["V"].loc[at] = v_factor * d["V"].loc[at]
        d["V_err"].loc[at] = 1e-3 * d["V"].loc[at]
        d["n_crossings"].loc[at] = count
        return d

    def gamma(d, seed):
        run = d.sel(chi_f=chi, R=R, seed=seed)
        vfit, _ = profile_fit(run, inside_coarse_free_edge(d, run.r_center.values, chi, R), "coarse")
        return vfit.value("gamma"), vfit.error("gamma")

    sparse, counted, without = changed(MIN_ANNULUS_CROSSINGS - 1), changed(MIN_ANNULUS_CROSSINGS), changed(0, 1.0)
    for seed in (1, 2):
        assert gamma(sparse, seed) == gamma(without, seed)
        g, e = gamma(counted, seed)
        assert abs(g - gamma(without, seed)[0]) > 3 * e
    r_all, v_all, e_all = seed_mean_profile(ds, "V", chi, R, "coarse")
    r, v, e = seed_mean_profile(sparse, "V", chi, R, "coarse")
    keep = ~np.isclose(r_all, 1.5e-3)
    assert keep.sum() == r_all.size - 1
    np.testing.assert_array_equal(r, r_all[keep])
    np.testing.assert_array_equal(v, v_all[keep])
    np.testing.assert_array_equal(e, e_all[keep])
    r, v, _ = seed_mean_profile(counted, "V", chi, R, "coarse")
    assert r.size == r_all.size and v[~keep][0] > 1.09 * v_all[~keep][0]
