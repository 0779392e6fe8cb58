"""Engine and protocol options of the sensitivity study (silodem.contact, silodem.spec,
silodem.filling, silodem.discharge): the tangential cap, wall contact parameters, the YADE
reading of the paper's parameters, the dense fill, discharge without reinsertion, polydispersity.  Each against an
analytic result or a conservation law; defaults leave results unchanged."""
import math

import numpy as np
import pytest
import xarray as xr

from conftest import TINY
from silodem import ContactParams, Plane, System, runner
from silodem.contact import contact_force
from silodem.impact import simulate_impact
from silodem.filling import make_fill
from silodem.spec import SpecError, contact_laws, load_spec

R1, RHO, G = 1.0e-3, 2400.0, 9.81
M1 = 4.0 / 3.0 * math.pi * R1**3 * RHO


# ---------------------------------------------------------------- tangential cap
@pytest.mark.parametrize("angle_deg", [75.0, 78.0, 80.0])
def test_total_cap_follows_the_rigid_body_sliding_impact(angle_deg):
    """A glass fine sphere hits a wall at 75-80 degrees from the normal with the paper's law:
    7/2 mu (1 + e) < tan(angle), so it slides for the whole contact and the rigid-body result
    is v_t' = v_t - mu (1 + e) v_n, with e its own normal restitution.  With the total cap
    (|F_t| = mu F_n throughout) the tangential impulse is mu times the normal one at every step:
    within 1 % (measured to rounding).  The elastic cap adds the tangential
    dashpot while the spring builds up (|F_t| > mu F_n at the start of the contact): its
    tangential impulse is larger, v_t' 1.6-3.6 % below the rigid-body value here."""
    v = 0.5
    vn, vt = v * math.cos(math.radians(angle_deg)), v * math.sin(math.radians(angle_deg))
    out = {}
    for cap in ("total", "elastic"):
        c = ContactParams(tangential_cap=cap)
        res = simulate_impact([R1], RHO, [[vt, 0, -vn]], contact=c)
        e = res.velocities[0, 2] / vn
        assert 3.5 * c.mu * (1 + e) < math.tan(math.radians(angle_deg))       # gross sliding
        out[cap] = res.velocities[0, 0] / (vt - c.mu * (1 + e) * vn) - 1
    assert abs(out["total"]) < 0.01
    assert -0.05 < out["elastic"] < -0.01


def test_total_cap_bounds_the_force_and_agrees_with_the_elastic_cap_while_sticking():
    """Random contact states: with the total cap |F_t| <= mu F_n always; wherever the trial
    force k_t s + gamma_t v_t is below mu F_n, both caps give the same force and spring
    (bitwise), and so does the elastic spring force k_t s; wherever the elastic cap slides,
    its |F_t| = mu F_n too."""
    rng = np.random.default_rng(7)
    kn, kt, gn, gt, mu = 2000.0, 2000.0 * 2 / 7, 0.03, 0.02, 0.55
    n_stick = 0
    for _ in range(2000):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        delta = rng.uniform(0, 1e-4)
        vc = rng.normal(scale=0.1, size=3)
        s = rng.normal(scale=3e-5, size=3)
        args = (*n, delta, *vc, *s, kn, kt, gn, gt, mu)
        tot = np.array(contact_force(*args, 1.0, 1e-6))
        ela = np.array(contact_force(*args, 0.0, 1e-6))
        fn = tot[0]
        assert np.linalg.norm(tot[1:4]) <= mu * fn * (1 + 1e-12) + 1e-300
        spring = -kt * np.array(contact_force(*(*n, delta, *vc, *s, kn, kt, gn, gt, 1e9), 0.0, 1e-6)[4:])
        trial = spring - gt * (vc - (vc @ n) * n)
        if max(np.linalg.norm(trial), np.linalg.norm(spring)) < 0.999 * mu * fn:
            n_stick += 1
            np.testing.assert_array_equal(tot, ela)
        if fn > 0 and np.linalg.norm(-kt * np.array(ela[4:])) >= mu * fn * (1 - 1e-12):
            assert np.linalg.norm(ela[1:4]) == pytest.approx(mu * fn, rel=1e-9)
    assert n_stick > 100                       # both branches were exercised


# ---------------------------------------------------------------- wall contact parameters
def sliding_on_floor(wall_mu, u0=0.1):
    stiff = ContactParams(kn=2.0e5, kt=2.0e5 * 2 / 7, gamma_n=0.03, gamma_t=0.02, mu=0.55)
    z = R1 - M1 * G / stiff.kn
    return System([[0, 0, z]], [R1], [RHO], velocities=[[u0, 0, 0]], contact=stiff,
                  wall_contact=ContactParams(kn=2.0e5, kt=2.0e5 * 2 / 7, gamma_n=0.03, gamma_t=0.02, mu=wall_mu),
                  walls=[Plane((0, 0, 0), (0, 0, 1))])


def test_wall_friction_sets_the_slide_to_roll_time():
    """A sphere launched sliding on a floor decelerates at mu_w g (the wall's friction, not the
    grains' 0.55) and rolls from t_s = 2 u0 / (7 mu_w g); with mu_w = 0 it slides on at u0
    without spinning."""
    u0, mu_w = 0.1, 0.2
    sim = sliding_on_floor(mu_w, u0)
    ts = 2 * u0 / (7 * mu_w * G)
    sim.step(int(round(0.5 * ts / sim.dt)))
    assert sim.velocities[0, 0] == pytest.approx(u0 - mu_w * G * sim.time, rel=1e-3)
    sim.step(int(round(ts / sim.dt)))
    assert sim.velocities[0, 0] == pytest.approx(5 / 7 * u0, rel=3e-3)
    smooth = sliding_on_floor(0.0, u0)
    smooth.step(2000)
    assert smooth.velocities[0, 0] == u0
    assert np.all(smooth.angular_velocities == 0)


def test_contact_laws_of_the_spec_readings():
    """'contact': the spec's values act per contact, walls take them unless given.
    'yade_series': material values combined as YADE does, x1 x2 / (x1 + x2) and min(mu):
    the paper's k_n = 2000 N/m, gamma_n = 0.03 N s/m give 1000 N/m and 0.015 N s/m between
    grains; a wall of k_n = 6000 N/m and mu_w = 0.3 gives 1500 N/m and 0.3 against it."""
    pair, wall = contact_laws(load_spec({"n_particles": 5000, "wall_contact": {"mu": 0.0}}).values)
    assert pair == ContactParams() and wall == ContactParams(mu=0.0)
    spec = load_spec({"n_particles": 5000, "contact_reading": "yade_series", "wall_contact": {"kn": 6000.0, "mu": 0.3}})
    pair, wall = contact_laws(spec.values)
    assert (pair.kn, pair.kt, pair.gamma_n, pair.gamma_t, pair.mu) == pytest.approx((1000.0, 2000 / 7, 0.015, 0.01, 0.55))
    assert (wall.kn, wall.mu) == pytest.approx((1500.0, 0.3))
    assert wall.gamma_n == pytest.approx(0.015)
    # the halved stiffness lengthens the contact time, so the spec's time step grows by sqrt(2)
    base = load_spec({"n_particles": 5000})
    yade = load_spec({"n_particles": 5000, "contact_reading": "yade_series"})
    ratio = yade.derived["dt_s"] / base.derived["dt_s"]
    assert 1.40 < ratio < 1.43          # sqrt(2) = 1.414 up to the damping term of t_c
    assert load_spec({"n_particles": 5000, "tangential_cap": "total"}).derived["contact_pair"]["tangential_cap"] == "total"


@pytest.mark.parametrize("bad, words", [
    ({"contact_reading": "series"}, "'contact_reading'"),
    ({"tangential_cap": "both"}, "'tangential_cap'"),
    ({"fill": {"protocol": "tapped"}}, "'fill.protocol'"),
    ({"polydispersity": 0.3}, "'polydispersity'"),
    ({"wall_contact": {"mu": -0.1}}, "'wall_contact.mu'"),
    ({"wall_contact": {"kn": 0.0}}, "'wall_contact.kn'"),
    ({"discharge": {"reinsertion": "no"}}, "'discharge.reinsertion'"),
    ({"discharge": {"drain_min_height": -1.0}}, "'discharge.drain_min_height'"),
    ({"discharge": {"reinsertion": False, "drain_min_height": 0.5}}, "'discharge.drain_min_height' = 0.5 m is not below"),
    ({"fill": {"layers": 0}}, "'fill.layers' = 0 must be >= 1"),
    ({"fill": {"layers": 2.5}}, "'fill.layers' = 2.5 must be an integer"),
    ({"fill": {"dt_fraction": 0.2}}, "'fill.dt_fraction' = 0.2 is above the safe limit"),
    ({"fill": {"dt_fraction": 0.0}}, "'fill.dt_fraction' = 0.0 must be > 0"),
    ({"discharge": {"skin_fraction": 0.0}}, "'discharge.skin_fraction' = 0.0 must be > 0"),
    ({"discharge": {"skin_fraction": 1.5}}, "'discharge.skin_fraction' = 1.5 must be <= 1"),
])
def test_bad_option_values_are_refused_by_name(bad, words):
    with pytest.raises(SpecError, match=words):
        load_spec({"n_particles": 5000, **bad})


def test_set_contact_refuses_a_law_too_stiff_for_the_time_step():
    sim = System([[0, 0, 0.01], [0, 0, 0.02]], [R1, R1], [RHO], dt_fraction=0.05)
    with pytest.raises(ValueError, match="safe limit"):
        sim.set_contact(ContactParams(kn=2000.0 * 16))
    sim.set_contact(ContactParams(mu=0.0))
    assert sim.contact.mu == 0.0 and sim.wall_contact.mu == 0.55


# ---------------------------------------------------------------- fills
SMALL_FILL = {"case": "A", "chi_f": 0.5, "orifice_radius": 0.006, "silo_radius": 0.013, "fill_height": 0.02, "seed": 2}


@pytest.fixture(scope="module")
def fills():
    return {p: make_fill(load_spec({**SMALL_FILL, "fill": {"protocol": p}})) for p in ("loose", "dense")}


def test_dense_fill_packs_closer_and_keeps_the_friction(fills):
    """Settling without friction packs a glass mixture closer than the loose protocol (the
    probe slab of this small, 26 mm wide silo: 0.58 loose, above 0.61 dense, measured); the
    fill ends at rest with the spec's friction back on, and the grain count and species are
    those of the spec."""
    loose, dense = fills["loose"], fills["dense"]
    assert dense.bulk_volume_fraction >= 0.61
    assert dense.bulk_volume_fraction > loose.bulk_volume_fraction + 0.02
    assert dense.system.contact.mu == 0.55 and dense.system.wall_contact.mu == 0.55
    spec = load_spec({**SMALL_FILL, "fill": {"protocol": "dense"}})
    assert dense.system.n_particles == spec.derived["n_particles"]
    assert int(np.sum(dense.species == 0)) == spec.derived["n_fine"]
    sim = dense.system
    ke_limit = spec["fill"]["ke_threshold"] * sim.masses.mean() * G * sim.radii.mean()
    assert sim.kinetic_energy() / sim.n_particles < ke_limit            # at rest (the fill's own criterion)
    assert dense.height < loose.height                                    # same grains, denser


def test_fill_steps_at_its_own_time_step_and_the_discharge_at_the_runs(fills):
    """fill.dt_fraction = 0.04: the pour and settling step at 0.04 t_c, the discharge from its
    first step at dt_fraction (0.02 t_c); the fill ends at rest by its own criterion with
    every grain in, as the default fill does."""
    from silodem.discharge import Discharge
    spec = load_spec({**SMALL_FILL, "fill": {"dt_fraction": 0.04}})
    tc = spec.derived["contact_time_lightest_pair_s"]
    fill = make_fill(spec)
    assert fill.system.dt == pytest.approx(0.04 * tc, rel=1e-12)
    assert fills["loose"].system.dt == pytest.approx(0.02 * tc, rel=1e-12)
    assert fill.system.n_particles == spec.derived["n_particles"]
    sim = fill.system
    ke_limit = spec["fill"]["ke_threshold"] * sim.masses.mean() * G * sim.radii.mean()
    assert sim.kinetic_energy() / sim.n_particles < ke_limit
    disc = Discharge(spec, fill)
    t0, steps0 = disc.sim.time, disc.sim.steps
    disc.run_chunk()
    assert disc.sim.steps > steps0
    assert disc.sim.time - t0 == pytest.approx((disc.sim.steps - steps0) * 0.02 * tc, rel=1e-9)


def test_discharge_skin_sets_the_verlet_skin_and_keeps_the_forces(fills):
    """discharge.skin_fraction = 0.1: the discharge's Verlet skin is 0.1 r_min (the fill's
    0.2 r_min without it), its list holds fewer pairs but every contact, the forces at the
    opening are those with the fill's skin (to rounding: the rebuild reorders the grains, and
    so the order of the sums), and the discharge steps on (a contact missed by the list would
    stop it: lost history)."""
    import copy

    from silodem.discharge import Discharge
    runs = {}
    for frac in (None, 0.1):
        spec = load_spec({**SMALL_FILL, "fill": {"protocol": "loose"}, "discharge": {"skin_fraction": frac}})
        runs[frac] = Discharge(spec, copy.deepcopy(fills["loose"]))
    r_min = float(fills["loose"].system.radii.min())
    assert runs[None].sim.skin == pytest.approx(0.2 * r_min, rel=1e-12)
    assert runs[0.1].sim.skin == pytest.approx(0.1 * r_min, rel=1e-12)
    assert len(runs[0.1].sim.verlet_pairs()) < len(runs[None].sim.verlet_pairs())
    touching = {k: sorted(zip(d.sim.contacts()["i"], d.sim.contacts()["j"])) for k, d in runs.items()}
    assert touching[0.1] == touching[None] and len(touching[None]) > 100
    f_ref = runs[None].sim.forces
    assert np.allclose(runs[0.1].sim.forces, f_ref, rtol=1e-9, atol=1e-12 * np.abs(f_ref).max())
    for d in runs.values():
        d.run_chunk()
    assert runs[0.1].sim.steps == runs[None].sim.steps > fills["loose"].system.steps
    with pytest.raises(ValueError, match="skin=0.0"):
        runs[0.1].sim.set_skin(0.0)


def test_layered_fill_pours_each_layer_above_the_grains_in_and_packs_as_the_one_shot_fill(fills, monkeypatch):
    """fill.layers = 4: the grains come in a layer at a time, each layer wholly above every
    grain already in and falling at the fill's speed cap, with the whole fill's time step; at
    the end every grain of the spec is in, at rest by the fill's own criterion, within the
    cap's overlap bound, and the packing is close to the one-shot fill's (probe slab within
    0.03, height within 5 %).  In this short column the one-shot fill's lowest grains land
    slower than the cap and every layered grain at it, so the layered slab packs a little
    closer: +0.0005 to +0.020 over seeds 2-5 (measured); in the paper's tall columns both
    land at the cap (+0.004 at 19,000 grains, 0.26 m, layers at fixed times)."""
    from silodem import filling

    spec = load_spec({**SMALL_FILL, "fill": {"layers": 4}})
    real, added = System.add_particles, []

    def spy(sim, positions, radii, densities, velocity=(0.0, 0.0, 0.0)):
        top_in = float(np.max(sim.positions[:, 2] + sim.radii))
        low_new = float(np.min(np.asarray(positions)[:, 2] - radii))
        added.append((len(radii), sim.n_particles, top_in, low_new, velocity))
        return real(sim, positions, radii, densities, velocity)

    monkeypatch.setattr(System, "add_particles", spy)
    layered = filling.make_fill(spec)
    n = spec.derived["n_particles"]
    assert len(added) == 3
    assert [a[1] for a in added] == [n - sum(a[0] for a in added[k:]) for k in range(3)]
    v_cap = filling.fill_speed_cap(spec.values, float(layered.system.masses.max()))
    for _, _, top_in, low_new, velocity in added:
        assert low_new >= top_in                                          # above every grain in
        assert velocity == (0.0, 0.0, -v_cap)
    sim, loose = layered.system, fills["loose"]
    assert sim.n_particles == n and sim.dt == loose.system.dt and sim.skin == loose.system.skin
    np.testing.assert_array_equal(layered.species, loose.species)      # same grains, same order
    z, r = sim.positions[:, 2], sim.radii
    assert np.all(z - r > -1e-4) and np.all(np.hypot(*sim.positions[:, :2].T) + r < spec["silo_radius"] + 1e-4)
    ke_limit = spec["fill"]["ke_threshold"] * sim.masses.mean() * G * sim.radii.mean()
    assert sim.kinetic_energy() / n < ke_limit
    assert sim.max_overlap() < spec["fill"]["max_impact_overlap"] * spec["r_fine"]
    assert layered.bulk_volume_fraction == pytest.approx(loose.bulk_volume_fraction, abs=0.03)
    assert layered.height == pytest.approx(loose.height, rel=0.05)


def _stacked_pair_on_a_floor(extra=None):
    """A sphere resting on another at 10 degrees off the vertical, on a frictional floor: the
    pair's tangential spring holds the tilt; ``extra``: spheres added far away after 2000
    steps."""
    a = math.radians(10)
    sim = System([[0, 0, R1], [2 * R1 * math.sin(a), 0, R1 + 2 * R1 * math.cos(a)]], [R1, R1], [RHO],
                 walls=[Plane((0, 0, 0), (0, 0, 1))], gravity=(0, 0, -G))
    sim.step(2000)
    if extra is not None:
        new = sim.add_particles(extra, [R1] * len(extra), RHO, (0.0, 0.0, -0.5))
        assert new.tolist() == [2, 3]
    sim.step(2000)
    return sim


def test_added_particles_fall_from_their_velocity_and_the_contact_history_is_kept():
    """add_particles: the new spheres fall freely from the given velocity (exact for velocity
    Verlet under a constant force), and the spheres already in move on exactly as if nothing
    had been added: the pair's loaded tangential spring survives the neighbour rebuild (with
    the old pair list dropped, the rebuild reports the history lost)."""
    far = [[0.05, 0, 0.2], [-0.05, 0, 0.3]]
    plain, grown = _stacked_pair_on_a_floor(), _stacked_pair_on_a_floor(far)
    assert plain.contacts()["i"].size == 1                               # still stacked
    assert grown.n_particles == 4 and grown.masses[2] == pytest.approx(M1, rel=1e-12)
    t = 2000 * grown.dt
    np.testing.assert_allclose(grown.positions[2:, 2], np.array([0.2, 0.3]) - 0.5 * t - 0.5 * G * t**2, rtol=1e-9)
    np.testing.assert_allclose(grown.positions[:2], plain.positions, rtol=0, atol=1e-15)
    np.testing.assert_allclose(grown.velocities[:2], plain.velocities, rtol=0, atol=1e-12)


def test_adding_a_particle_too_light_for_the_time_step_is_refused():
    """A time step at the safe limit for a pair of glass spheres is above it for a pair with
    a sphere of 0.7 R1 (a shorter contact time): refused, nothing added; another sphere of
    R1 is taken."""
    from silodem.params import MAX_DT_FRACTION

    sim = System([[0, 0, 0.01], [0, 0, 0.02]], [R1, R1], [RHO], dt_fraction=MAX_DT_FRACTION)
    with pytest.raises(ValueError, match="safe limit .* of the particles added"):
        sim.add_particles([[0, 0, 0.05]], [0.7 * R1], RHO)
    assert sim.n_particles == 2
    sim.add_particles([[0, 0, 0.05]], [R1], RHO)
    assert sim.n_particles == 3


def test_polydisperse_fill_and_crossing_log(tmp_path):
    """Radii uniform within +-5 % of each species' radius (both ends reached, mean at the
    nominal value), and every logged crossing carries its grain's own radius and mass."""
    spec = load_spec({**SMALL_FILL, "polydispersity": 0.05, "orifice_radius": 0.005,
                      "discharge": {"steady_crossings": 60, "transient_mass_fraction": 0.02}})
    out, fill_path = tmp_path / "poly.nc", tmp_path / "poly.fill"
    f = runner.fill(spec, fill_path)
    runner.run(spec, out, fill_path=fill_path)
    with xr.open_dataset(out) as ds:
        r, m, sp = ds.radius.values, ds.mass.values, ds.species.values
        assert ds.attrs["status"] == "completed"
    np.testing.assert_allclose(m, 4 / 3 * math.pi * r**3 * RHO, rtol=1e-12)
    radii = f.system.radii
    for s, nominal in ((0, 1.0e-3), (1, 1.5e-3)):
        for rs in (r[sp == s], radii[f.species == s]):                   # the crossings', the fill's
            assert rs.min() >= 0.95 * nominal * (1 - 1e-12) and rs.max() <= 1.05 * nominal * (1 + 1e-12)
            assert np.ptp(rs) > 0                                        # not all at the nominal radius
        rs = radii[f.species == s]
        assert rs.max() - rs.min() > 0.09 * nominal                     # both ends reached (n > 200)
        assert rs.mean() == pytest.approx(nominal, rel=0.01)            # uniform: 0.05/sqrt(3 n) < 0.2 %


# ---------------------------------------------------------------- draining column
def test_discharge_without_reinsertion_drains_and_conserves_mass(tiny_fill_file, tmp_path):
    """With reinsertion off, every grain that falls below the plate is parked immobile out of
    reach: none is reinserted, the net crossed mass equals the parked plus the in-flight mass,
    the free surface falls as the mass leaves (pi R_S^2 phi_fill rho dh = dm), and the run
    stops once the surface is below drain_min_height (TINY's 14 mm fill, drained to 9 mm
    through a 6 mm orifice)."""
    spec = load_spec({**TINY, "orifice_radius": 0.006,
                      "discharge": {"reinsertion": False, "steady_crossings": 100000, "transient_mass_fraction": 0.02,
                                    "drain_min_height": 0.009}})
    out = tmp_path / "drain.nc"
    runner.run(spec, out, fill_path=tiny_fill_file)
    with xr.open_dataset(out) as ds:
        a = ds.attrs
        assert a["status"] == "drained" and a["reinserted"] == 0 and a["drained"] > 0
        signed = np.where(ds.direction.values < 0, ds.mass.values, -ds.mass.values).sum()
        assert signed == pytest.approx(a["drained_mass_kg"] + a["in_flight_mass_kg"], rel=1e-12)
        h = ds.surface_height.values
        assert a["surface_height_end_m"] < 0.009 < h[0]
        assert a["surface_height_end_m"] > 0.009 - 2 * 1.5e-3      # stopped within a chunk of crossing it
        # surface drop against the mass that left (fill-equivalent height, so exact up to in-flight grains)
        drop = (h[0] - h[-1]) * math.pi * spec["silo_radius"] ** 2 * a["fill_volume_fraction"] * RHO
        assert drop == pytest.approx(signed, rel=0.05)
    assert np.all(np.diff(h[::10]) <= 1e-4)          # the column only falls (within a grain's jitter)


def test_unknown_tangential_cap_is_refused_by_the_engine():
    with pytest.raises(ValueError, match=r"tangential_cap='both': allowed are \['elastic', 'total'\]"):
        ContactParams(tangential_cap="both")
