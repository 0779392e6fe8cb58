"""Sustained contacts and free motion against analytic mechanics: free fall, a sphere
sliding then rolling on a floor, rolling and sliding on an incline, the silo walls (cylinder,
orifice plate, rim), and conservation in the elastic limit."""
import math

import numpy as np
import pytest

from silodem import ContactParams, Cylinder, OrificePlate, Plane, System

R, RHO, G = 1.0e-3, 2400.0, 9.81
M = 4.0 / 3.0 * math.pi * R**3 * RHO
STIFF = ContactParams(kn=2.0e5, kt=2.0e5 * 2 / 7, gamma_n=0.03, gamma_t=0.02, mu=0.55)


def test_free_fall_is_exact():
    """Velocity Verlet integrates constant acceleration exactly: x = x0 + v0 t + g t^2/2 and
    v = v0 + g t to rounding, for any step count; no wall, no spin."""
    x0, v0, g = np.array([0.01, -0.02, 0.3]), np.array([0.3, -0.1, 2.0]), np.array([0.0, 0.0, -G])
    sim = System([x0], [R], [RHO], velocities=[v0], gravity=g, dt=1e-5)
    for n in (1, 7, 1000):
        sim.step(n)
        t = sim.steps * sim.dt
        np.testing.assert_allclose(sim.positions[0], x0 + v0 * t + 0.5 * g * t**2, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(sim.velocities[0], v0 + g * t, rtol=1e-12, atol=1e-15)
    assert np.all(sim.angular_velocities == 0)


def resting_on_floor(vx=0.0, gravity=(0.0, 0.0, -G), contact=STIFF, dt_fraction=0.02):
    """A sphere on the plane z = 0 at its static overlap m g_z / kn."""
    z = R - M * abs(gravity[2]) / contact.kn
    return System([[0, 0, z]], [R], [RHO], velocities=[[vx, 0, 0]], contact=contact,
                  walls=[Plane((0, 0, 0), (0, 0, 1))], gravity=gravity, dt_fraction=dt_fraction)


def test_sliding_sphere_starts_rolling():
    """A sphere launched sliding (v = u0, no spin) decelerates at mu g while it spins up; slip
    ends at t_s = 2 u0 / (7 mu g) with v = 5/7 u0, and it then rolls at 5/7 u0.  The spring
    adds a damped oscillation of amplitude ~ mu g / w_t after t_s (w_t ~ sqrt(7/2 kt/m))."""
    u0 = 0.1
    sim = resting_on_floor(vx=u0)
    ts = 2 * u0 / (7 * STIFF.mu * G)
    t, slip = [], []
    while sim.time < 1.5 * ts:
        sim.step(20)
        v, w = sim.velocities[0, 0], sim.angular_velocities[0, 1]
        t.append(sim.time)
        slip.append(v - R * w)          # contact-point velocity (contact at -z)
    t, slip = np.array(t), np.array(slip)
    t_end = t[np.argmax(slip <= 1e-3 * u0)]
    assert t_end == pytest.approx(ts, rel=5e-3)
    # during the slip: v(t) = u0 - mu g t
    k = len(t) // 3
    sim2 = resting_on_floor(vx=u0)
    sim2.step(int(round(t[k] / sim2.dt)))
    assert sim2.velocities[0, 0] == pytest.approx(u0 - STIFF.mu * G * sim2.time, rel=1e-3)
    sim.step(int(5e-3 / sim.dt))        # let the spring oscillation die out
    assert sim.velocities[0, 0] == pytest.approx(5 / 7 * u0, rel=2e-3)
    assert R * sim.angular_velocities[0, 1] == pytest.approx(5 / 7 * u0, rel=2e-3)


@pytest.mark.parametrize("theta_deg", [10.0, 40.0, 70.0])
def test_incline_rolls_or_slides(theta_deg):
    """On an incline (gravity tilted by theta) a sphere rolls without slip, a = 5/7 g sin theta,
    when tan theta < 7/2 mu, and slides otherwise, a = g (sin theta - mu cos theta), with its
    spin accelerating at 5/2 mu g cos theta / r."""
    th = math.radians(theta_deg)
    g = (G * math.sin(th), 0.0, -G * math.cos(th))
    sim = resting_on_floor(gravity=g)
    sim.step(int(5e-3 / sim.dt))        # spring transient decays (gamma_t)
    t1, v1, w1 = sim.time, sim.velocities[0, 0], sim.angular_velocities[0, 1]
    sim.step(int(20e-3 / sim.dt))
    a = (sim.velocities[0, 0] - v1) / (sim.time - t1)
    alpha = (sim.angular_velocities[0, 1] - w1) / (sim.time - t1)
    if math.tan(th) < 3.5 * STIFF.mu:
        assert a == pytest.approx(5 / 7 * G * math.sin(th), rel=2e-3)
        assert R * alpha == pytest.approx(a, rel=2e-3)
    else:
        assert a == pytest.approx(G * (math.sin(th) - STIFF.mu * math.cos(th)), rel=2e-3)
        assert R * alpha == pytest.approx(2.5 * STIFF.mu * G * math.cos(th), rel=2e-3)


def test_rest_on_floor_static_overlap():
    """A sphere settled on the closed orifice plate carries its weight: overlap m g / kn."""
    sim = System([[0.004, 0, 1.2 * R]], [R], [RHO], walls=[OrificePlate(orifice_radius=0.0)])
    sim.step(int(0.2 / sim.dt))
    (overlap,) = sim.wall_contacts()["overlap"]
    assert overlap == pytest.approx(M * G / sim.contact.kn, rel=1e-6)
    assert sim.forces[0] == pytest.approx([0, 0, 0], abs=1e-9 * M * G)


@pytest.mark.parametrize("mu", [0.0, 0.55])
def test_sphere_seated_in_orifice_is_held(mu):
    """A sphere larger than the orifice (r = 1 mm, R = 0.8 mm) dropped off-centre comes to
    rest in it, centred, touching the rim at two opposite points.  Without friction the
    normal forces carry the weight: 2 F_n z/d = m g with d = r - delta, d^2 = R^2 + z^2; with
    friction the tangential springs carry part of it and it is held all the same."""
    hole = 0.8e-3
    sim = System([[1e-5, 0, 0.7e-3]], [R], [RHO], walls=[OrificePlate(orifice_radius=hole)],
                 contact=ContactParams(mu=mu))
    sim.step(int(0.1 / sim.dt))
    assert sim.forces[0] == pytest.approx([0, 0, 0], abs=1e-6 * M * G)
    if mu > 0:
        assert np.linalg.norm(sim.velocities[0]) < 1e-6
        return
    x, y, z = sim.positions[0]
    d = math.hypot(hole, z)
    delta = R - d
    assert 2 * sim.contact.kn * delta * z / d == pytest.approx(M * G, rel=1e-4)
    assert abs(x) < 1e-7 and abs(y) < 1e-7
    assert np.linalg.norm(sim.velocities[0]) < 1e-6


def test_small_sphere_falls_through_orifice():
    """A sphere smaller than the orifice, dropped off the axis with a horizontal velocity,
    falls through untouched and its crossing of z = 0 is logged once, downward, at the
    free-fall time, with the centre interpolated to the crossing (x0 + vx t, exact for the
    straight drift of a step) and its velocity; one thrown up from below the plate crosses
    upward, then downward, at the two roots of z0 + v0 t - g t^2 / 2 = 0."""
    h, x0, v0 = 5e-3, np.array([0.5e-3, -0.3e-3]), np.array([0.02, 0.01])
    sim = System([[*x0, h]], [R], [RHO], velocities=[[*v0, 0.0]],
                 walls=[Cylinder(0.02), OrificePlate(orifice_radius=3e-3)], crossing_plane_z=0.0)
    sim.step(int(0.05 / sim.dt))
    assert sim.positions[0, 2] < -R and sim.positions[0, 2] == pytest.approx(h - 0.5 * G * sim.time**2, rel=1e-9)
    ev = sim.pop_crossings()
    assert ev["particle"].tolist() == [0] and ev["direction"].tolist() == [-1]
    t_c = math.sqrt(2 * h / G)
    assert ev["t"][0] == pytest.approx(t_c, rel=1e-9)
    # the centre at the crossing: off by vx dt ~ 1e-7 m if taken at a step's end
    assert ev["x"][0] == pytest.approx(x0[0] + v0[0] * t_c, abs=1e-11)
    assert ev["y"][0] == pytest.approx(x0[1] + v0[1] * t_c, abs=1e-11)
    assert (ev["vx"][0], ev["vy"][0]) == (pytest.approx(v0[0], rel=1e-12), pytest.approx(v0[1], rel=1e-12))
    assert ev["vz"][0] == pytest.approx(-math.sqrt(2 * G * h), rel=1e-3)   # half-step velocity
    z0, w0 = -4e-3, 0.5
    up = System([[0, 0, z0]], [R], [RHO], velocities=[[0, 0, w0]],
                walls=[Cylinder(0.02), OrificePlate(orifice_radius=3e-3)], crossing_plane_z=0.0)
    up.step(int(0.12 / up.dt))
    ev = up.pop_crossings()
    assert ev["direction"].tolist() == [1, -1]
    root = math.sqrt(w0**2 + 2 * G * z0)
    np.testing.assert_allclose(ev["t"], [(w0 - root) / G, (w0 + root) / G], rtol=1e-8)
    np.testing.assert_allclose(ev["vz"], [root, -root], rtol=1e-3)          # half-step velocities


def rim_geometry(centre, hole):
    """(overlap [m], unit normal from the nearest rim point to the centre) of a sphere of
    radius R whose centre lies inside the hole, above the plate."""
    rho = math.hypot(centre[0], centre[1])
    rim = np.array([hole * centre[0] / rho, hole * centre[1] / rho, 0.0])
    d = np.linalg.norm(centre - rim)
    return R - d, (centre - rim) / d


def test_rim_contact_force():
    """The rim is an edge contact at the rim point nearest to the centre: a frictionless
    sphere at rest touching it (gravity off) feels k_n delta n, n from that point to the
    centre; sliding along the rim with friction it also feels a tangential force of
    magnitude mu F_n opposing the slip, with lever arm (r - delta) towards the rim point."""
    hole, a = 3e-3, math.radians(35.0)
    z = math.sqrt((R - 1e-6) ** 2 - (0.4 * R) ** 2)                 # overlap 1 micron
    centre = np.array([(hole - 0.4 * R) * math.cos(a), (hole - 0.4 * R) * math.sin(a), z])
    delta, n = rim_geometry(centre, hole)
    assert delta == pytest.approx(1e-6, rel=1e-6)
    c = ContactParams(mu=0.0)
    sim = System([centre], [R], [RHO], walls=[OrificePlate(orifice_radius=hole)], contact=c, gravity=(0, 0, 0))
    np.testing.assert_allclose(sim.forces[0], c.kn * delta * n, rtol=1e-12, atol=1e-12 * c.kn * delta)
    assert len(sim.wall_contacts()["overlap"]) == 1                 # the rim point only
    c = ContactParams(mu=0.55)
    tangent = np.array([-math.sin(a), math.cos(a), 0.0])             # along the rim
    sim = System([centre], [R], [RHO], velocities=[1.0 * tangent], walls=[OrificePlate(orifice_radius=hole)],
                 contact=c, gravity=(0, 0, 0))
    sim.step(1)
    assert c.kt * 1.0 * sim.dt > 2 * c.mu * c.kn * delta          # the spring k_t v dt exceeds mu F_n: sliding
    delta, n = rim_geometry(sim.positions[0], hole)
    f = sim.forces[0]
    fn = f @ n
    ft = f - fn * n
    # F_n = k_n delta + gamma_n v_n; v_n ~ v (v dt / R_hole) from the rim point turning: ~1 %
    assert fn == pytest.approx(c.kn * delta, rel=0.05)
    assert np.linalg.norm(ft) == pytest.approx(c.mu * fn, rel=1e-9)
    assert ft @ tangent / np.linalg.norm(ft) < -0.999                # against the slip
    np.testing.assert_allclose(sim.torques[0], np.cross(-(R - delta) * n, ft), rtol=1e-9,
                               atol=1e-9 * np.linalg.norm(ft) * R)


def test_off_centre_sphere_hits_rim_and_is_deflected():
    """A sphere falling with its centre just inside the hole edge touches the rim (an edge
    contact) and is pushed towards the axis, then falls through."""
    hole = 3e-3
    sim = System([[hole - 0.5 * R, 0, 3 * R]], [R], [RHO], walls=[OrificePlate(orifice_radius=hole)],
                 contact=ContactParams(mu=0.0))
    vx_seen = 0.0
    while sim.time < 0.06:
        sim.step(10)
        vx_seen = min(vx_seen, sim.velocities[0, 0])
    assert vx_seen < -1e-3                  # pushed inwards (towards -x, the axis)
    assert sim.positions[0, 2] < -R


def test_cylinder_normal_impact_and_circular_orbit():
    """The cylinder uses the same law: a radial impact rebounds with the wall restitution of
    a flat plane, and a frictionless sphere sliding round the wall at speed v is held on its
    circle by the wall force: overlap = m v^2 / (kn rho)."""
    rs = 0.01
    c = ContactParams(mu=0.0)
    # small dt: the O(gamma_n dt / m) onset error depends on where contact starts in a step
    flat = System([[0, 0, R]], [R], [RHO], velocities=[[0, 0, -0.3]], contact=c,
                  walls=[Plane((0, 0, 0), (0, 0, 1))], gravity=(0, 0, 0), dt_fraction=1e-3)
    cyl = System([[rs - R, 0, 0]], [R], [RHO], velocities=[[0.3, 0, 0]], contact=c,
                 walls=[Cylinder(rs)], gravity=(0, 0, 0), dt_fraction=1e-3)
    flat.step(3000)
    cyl.step(3000)
    assert cyl.velocities[0, 0] == pytest.approx(-flat.velocities[0, 2], rel=2e-3)
    v = 0.3
    z = 0.0
    orbit = System([[rs - R, 0, z]], [R], [RHO], velocities=[[0, v, 0]], contact=c,
                   walls=[Cylinder(rs)], gravity=(0, 0, 0), dt_fraction=0.01)
    orbit.step(int(0.3 / v * 2 * math.pi * rs / orbit.dt / 10))
    rho = math.hypot(*orbit.positions[0, :2])
    overlap = rho + R - rs
    assert overlap == pytest.approx(M * v**2 / (c.kn * rho), rel=0.02)   # breathing of the contact
    assert np.linalg.norm(orbit.velocities[0]) == pytest.approx(v, rel=1e-3)


def random_gas(n, box, seed):
    rng = np.random.default_rng(seed)
    radii = rng.uniform(0.4e-3, 1.0e-3, n)
    pos = []
    while len(pos) < n:
        p = rng.uniform(1.0e-3, box - 1.0e-3, 3)
        k = len(pos)
        if all(np.linalg.norm(p - q) > radii[k] + radii[i] + 1e-5 for i, q in enumerate(pos)):
            pos.append(p)
    return np.array(pos), radii, rng.normal(0, 0.3, (n, 3))


def test_elastic_gas_conserves_energy_and_momentum():
    """Elastic limit (no damping, no friction, no gravity), 60 polydisperse spheres colliding
    in free space: total momentum conserved to rounding, kinetic + spring energy to
    O((dt/t_c)^2) (dt = t_c/50 gives ~1e-3 during contacts; after them it returns)."""
    pos, radii, vel = random_gas(60, 0.012, seed=3)
    c = ContactParams(kn=2000.0, kt=0.0, gamma_n=0.0, gamma_t=0.0, mu=0.0)
    sim = System(pos, radii, RHO, velocities=vel, contact=c, gravity=(0, 0, 0))
    m = sim.masses
    p0 = (m[:, None] * sim.velocities).sum(axis=0)
    e0 = sim.kinetic_energy()
    collisions = 0
    for _ in range(100):
        sim.step(50)
        cts = sim.contacts()
        collisions += len(cts["i"])
        e = sim.kinetic_energy() + 0.5 * c.kn * np.sum(cts["overlap"] ** 2)
        assert e == pytest.approx(e0, rel=5e-3)
        np.testing.assert_allclose((m[:, None] * sim.velocities).sum(axis=0), p0,
                                   atol=1e-13 * np.abs(m[:, None] * vel).sum())
    assert collisions > 10


def test_frictional_gas_loses_energy_and_keeps_momentum():
    """With the paper's damping and friction, kinetic energy only decreases between samples
    of a dilute gas, and linear momentum is still conserved."""
    pos, radii, vel = random_gas(60, 0.012, seed=4)
    sim = System(pos, radii, RHO, velocities=vel, gravity=(0, 0, 0))
    m = sim.masses
    p0 = (m[:, None] * sim.velocities).sum(axis=0)
    e_prev = e0 = sim.kinetic_energy()
    free = 0
    for _ in range(40):
        sim.step(100)
        if len(sim.contacts()["i"]) == 0:
            e = sim.kinetic_energy()
            assert e <= e_prev * (1 + 1e-12)
            e_prev = e
            free += 1
    assert free >= 10                       # dilute: many samples are contact-free and compared
    assert e_prev < 0.99 * e0               # dissipated (24 % here; the elastic gas keeps it to 5e-3)
    np.testing.assert_allclose((m[:, None] * sim.velocities).sum(axis=0), p0,
                               atol=1e-13 * np.abs(m[:, None] * vel).sum())
