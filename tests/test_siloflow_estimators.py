"""siloflow.estimators on synthetic crossing logs with known outlet profiles (tests/synthetic.py):
selection, annuli, recovery of phi(r), V(r), J(r) within their block errors, the error of a
sparse annulus, species filter, fine fraction, bulk probes and input validation."""
import math

import numpy as np
import pytest

from silodem.summary import flow_rate
from siloflow.estimators import (annulus_edges, bulk_probe, fine_fraction_profile,
                                 radial_profiles, steady_selection)
from synthetic import expected_profiles, synthetic_log

R = 7.5e-3
DR = 1.0e-3
RHO = 2400.0
PROFILE = dict(R=R, phi_c=0.6, nu=4.0, V_c=0.3, a=0.5, rho=RHO)
T0, T = 1.0, 4.0
WINDOW = (T0, T0 + T)


def make_log(seed=0, eps=0.3, **kw):
    """Synthetic log of about 20,000 steady downward crossings plus out-of-window/upward ones."""
    rng = np.random.default_rng(seed)
    return synthetic_log(rng, T=T, t0=T0, eps=eps, **PROFILE, **kw)


def profiles(log, mask=None, blocks=20, **kw):
    """radial_profiles of the (masked) log over WINDOW."""
    m = np.ones(log["x"].size, bool) if mask is None else mask
    return radial_profiles(log["x"][m], log["y"][m], log["vz"][m], log["mass"][m], log["radius"][m],
                           RHO, R, WINDOW, DR, log["species"][m], t=log["crossing_time"][m],
                           blocks=blocks, **kw)


def test_steady_selection_keeps_downward_crossings_in_window():
    """The mask keeps exactly the downward crossings with t_start <= t < t_end."""
    log = make_log(extra_before=300, extra_upward=200)
    m = steady_selection(log["crossing_time"], log["direction"], *WINDOW)
    t, d = log["crossing_time"], log["direction"]
    assert m.sum() == np.sum((d == -1) & (t >= T0) & (t < T0 + T))
    assert np.all(d[m] == -1) and np.all(log["vz"][m] < 0)
    assert m.sum() == log["x"].size - 500
    assert steady_selection([0.0, 1.0, 2.0], [-1, -1, -1], 1.0, 2.0).tolist() == [False, True, False]
    with pytest.raises(ValueError, match="not finite"):
        steady_selection(t, d, math.nan, 2.0)
    with pytest.raises(ValueError, match="mismatched"):
        steady_selection(t, d[:-1], *WINDOW)


def test_annuli_partial_outer_annulus_flagged_with_real_area():
    """R = 7.5 dr' gives 7 full annuli and a flagged partial one; the areas tile the disc."""
    edges, partial = annulus_edges(R, DR)
    assert edges.size == 9 and edges[-1] == R
    assert partial.tolist() == [False] * 7 + [True]
    edges, partial = annulus_edges(6e-3, 1e-3)  # exact multiple (up to rounding): no partial
    assert edges.size == 7 and not partial.any()
    prof = profiles(make_log())
    assert prof["partial"][-1] and not prof["partial"][:-1].any()
    assert prof["area"][-1] == pytest.approx(math.pi * (R**2 - (7e-3) ** 2), rel=1e-12)
    assert prof["area"].sum() == pytest.approx(math.pi * R**2, rel=1e-12)


def test_annuli_hold_every_steady_crossing():
    """Every steady crossing lands in one annulus, the partial outer one included: the counts
    add up to the selection and sum(J A) to its mass over T (W, to rounding).  (rho phi V A = J A
    holds by the definition V = J / (rho phi); the independent check of W against the bulk
    slab flux is made on a real run, tests/test_silo_runs.py.)"""
    log = make_log(extra_before=300, extra_upward=200)
    m = steady_selection(log["crossing_time"], log["direction"], *WINDOW)
    prof = profiles(log, m)
    w, _, _ = flow_rate(log["crossing_time"][m], log["mass"][m], *WINDOW, blocks=20)
    assert np.sum(prof["J"] * prof["area"]) == pytest.approx(w, rel=1e-12, abs=0)
    assert prof["n"].sum() == m.sum()


def test_velocity_is_mass_weighted_harmonic_mean():
    """V = J/(rho phi) equals sum(m)/sum(m/|vz|) per annulus (one density), unlike the
    labelled arithmetic mean, which is the plain mean of |vz|."""
    log = make_log()
    prof = profiles(log)
    r = np.hypot(log["x"], log["y"])
    k = np.searchsorted(prof["r_inner"], r, side="right") - 1
    for i in range(prof["n"].size):
        m, v = log["mass"][k == i], np.abs(log["vz"][k == i])
        assert prof["V"][i] == pytest.approx(m.sum() / np.sum(m / v), rel=1e-12)
        assert prof["v_mean_arithmetic"][i] == pytest.approx(v.mean(), rel=1e-12)


def test_recovers_known_profiles_within_three_errors():
    """phi, J and V per annulus agree with the exact annulus averages of the input profiles
    within 3 block standard errors (20 blocks), the flux-weighted arithmetic mean agrees with
    its own expectation and is biased high against V, and errors are of a few per cent."""
    eps = 0.3
    prof = profiles(make_log(seed=0, eps=eps))
    ex = expected_profiles(prof["r_inner"], prof["r_outer"], **PROFILE, eps=eps)
    for key in ("phi", "J", "V"):
        pull = (prof[key] - ex[key]) / prof[key + "_err"]
        assert np.all(np.abs(pull) < 3), (key, pull)
        assert np.all(prof[key + "_err"] / prof[key] < 0.1)
    pull = (prof["v_mean_arithmetic"] - ex["v_arith"]) / prof["v_mean_arithmetic_err"]
    assert np.all(np.abs(pull) < 3), pull
    assert np.all(prof["v_mean_arithmetic"] > prof["V"])


def test_block_errors_have_right_size_over_realisations():
    """Over 15 synthetic realisations the pulls of phi and V (all annuli) have a std close to
    the t-distribution value sqrt(19/17) = 1.06 for 20 blocks (accepted 0.8..1.35)."""
    pulls = {"phi": [], "V": []}
    for seed in range(100, 115):
        prof = profiles(make_log(seed=seed))
        ex = expected_profiles(prof["r_inner"], prof["r_outer"], **PROFILE)
        for key in pulls:
            pulls[key].append((prof[key] - ex[key]) / prof[key + "_err"])
    for key, p in pulls.items():
        p = np.concatenate(p)
        assert 0.8 < p.std() < 1.35, (key, p.std())
        assert abs(p.mean()) < 0.3, (key, p.mean())


def _block_errors(t, m, vz, vol, window, blocks):
    """The block errors of one annulus's J A, phi A and V (radial_profiles' block rule,
    computed here from flow_rate), and of the plain mean speed."""
    _, m_err, mb = flow_rate(t, m, *window, blocks)
    _, w_err, wb = flow_rate(t, vol / np.abs(vz), *window, blocks)
    _, _, sb = flow_rate(t, np.abs(vz), *window, blocks)
    _, _, cb = flow_rate(t, np.ones(t.size), *window, blocks)

    def ratio(num, den, scale=1.0):
        ok = den > 0
        return (scale * num[ok] / den[ok]).std(ddof=1) / math.sqrt(ok.sum())
    return m_err, w_err, ratio(mb, wb, 1.0 / RHO), ratio(sb, cb)


def test_sparse_annulus_error_holds_for_its_count():
    """An annulus of 4 crossings in 2 of 10 blocks, whose two block means of |vz| are equal:
    its block error of V is 0, its error is V CV(1/|vz|) / sqrt(4) (the crossing error; the
    plain mean speed's: std(|vz|) / sqrt(4)).  The dense annuli, whose speed changes from
    block to block (block error 6 times the crossing error), keep their block errors and
    every value is V = sum(m) / sum(m/|vz|)."""
    rng = np.random.default_rng(11)
    r_g, window, blocks = 1.0e-3, (0.0, 10.0), 10
    vol = 4.0 / 3.0 * math.pi * r_g**3
    t_sparse = np.array([0.2, 0.7, 5.2, 5.7])                    # blocks 0 and 5, two each
    v_sparse = np.array([0.50, 0.60, 0.60, 0.50])                # the same pair in each block
    r_sparse = np.full(4, 0.5e-3)                                # annulus 0 of [0, 1, 2, 3] mm
    n_dense = 400
    t_dense = rng.uniform(*window, 2 * n_dense)
    r_dense = np.repeat([1.5e-3, 2.5e-3], n_dense)
    step = np.where(np.floor(t_dense).astype(int) % 2 == 0, 1.05, 0.95)   # +-5 % block to block
    v_dense = 0.4 * step * (1.0 + 0.01 * rng.standard_normal(t_dense.size))
    t = np.concatenate([t_sparse, t_dense])
    r = np.concatenate([r_sparse, r_dense])
    vz = -np.concatenate([v_sparse, v_dense])
    mass = np.full(t.size, RHO * vol)
    prof = radial_profiles(r, np.zeros(t.size), vz, mass, np.full(t.size, r_g), RHO, 3.0e-3, window, 1.0e-3,
                           t=t, blocks=blocks)
    assert prof["n"].tolist() == [4, n_dense, n_dense]
    k = np.searchsorted([0.0, 1e-3, 2e-3, 3e-3], r, side="right") - 1
    for i in range(3):
        ti, vi = t[k == i], np.abs(vz[k == i])
        assert prof["V"][i] == pytest.approx(vi.size / np.sum(1.0 / vi), rel=1e-12)
        m_err, w_err, v_err, s_err = _block_errors(ti, mass[k == i], vz[k == i], vol, window, blocks)
        assert prof["J_err"][i] == pytest.approx(m_err / prof["area"][i], rel=1e-12)
        assert prof["phi_err"][i] == pytest.approx(w_err / prof["area"][i], rel=1e-12)
        u = 1.0 / vi
        crossing = prof["V"][i] * u.std(ddof=1) / u.mean() / math.sqrt(u.size)
        if i == 0:
            assert v_err < 1e-12 * prof["V"][0] and s_err < 1e-12     # the collapsed block errors
            assert prof["V_err"][0] == pytest.approx(crossing, rel=1e-12)
            assert prof["V_err"][0] > 0.04 * prof["V"][0]
            assert prof["v_mean_arithmetic_err"][0] == pytest.approx(vi.std(ddof=1) / 2.0, rel=1e-12)
        else:
            assert v_err > 5 * crossing
            assert prof["V_err"][i] == pytest.approx(v_err, rel=1e-12)
            assert prof["v_mean_arithmetic_err"][i] == pytest.approx(s_err, rel=1e-12)


def test_species_filter_partial_profiles_add_up():
    """Per-species phi and J add up to the mixture's; each species' phi recovers its share of
    the input profile; the fine fraction is flat and equals the input number fraction."""
    share_f = 0.4
    species = ((0, 1.0e-3, share_f), (1, 1.5e-3, 1.0 - share_f))
    log = make_log(seed=3, species=species)
    both = profiles(log)
    fine = profiles(log, only_species=0)
    coarse = profiles(log, only_species=1)
    np.testing.assert_allclose(fine["phi"] + coarse["phi"], both["phi"], rtol=1e-12)
    np.testing.assert_allclose(fine["J"] + coarse["J"], both["J"], rtol=1e-12)
    ex = expected_profiles(fine["r_inner"], fine["r_outer"], **PROFILE)
    pull = (fine["phi"] - share_f * ex["phi"]) / fine["phi_err"]
    assert np.all(np.abs(pull) < 3), pull
    n_f = share_f / 1.0**3 / (share_f / 1.0**3 + (1 - share_f) / 1.5**3)  # number fraction
    ff = fine_fraction_profile(log["x"], log["y"], log["species"], R, DR)
    assert np.all(np.abs(ff["fine_fraction"] - n_f) < 3 * ff["fine_fraction_err"]), ff["fine_fraction"]
    assert ff["n"].sum() == log["x"].size and np.all(ff["n_fine"] == fine["n"])
    k = 2
    f = ff["fine_fraction"][k]
    assert ff["fine_fraction_err"][k] == pytest.approx(math.sqrt(f * (1 - f) / ff["n"][k]))


def test_bulk_probe_means_and_block_errors():
    """bulk_probe returns window means of v_S and phi_B; samples outside the window are
    ignored; the block error is close to sigma/sqrt(n) for white noise; empty blocks raise."""
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 10.0, 1e-3)
    vs = 0.01 + 1e-3 * rng.standard_normal(t.size)
    ph = 0.60 + 1e-2 * rng.standard_normal(t.size)
    vs[t < 2.0] = 1.0  # transient excluded by the window
    out = bulk_probe(t, vs, ph, 2.0, 10.0, blocks=10)
    assert out["n_samples"] == np.sum((t >= 2.0) & (t < 10.0))
    assert abs(out["v_S"] - 0.01) < 3 * out["v_S_err"]
    assert abs(out["phi_B"] - 0.60) < 3 * out["phi_B_err"]
    assert 0.4 < out["phi_B_err"] / (1e-2 / math.sqrt(out["n_samples"])) < 2.0
    with pytest.raises(ValueError, match="no probe sample"):
        bulk_probe([0.0, 1.0, 2.0], [1.0] * 3, [0.6] * 3, 0.0, 3.0, blocks=5)
    with pytest.raises(ValueError, match=">= 5"):
        bulk_probe(t, vs, ph, 2.0, 10.0, blocks=3)


def test_radial_profiles_rejects_bad_input():
    """Clear ValueErrors: mismatched lengths, bad window, zero vz, species filter without
    species, too few blocks, non-positive R or dr."""
    log = make_log()
    args = [log[k] for k in ("x", "y", "vz", "mass", "radius")]
    t = log["crossing_time"]
    with pytest.raises(ValueError, match="mismatched"):
        radial_profiles(args[0][:-1], *args[1:], RHO, R, WINDOW, DR, t=t)
    with pytest.raises(ValueError, match="empty steady window"):
        radial_profiles(*args, RHO, R, (2.0, 1.0), DR, t=t)
    with pytest.raises(ValueError, match="window must be a pair"):
        radial_profiles(*args, RHO, R, 3.0, DR, t=t)
    vz = args[2].copy()
    vz[5] = 0.0
    with pytest.raises(ValueError, match="non-zero"):
        radial_profiles(args[0], args[1], vz, *args[3:], RHO, R, WINDOW, DR, t=t)
    with pytest.raises(ValueError, match="no species array"):
        radial_profiles(*args, RHO, R, WINDOW, DR, t=t, only_species=0)
    with pytest.raises(ValueError, match=">= 5"):
        radial_profiles(*args, RHO, R, WINDOW, DR, t=t, blocks=4)
    with pytest.raises(ValueError, match="dr must be positive"):
        radial_profiles(*args, RHO, R, WINDOW, 0.0, t=t)
    with pytest.raises(ValueError, match="orifice_radius must be positive"):
        radial_profiles(*args, RHO, -R, WINDOW, DR, t=t)
    with pytest.raises(ValueError, match="density"):
        radial_profiles(*args, 0.0, R, WINDOW, DR, t=t)
