"""The helpers of the silo protocol that phi_B, v_S and the reinsertion height rest on: the
exact sphere-slab volume of the bulk probe, the settled and the fill-equivalent free-surface
heights, the speed cap of the fill, the random non-overlapping placement, and reinsertion
(free spots, inside the silo, one to two coarse radii above the surface, at rest, species and
mass kept).  Small systems built directly, no settling."""
import copy
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial import cKDTree

from silodem import ContactParams, Cylinder, OrificePlate, System
from silodem.insertion import random_fill
from silodem.discharge import Discharge
from silodem.filling import Fill, fill_speed_cap
from silodem.silo import COARSE, FINE, slab_probe, surface_height
from silodem.spec import load_spec


def test_slab_probe_counts_each_sphere_with_its_exact_volume_inside():
    """phi of the slab is the sum of the sphere volumes inside it (the integral of the cross
    sections pi (r^2 - (z - z_i)^2) over the slab) over the slab volume, for spheres inside,
    cut by one face, by both faces and outside; v_S is their volume-weighted downward speed."""
    rs, lo, hi = 0.02, 0.010, 0.013
    z = np.array([0.0115, 0.0098, 0.0131, 0.0115, 0.020, 0.0103])
    r = np.array([1.0e-3, 1.5e-3, 1.0e-3, 2.5e-3, 1.0e-3, 0.5e-3])    # the 4th spans both faces
    pos = np.vstack([np.zeros_like(z), np.zeros_like(z), z])
    vel = np.vstack([np.zeros_like(z), np.zeros_like(z), -np.linspace(0.01, 0.06, z.size)])

    def inside(zc, rc):
        a, b = max(lo, zc - rc), min(hi, zc + rc)
        return quad(lambda s: math.pi * (rc**2 - (s - zc) ** 2), a, b)[0] if b > a else 0.0

    v_in = np.array([inside(zc, rc) for zc, rc in zip(z, r)])
    assert v_in[0] == pytest.approx(4 / 3 * math.pi * r[0] ** 3, rel=1e-12) and v_in[4] == 0
    phi, v_s = slab_probe(pos, vel, r, lo, hi, rs)
    assert phi == pytest.approx(v_in.sum() / (math.pi * rs**2 * (hi - lo)), rel=1e-10)
    assert v_s == pytest.approx(-(v_in * vel[2]).sum() / v_in.sum(), rel=1e-10)
    # stacked slabs add up to the whole volume of every sphere
    edges = np.linspace(0.0, 0.03, 7)
    total = sum(slab_probe(pos, vel, r, a, b, rs)[0] * math.pi * rs**2 * (b - a) for a, b in zip(edges, edges[1:]))
    assert total == pytest.approx(np.sum(4 / 3 * math.pi * r**3), rel=1e-12)


def test_random_fill_places_every_sphere_inside_without_overlap():
    """random_fill: 3000 spheres of radius ratio 1.5 at volume fraction 0.3 (of the volume the
    centres can reach, as the fill uses it) in a cylinder, no
    pair overlapping, every sphere inside the wall and between the bottom and the top; a
    volume too small for the spheres is an error, not an endless loop."""
    rng = np.random.default_rng(8)
    radii = np.where(rng.random(3000) < 0.5, 1.0e-3, 1.5e-3)
    rs = 0.015
    z_top = np.sum(4 / 3 * math.pi * radii**3) / (0.3 * math.pi * (rs - 1.5e-3) ** 2) + 3e-3   # as make_fill
    pos = random_fill(radii, rs, z_top, rng)
    pairs = cKDTree(pos).query_pairs(2 * radii.max(), output_type="ndarray")
    gap = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1) - radii[pairs].sum(axis=1)
    assert pairs.size and gap.min() >= 0
    assert np.all(np.hypot(pos[:, 0], pos[:, 1]) + radii <= rs)
    assert np.all(pos[:, 2] - radii >= 0) and np.all(pos[:, 2] + radii <= z_top + 1e-12)
    with pytest.raises(RuntimeError, match="could place only"):
        random_fill(np.full(200, 1e-3), 3e-3, 5e-3, rng, batch=2000)


def test_settled_surface_height_is_the_98th_percentile_above_the_plate():
    """surface_height ignores grains below the plate (falling out) and is 0 without grains."""
    z = np.concatenate([np.linspace(0.001, 0.1, 100), [-0.02, -0.03]])
    assert surface_height(z) == pytest.approx(np.percentile(np.linspace(0.001, 0.1, 100), 98), rel=1e-12)
    assert surface_height(np.array([-0.01])) == 0.0


def test_fill_speed_cap_bounds_the_impact_overlap():
    """Case B: the cap max_impact_overlap r_f / sqrt(m_heavy / k_n) keeps the overlap of the
    hardest impact of the fill (a coarse grain landing on a fine one resting on the floor, and
    a coarse grain on the floor itself) below max_impact_overlap x r_f; at twice the cap it
    exceeds it (the bound is not loose by more than that)."""
    spec = load_spec({"case": "B", "chi_f": 0.5, "fill_height": 0.4, "silo_radius": 0.2, "orifice_radius": 0.075})
    v = spec.values
    c = ContactParams(**v["contact"])
    r_f, r_c = v["r_fine"], v["r_coarse"]
    m_heavy = 4 / 3 * math.pi * r_c**3 * v["density"]
    cap = fill_speed_cap(v, m_heavy)
    assert cap == pytest.approx(v["fill"]["max_impact_overlap"] * r_f / math.sqrt(m_heavy / c.kn), rel=1e-12)

    def peak_overlap(speed):
        gap = 1e-6
        sim = System([[0, 0, r_f], [0, 0, 2 * r_f + r_c + gap]], [r_f, r_c], v["density"],
                     velocities=[[0, 0, 0], [0, 0, -speed]], contact=c, gravity=(0, 0, 0),
                     walls=[OrificePlate(orifice_radius=0.0)], dt_fraction=0.01)
        floor = System([[0, 0, r_c + gap]], [r_c], v["density"], velocities=[[0, 0, -speed]], contact=c,
                       gravity=(0, 0, 0), walls=[OrificePlate(orifice_radius=0.0)], dt_fraction=0.01)
        peak = 0.0
        for _ in range(int(4 * math.pi * math.sqrt(m_heavy / c.kn) / sim.dt / 20)):
            sim.step(20)
            floor.step(20)
            peak = max(peak, sim.max_overlap(), floor.max_overlap())
        return peak

    limit = v["fill"]["max_impact_overlap"] * r_f
    assert peak_overlap(cap) <= limit
    assert peak_overlap(2 * cap) > limit


def loose_fill(spec):
    """A Fill of spec's grains on a loose random placement (no settling) in the closed silo."""
    v, d = spec.values, spec.derived
    rng = np.random.default_rng(1)
    species = np.array([FINE] * d["n_fine"] + [COARSE] * d["n_coarse"], dtype=np.int8)
    rng.shuffle(species)
    radii = np.where(species == FINE, v["r_fine"], v["r_coarse"])
    z_top = np.sum(4 / 3 * math.pi * radii**3) / (0.3 * math.pi * (v["silo_radius"] - v["r_coarse"]) ** 2) \
        + 2 * v["r_coarse"]
    pos = random_fill(radii, v["silo_radius"], z_top, rng)
    sim = System(pos, radii, v["density"], contact=ContactParams(**v["contact"]),
                 walls=[Cylinder(v["silo_radius"]), OrificePlate(orifice_radius=0.0)])
    return Fill(spec, sim, species, 0.0, 0.0, spec["fill"]["insert_packing_fraction"])


# grains reinserted at once: a band one coarse radius thick over the 12 mm silo holds about
# 15 coarse grains side by side; more would have to go higher (the protocol's fallback)
N_OUT = 10


@pytest.fixture
def discharge():
    spec = load_spec({"case": "A", "chi_f": 0.5, "n_particles": 600, "orifice_radius": 5e-3,
                      "silo_radius": 12e-3, "seed": 5})
    return Discharge(spec, loose_fill(spec))


def test_a_run_measures_its_fills_bulk_volume_fraction_in_its_own_slab():
    """A fill records its bulk volume fraction in its spec's probe slab; a run from it measures
    it again in the run's slab (probes are not part of the fill's digest), and in the same slab
    gets the fill's number exactly."""
    base = {"case": "A", "chi_f": 0.5, "n_particles": 600, "orifice_radius": 5e-3, "silo_radius": 12e-3, "seed": 5}
    spec, other = load_spec(base), load_spec({**base, "probes": {"slab": [0.1, 0.3]}})
    fill = loose_fill(spec)
    assert Discharge(spec, fill).fill_bulk_volume_fraction == fill.bulk_volume_fraction
    fill = loose_fill(spec)
    a = fill.system.internal_arrays()
    lower = slab_probe(a["position"], a["velocity"], a["radius"], 0.1 * fill.height, 0.3 * fill.height,
                       base["silo_radius"])[0]
    measured = Discharge(other, fill).fill_bulk_volume_fraction
    assert measured == pytest.approx(lower, rel=1e-12) and abs(measured - fill.bulk_volume_fraction) > 1e-3


def test_fill_equivalent_surface_follows_the_volume_above_the_plate(discharge):
    """At the opening the fill-equivalent surface V(z > 0) / (phi_fill pi R_S^2) is the fill
    height; grains moved below the plate lower it by their volume / (phi_fill pi R_S^2)."""
    disc = discharge
    assert disc.surface() == pytest.approx(disc.fill_height, rel=1e-12)
    sim = disc.sim
    ids = np.argsort(sim.positions[:, 2])[-20:]              # the top 20 grains fall out
    r = sim.radii[ids]
    new = np.column_stack([np.zeros(20), np.zeros(20), -0.05 - 4e-3 * np.arange(20)])
    sim.move_particles(ids, new)
    drop = np.sum(4 / 3 * math.pi * r**3) / (disc.fill_volume_fraction * math.pi * disc.v["silo_radius"] ** 2)
    assert disc.surface() == pytest.approx(disc.fill_height - drop, rel=1e-12)


def test_reinsertion_puts_grains_at_rest_on_free_spots_above_the_surface(discharge):
    """Grains below z = -reinsert_depth are put back inside the silo, one to two coarse radii
    above the fill-equivalent surface, overlapping nothing (nor each other), at rest, with
    their species and mass; the count and mass of the reinsertions are recorded."""
    disc = discharge
    sim = disc.sim
    ids = np.argsort(sim.positions[:, 2])[-N_OUT:]        # the surface sinks as if they had flowed out
    depth = disc.v["discharge"]["reinsert_depth"]
    below = np.column_stack([np.zeros(N_OUT), np.zeros(N_OUT), -depth - 1e-3 - 4e-3 * np.arange(N_OUT)])
    sim.move_particles(ids, below)
    sim.add_velocities(ids, np.tile([0.1, 0.0, -1.0], (N_OUT, 1)))
    species, masses = disc.species.copy(), sim.masses.copy()
    base = disc.surface()
    disc._reinsert()
    pos, rad, rc = sim.positions, sim.radii, disc.v["r_coarse"]
    assert np.all(pos[ids, 2] >= base + rc) and np.all(pos[ids, 2] <= base + 2 * rc)
    assert np.all(np.hypot(pos[ids, 0], pos[ids, 1]) + rad[ids] <= disc.v["silo_radius"])
    dist = np.linalg.norm(pos[ids][:, None, :] - pos[None, :, :], axis=2)
    dist[np.arange(N_OUT), ids] = np.inf                            # a grain and itself
    assert np.all(dist >= rad[ids][:, None] + rad[None, :])
    assert np.all(sim.velocities[ids] == 0) and np.all(sim.angular_velocities[ids] == 0)
    np.testing.assert_array_equal(disc.species, species)
    np.testing.assert_array_equal(sim.masses, masses)
    assert disc.reinserted == N_OUT and disc.reinserted_mass == pytest.approx(masses[ids].sum(), rel=1e-12)
    assert np.all(pos[np.setdiff1d(np.arange(sim.n_particles), ids), 2] > -depth)   # nothing else moved below


def test_reinsertion_takes_the_first_drawn_spot_free_of_every_grain(discharge):
    """Each reinserted grain goes to the first of its drawn candidate spots (batches of 64, the
    band raised by 2 r_c after a batch with none free) that overlaps no grain at all, those
    placed before it included: searching only the grains near the band finds the same spots."""
    disc = discharge
    sim = disc.sim
    ids = np.argsort(sim.positions[:, 2])[-N_OUT:]
    depth = disc.v["discharge"]["reinsert_depth"]
    sim.move_particles(ids, np.column_stack([np.zeros(N_OUT), np.zeros(N_OUT), -depth - 1e-3 - 4e-3 * np.arange(N_OUT)]))
    twin = copy.deepcopy(disc)                              # draws the same candidates
    a = sim.internal_arrays()
    slots = np.flatnonzero(a["position"][2] < -depth)
    pos, rad = sim.positions.copy(), sim.radii
    grains = a["particle"][slots]
    pos[grains] = 1e30
    rs, rc, base = disc.v["silo_radius"], disc.v["r_coarse"], disc.surface()
    want = []
    for g in grains:
        band = 0.0
        while True:
            cand = twin._candidates(64, rs - rad[g], base + rc + band, base + 2 * rc + band)
            d2 = np.sum((cand[:, None, :] - pos[None, :, :]) ** 2, axis=2)
            free = np.flatnonzero(np.all(d2 >= (rad[g] + rad[None, :]) ** 2, axis=1))
            if free.size:
                break
            band += 2 * rc
        pos[g] = cand[free[0]]
        want.append(cand[free[0]])
    disc._reinsert()
    np.testing.assert_array_equal(sim.positions[grains], np.array(want))
