"""Binary impacts against closed forms: Chung & Ooi (2011) tests 1-8, adapted to the linear
spring-dashpot law with absolute damping, tangential spring history and Coulomb friction.

Closed forms used (derived here so that the tests are independent of the engine's code):

Normal contact.  With m the reduced mass (the particle's mass against a wall), beta =
gamma_n/(2m), w0^2 = kn/m, w = sqrt(w0^2 - beta^2), the overlap is
delta(t) = (v0/w) exp(-beta t) sin(w t).  The force kn*delta + gamma_n*d(delta)/dt is clamped
at zero, so the contact ends when w0^2 delta + 2 beta delta' = 0, i.e. at
t_e = (pi - atan(2 beta w / (w0^2 - 2 beta^2))) / w, and the restitution coefficient is
e = -delta'(t_e)/v0 = exp(-beta t_e) (beta/w sin(w t_e) - cos(w t_e)).  Without damping
t_e = pi sqrt(m/kn), delta_max = v0 sqrt(m/kn), e = 1.  Both are independent of v0.

Tangential contact.  Let u be the tangential velocity of the first body's contact point
relative to the second.  A tangential impulse J (on body 1, along u) changes u by
J (1/m1 + 1/m2 + a1^2/I1 + a2^2/I2) = (7/2) J / m for spheres (m the reduced mass, a = r).
With kt = 2/7 kn the tangential oscillation u'' = -(7/2)(kt/m) u has the normal frequency w0,
so for an elastic normal law (gamma = 0) and gamma_t = 0 there are exactly two regimes:
* |u0| <= 7/2 mu vn: the spring never reaches mu*Fn (both grow as sin(w0 t)); u reverses,
  u1 = -u0, J = -(4/7) m u0;
* |u0| >  7/2 mu vn: gross sliding for the whole contact, J = -mu * 2 m vn * sign(u0),
  u1 = u0 - 7 mu vn sign(u0).
The two agree at the threshold.  The spins follow from the angular impulse a n x J.
Discretisation: dt = t_c/1000 gives errors of order (dt/t_c) ~ 1e-3 on the durations; the
velocities are second order except for the jump of the dashpot force gamma_n*v0 at first contact,
which the step samples once: a first-order error of at most gamma_n dt / m in e; lever arms r - delta differ from r by delta/r ~ 1e-3 here (kn = 2e5).
"""
import math

import numpy as np
import pytest

from silodem import ContactParams
from silodem.impact import simulate_impact

R1, RHO = 1.0e-3, 2400.0
M1 = 4.0 / 3.0 * math.pi * R1**3 * RHO
STIFF = 2.0e5                       # N/m: keeps delta/r ~ 1e-3 for the tangential tests


def clamped_normal(m, kn, gn):
    """(duration, restitution) of the clamped linear spring-dashpot contact (module doc)."""
    beta, w0sq = gn / (2 * m), kn / m
    w = math.sqrt(w0sq - beta**2)
    te = (math.pi - math.atan2(2 * beta * w, w0sq - 2 * beta**2)) / w
    e = math.exp(-beta * te) * (beta / w * math.sin(w * te) - math.cos(w * te))
    return te, e


def mass(r, rho=RHO):
    return 4.0 / 3.0 * math.pi * r**3 * rho


# ---------------------------------------------------------------- normal impacts (C&O 1-3)
@pytest.mark.parametrize("v0", [0.05, 0.5, 2.0])
def test_elastic_normal_impact_two_identical_spheres(v0):
    """C&O test 1: duration pi sqrt(m_eff/kn), peak overlap v sqrt(m_eff/kn), e = 1,
    momentum conserved to rounding and kinetic energy to O((dt/t_c)^2)."""
    c = ContactParams(kn=2000.0, kt=0.0, gamma_n=0.0, gamma_t=0.0, mu=0.0)
    res = simulate_impact([R1, R1], RHO, [[v0 / 2, 0, 0], [-v0 / 2, 0, 0]], contact=c)
    meff = M1 / 2
    tc = math.pi * math.sqrt(meff / c.kn)
    assert res.duration == pytest.approx(tc, rel=2e-3)
    assert res.max_overlap == pytest.approx(v0 * math.sqrt(meff / c.kn), rel=1e-4)
    assert res.velocities[0, 0] == pytest.approx(-v0 / 2, rel=1e-5)
    assert abs(res.velocities.sum(axis=0) @ [1, 0, 0]) < 1e-15 * v0
    assert res.energy_after == pytest.approx(res.energy_before, rel=1e-5)


@pytest.mark.parametrize("v0", [0.05, 0.5, 2.0])
def test_elastic_normal_impact_sphere_wall(v0):
    """C&O test 2: sphere on a rigid plane, m_eff = m: duration pi sqrt(m/kn), e = 1."""
    c = ContactParams(kn=2000.0, kt=0.0, gamma_n=0.0, gamma_t=0.0, mu=0.0)
    res = simulate_impact([R1], RHO, [[0, 0, -v0]], contact=c)
    assert res.duration == pytest.approx(math.pi * math.sqrt(M1 / c.kn), rel=2e-3)
    assert res.max_overlap == pytest.approx(v0 * math.sqrt(M1 / c.kn), rel=1e-4)
    assert res.velocities[0, 2] == pytest.approx(v0, rel=1e-5)


@pytest.mark.parametrize("gamma_n", [0.003, 0.03, 0.1])
@pytest.mark.parametrize("v0", [0.1, 1.0])
def test_restitution_and_duration_sphere_wall(gamma_n, v0):
    """C&O test 3: e and contact time against the clamped damped oscillator, any speed."""
    c = ContactParams(kn=2000.0, kt=2000.0 * 2 / 7, gamma_n=gamma_n, gamma_t=0.02, mu=0.55)
    te, e = clamped_normal(M1, c.kn, gamma_n)
    res = simulate_impact([R1], RHO, [[0, 0, -v0]], contact=c)
    assert res.velocities[0, 2] / v0 == pytest.approx(e, abs=1e-5 + gamma_n * res.dt / M1)
    assert res.duration == pytest.approx(te, rel=3e-3)
    assert np.all(res.velocities[0, :2] == 0) and np.all(res.angular_velocities == 0)


@pytest.mark.parametrize("r2,rho2", [(R1, RHO), (1.5e-3, RHO), (2.5e-3, 10000.0)])
@pytest.mark.parametrize("v0", [0.1, 1.0])
def test_restitution_and_duration_pairs(r2, rho2, v0):
    """Particle-particle impacts, equal and unequal masses: reduced mass in the closed form;
    the centre-of-mass velocity is unchanged."""
    c = ContactParams()                               # the paper's parameters
    m1, m2 = M1, mass(r2, rho2)
    meff = m1 * m2 / (m1 + m2)
    te, e = clamped_normal(meff, c.kn, c.gamma_n)
    # velocities with zero total momentum along x plus a common drift
    v1, v2 = v0 * m2 / (m1 + m2), -v0 * m1 / (m1 + m2)
    res = simulate_impact([R1, r2], [RHO, rho2], [[v1, 0.01, 0], [v2, 0.01, 0]], contact=c)
    rel_after = res.velocities[1, 0] - res.velocities[0, 0]
    assert rel_after / v0 == pytest.approx(e, abs=1e-5 + c.gamma_n * res.dt / meff)
    assert res.duration == pytest.approx(te, rel=3e-3)
    p = m1 * res.velocities[0] + m2 * res.velocities[1]
    np.testing.assert_allclose(p, [0.0, 0.01 * (m1 + m2), 0.0], atol=1e-12 * m1 * v0)


def test_restitution_is_below_the_unclamped_value():
    """The clamp shortens the contact: t_e < pi/w and e > exp(-beta pi / w) (sanity of the
    closed form itself, which the other tests rely on)."""
    m, kn, gn = M1 / 2, 2000.0, 0.03
    beta = gn / (2 * m)
    w = math.sqrt(kn / m - beta**2)
    te, e = clamped_normal(m, kn, gn)
    assert te < math.pi / w and e > math.exp(-beta * math.pi / w)
    assert clamped_normal(m, kn, 0.0) == pytest.approx((math.pi / math.sqrt(kn / m), 1.0))


# ---------------------------------------------------------------- oblique impacts (C&O 4-8)
def elastic_frictional(mu, kn=STIFF):
    return ContactParams(kn=kn, kt=kn * 2 / 7, gamma_n=0.0, gamma_t=0.0, mu=mu)


def predicted_tangential_impulse(u0, vn, m_red, mu):
    """Impulse on body 1 along the tangent (module doc: stick or gross sliding)."""
    if abs(u0) <= 3.5 * mu * vn:
        return -4.0 / 7.0 * m_red * u0
    return -mu * 2.0 * m_red * vn * math.copysign(1.0, u0)


WALL_CASES = (
    # C&O test 4: constant normal velocity, tangential velocity from stick to gross sliding
    [(0.2, vt, 0.0) for vt in (0.05, 0.2, 0.3849, 0.8, 2.0)]
    # C&O test 5: constant speed 0.5 m/s, incidence angles 10..80 degrees
    + [(0.5 * math.cos(math.radians(a)), 0.5 * math.sin(math.radians(a)), 0.0) for a in (10, 30, 50, 80)]
    # C&O test 6: constant normal velocity, spin only (and spin against sliding)
    + [(0.2, 0.0, w) for w in (-300.0, -50.0, 50.0, 600.0)] + [(0.2, 0.5, 800.0)])


@pytest.mark.parametrize("vn,vt,wy", WALL_CASES)
def test_oblique_impact_sphere_wall(vn, vt, wy):
    """C&O tests 4-6 (sphere on a plane): rebound tangential velocity and spin against the
    stick / gross-sliding closed forms; the normal rebound is elastic."""
    mu = 0.3
    res = simulate_impact([R1], RHO, [[vt, 0, -vn]], [[0, wy, 0]], contact=elastic_frictional(mu))
    inertia = 0.4 * M1 * R1**2
    u0 = vt - R1 * wy                  # contact point (0, 0, -r): u = v_x - r w_y
    jt = predicted_tangential_impulse(u0, vn, M1, mu)
    v_exp, w_exp = vt + jt / M1, wy - R1 * jt / inertia
    scale_v = max(abs(vt), vn)
    assert res.velocities[0, 0] == pytest.approx(v_exp, abs=2e-3 * scale_v)
    lever = res.max_overlap / R1 * abs(w_exp - wy)      # lever arm r - delta, not r
    assert res.angular_velocities[0, 1] == pytest.approx(w_exp, abs=2e-3 * scale_v / R1 + lever)
    assert res.velocities[0, 2] == pytest.approx(vn, rel=1e-4)
    assert res.energy_after <= res.energy_before * (1 + 1e-6)


def test_stick_slip_threshold_is_seven_halves_mu():
    """At |u0|/vn = 7/2 mu the tangential restitution u1/u0 is -1 just below and rises above
    it (gross sliding: u1/u0 = 1 - 7 mu vn/u0)."""
    mu, vn = 0.3, 0.2
    ratios = []
    for x in (0.9, 1.1, 1.5, 3.0):
        u0 = x * 3.5 * mu * vn
        res = simulate_impact([R1], RHO, [[u0, 0, -vn]], contact=elastic_frictional(mu))
        u1 = res.velocities[0, 0] - R1 * res.angular_velocities[0, 1]
        ratios.append(u1 / u0)
    assert ratios[0] == pytest.approx(-1.0, abs=3e-3)
    for x, ratio in zip((1.1, 1.5, 3.0), ratios[1:]):
        assert ratio == pytest.approx(1 - 7 * mu * vn / (x * 3.5 * mu * vn), abs=3e-3)


@pytest.mark.parametrize("r2,rho2", [(R1, RHO), (2.5e-3, RHO)])
@pytest.mark.parametrize("w1,w2,vt", [(0.0, 0.0, 0.1), (0.0, 0.0, 0.5), (200.0, -100.0, 0.0),
                                       (-400.0, 50.0, 0.05), (2000.0, 500.0, 0.0)])
def test_oblique_impact_two_spheres(r2, rho2, w1, w2, vt):
    """C&O tests 5/7 (identical spheres) and 6/8 (different sizes): constant normal velocity,
    varying tangential and angular velocities; each body's rebound velocity and spin against
    the closed forms with the reduced mass; linear momentum conserved.  Sliding past each
    other tilts the normal by about vt t_c / (r1 + r2) during the contact, which the fixed-
    normal closed form ignores: a stiffer kn = 2e7 N/m keeps that tilt (times vt/vn) below 1e-3."""
    mu, vn = 0.3, 0.2
    m1, m2 = M1, mass(r2, rho2)
    i1, i2 = 0.4 * m1 * R1**2, 0.4 * m2 * r2**2
    meff = m1 * m2 / (m1 + m2)
    v1 = np.array([vn * m2 / (m1 + m2), vt * m2 / (m1 + m2), 0.0])
    v2 = np.array([-vn * m1 / (m1 + m2), -vt * m1 / (m1 + m2), 0.0])
    om1, om2 = np.array([0, 0, w1]), np.array([0, 0, w2])
    res = simulate_impact([R1, r2], [RHO, rho2], [v1, v2], [om1, om2],
                          contact=elastic_frictional(mu, kn=100 * STIFF))
    # normal n = +x; contact-point velocity along y: u = (v1 - v2)_y + (r1 w1 + r2 w2) (z x x)_y
    u0 = (v1 - v2)[1] + R1 * w1 + r2 * w2
    jt = predicted_tangential_impulse(u0, vn, meff, mu)      # along +y on body 1
    scale = max(abs(u0), vn)
    assert res.velocities[0, 1] == pytest.approx(v1[1] + jt / m1, abs=2e-3 * scale)
    assert res.velocities[1, 1] == pytest.approx(v2[1] - jt / m2, abs=2e-3 * scale)
    # torque a n x J: (x) x (y) = +z on both bodies
    lever = res.max_overlap / R1 * abs(R1 * jt / i1)      # lever arms r - delta/2, not r
    assert res.angular_velocities[0, 2] == pytest.approx(w1 + R1 * jt / i1, abs=2e-3 * scale / R1 + lever)
    assert res.angular_velocities[1, 2] == pytest.approx(w2 + r2 * jt / i2, abs=2e-3 * scale / R1 + lever)
    p_after = m1 * res.velocities[0] + m2 * res.velocities[1]
    np.testing.assert_allclose(p_after, m1 * v1 + m2 * v2, atol=1e-14 * m1 * scale)
    assert res.energy_after <= res.energy_before * (1 + 1e-6)


def test_equal_and_opposite_spin_gives_no_tangential_force():
    """Two equal spheres spinning in opposite senses about the same axis roll on each other
    (no relative tangential velocity at the contact): no tangential force, spins unchanged."""
    w = 500.0
    res = simulate_impact([R1, R1], RHO, [[0.1, 0, 0], [-0.1, 0, 0]], [[0, 0, w], [0, 0, -w]])
    np.testing.assert_array_equal(res.angular_velocities, [[0, 0, w], [0, 0, -w]])
    np.testing.assert_array_equal(res.velocities[:, 1:], 0.0)


@pytest.mark.parametrize("vt,wy", [(0.3, 0.0), (1.0, 0.0), (0.1, 400.0), (0.0, -900.0)])
def test_frictional_impacts_never_gain_energy(vt, wy):
    """Full paper law (damping, friction, spring history): kinetic energy never rises above
    its initial value during or after the contact, and ends lower."""
    res = simulate_impact([R1], RHO, [[vt, 0, -0.3]], [[0, wy, 0]])
    assert res.max_energy <= res.energy_before * (1 + 1e-9)
    assert res.energy_after < res.energy_before


def test_gross_sliding_with_damped_normal():
    """Paper damping gamma_n with gamma_t = 0 at large obliquity: tangential impulse
    mu (1 + e) m vn, with e from the clamped closed form.  The only departure is the short
    initial phase before the spring reaches mu F_n, whose relative size
    gamma_n t* / (2 m (1 + e)) with t* = mu gamma_n vn / (kt u0 - mu kn vn) is bounded here."""
    c = ContactParams(kn=STIFF, kt=STIFF * 2 / 7, gamma_n=0.03, gamma_t=0.0, mu=0.3)
    vn, vt = 0.2, 2.0
    _, e = clamped_normal(M1, c.kn, c.gamma_n)
    res = simulate_impact([R1], RHO, [[vt, 0, -vn]], contact=c)
    jt = -c.mu * (1 + e) * M1 * vn
    t_star = c.mu * c.gamma_n * vn / (c.kt * vt - c.mu * c.kn * vn)
    bound = c.gamma_n * t_star / (2 * M1 * (1 + e))
    assert (res.velocities[0, 0] - vt) * M1 / jt == pytest.approx(1.0, abs=bound + 2e-3)
    assert res.velocities[0, 2] / vn == pytest.approx(e, abs=5e-4)


def test_package_closed_form_and_contact_table():
    """silodem.impact.clamped_restitution agrees with the derivation above, and the engine's
    contact-property table of the paper's materials matches it (dt = t_c/50: restitution to
    the first-order onset error gamma_n dt / m_eff, duration to one step at each end)."""
    from silodem.impact import clamped_restitution, contact_properties
    for m in (M1 / 2, M1, mass(12.5e-3, 10000.0)):
        assert clamped_restitution(m, 2000.0, 0.03) == pytest.approx(clamped_normal(m, 2000.0, 0.03), rel=1e-12)
    for row in contact_properties("A") + contact_properties("B"):
        assert row["restitution_simulated"] == pytest.approx(
            row["restitution"], abs=0.03 * row["dt_s"] / row["m_eff_kg"] + 1e-4)
        assert abs(row["t_contact_simulated_s"] - row["t_contact_s"]) <= 2.01 * row["dt_s"]   # one step at each end
