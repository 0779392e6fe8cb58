"""The Verlet list and the contact list against an O(N^2) brute-force reference.

``System.verlet_pairs()`` must hold exactly the pairs i < j whose centres are closer than
r_i + r_j + skin (at the last rebuild; checked here right after construction), and
``System.contacts()`` exactly the pairs closer than r_i + r_j, with overlap r_i + r_j - d.
Configurations are random (fixed seeds), bidisperse (size ratio 2.5) or continuous, dense
(random sequential insertion to a volume fraction of 0.3) or dilute (0.02), in a box, in a
cylinder, and pressed against the walls.
"""
import copy
import math

import numba
import numpy as np
import pytest

import silodem

R_SMALL, R_LARGE = 1.0e-3, 2.5e-3          # size ratio 2.5
RHO = 2500.0
NO_GRAVITY = (0.0, 0.0, 0.0)


# ---------------------------------------------------------------------------- configurations
@numba.njit(cache=False)
def _rsa_kernel(rad, pos, k, u, shape, a, b, zlo):
    """Place spheres rad[k:] one after the other at the uniform draws u, rejecting overlaps.

    shape 0: box [0, a]^2 x [zlo, zlo + b]; shape 1: cylinder of radius a, z in [zlo, zlo + b]
    (spheres stay inside).  Returns (number placed, number of draws used).
    """
    used = 0
    n = rad.size
    while k < n and used < u.shape[0]:
        r = rad[k]
        if shape == 0:
            x = r + u[used, 0] * (a - 2.0 * r)
            y = r + u[used, 1] * (a - 2.0 * r)
        else:
            rho = (a - r) * math.sqrt(u[used, 0])
            th = 2.0 * math.pi * u[used, 1]
            x = rho * math.cos(th)
            y = rho * math.sin(th)
        z = zlo + r + u[used, 2] * (b - 2.0 * r)
        used += 1
        ok = True
        for m in range(k):
            dx = pos[m, 0] - x
            dy = pos[m, 1] - y
            dz = pos[m, 2] - z
            c = rad[m] + r
            if dx * dx + dy * dy + dz * dz < c * c:
                ok = False
                break
        if ok:
            pos[k, 0] = x
            pos[k, 1] = y
            pos[k, 2] = z
            k += 1
    return k, used


def random_packing(rng, radii, shape, phi, radius=None):
    """Random sequential insertion (largest first) of ``radii`` without overlap.

    shape 'box': a cube [0, L]^3; 'cylinder': x^2 + y^2 < radius^2, z in [0, H].  The box side
    or the cylinder height is chosen so that the solid volume fraction is ``phi``.
    """
    vol = float(np.sum(4.0 / 3.0 * math.pi * radii**3)) / phi
    if shape == "box":
        code, a = 0, vol ** (1.0 / 3.0)
        b = a
    else:
        code, a = 1, radius
        b = vol / (math.pi * radius**2)
    order = np.argsort(-radii, kind="stable")
    rad = np.ascontiguousarray(radii[order])
    pos = np.zeros((rad.size, 3))
    k, draws = 0, 0
    while k < rad.size:
        if draws > 5_000_000:
            raise RuntimeError(f"random insertion stalled after {k} of {rad.size} spheres")
        k, used = _rsa_kernel(rad, pos, k, rng.random((100_000, 3)), code, a, b, 0.0)
        draws += used
    out = np.empty_like(pos)
    out[order] = pos
    return out


def draw_radii(rng, n, kind):
    """'bi': R_SMALL or R_LARGE with equal probability; 'cont': uniform in [R_SMALL, R_LARGE]."""
    if kind == "bi":
        return rng.choice([R_SMALL, R_LARGE], size=n)
    return rng.uniform(R_SMALL, R_LARGE, size=n)


# ---------------------------------------------------------------------------- brute force
def brute_pairs(pos, rad, extra):
    """All pairs i < j with |x_i - x_j|^2 < (r_i + r_j + extra)^2, as a set of tuples, and the
    corresponding squared distances (dict).  O(N^2) numpy, in row blocks."""
    n = len(rad)
    found = {}
    for lo in range(0, n, 256):
        hi = min(n, lo + 256)
        dx = pos[None, :, 0] - pos[lo:hi, None, 0]
        dy = pos[None, :, 1] - pos[lo:hi, None, 1]
        dz = pos[None, :, 2] - pos[lo:hi, None, 2]
        d2 = dx * dx + dy * dy + dz * dz
        cut = rad[lo:hi, None] + extra + rad[None, :]
        ii, jj = np.nonzero(d2 < cut * cut)
        ii = ii + lo
        keep = jj > ii
        for i, j, v in zip(ii[keep], jj[keep], d2[ii[keep] - lo, jj[keep]]):
            found[(int(i), int(j))] = float(v)
    return found


def as_set(pairs):
    return {(int(i), int(j)) for i, j in pairs}


def check_verlet_format(pairs, n):
    """(M, 2) integer array, 0 <= i < j < n, lexicographically sorted, no duplicates."""
    assert pairs.ndim == 2 and pairs.shape[1] == 2
    assert np.issubdtype(pairs.dtype, np.integer)
    if pairs.size == 0:
        return
    assert np.all(pairs[:, 0] < pairs[:, 1])
    assert pairs.min() >= 0 and pairs.max() < n
    key = pairs[:, 0].astype(np.int64) * n + pairs[:, 1]
    assert np.all(np.diff(key) > 0), "verlet_pairs() is not strictly sorted (or has duplicates)"


def assert_verlet_exact(sim, pos, rad):
    """The Verlet list of a freshly built System equals the brute-force pairs within the skin."""
    pairs = sim.verlet_pairs()
    check_verlet_format(pairs, len(rad))
    got = as_set(pairs)
    want = set(brute_pairs(pos, rad, sim.skin))
    missing, extra = want - got, got - want
    assert not missing and not extra, (
        f"{len(missing)} pairs missing (e.g. {sorted(missing)[:3]}), "
        f"{len(extra)} spurious (e.g. {sorted(extra)[:3]}) out of {len(want)}")
    return got


def static_system(pos, rad, walls=(), **kw):
    return silodem.System(positions=pos, radii=rad, densities=RHO, walls=walls,
                          gravity=NO_GRAVITY, **kw)


# ---------------------------------------------------------------------------- static lists
@pytest.mark.parametrize("kind", ["bi", "cont"])
@pytest.mark.parametrize("phi", [0.3, 0.02])
def test_verlet_box_matches_brute_force(kind, phi):
    """Box of 2000 random spheres (dense 0.3 or dilute 0.02, bidisperse or continuous):
    the Verlet list is exactly the brute-force set of pairs closer than r_i + r_j + skin."""
    rng = np.random.default_rng(1000 + int(phi * 100) + (kind == "cont"))
    rad = draw_radii(rng, 2000, kind)
    pos = random_packing(rng, rad, "box", phi)
    sim = static_system(pos, rad)
    got = assert_verlet_exact(sim, pos, rad)
    if phi > 0.1:
        assert len(got) > 500           # the dense case really tests many pairs


@pytest.mark.parametrize("kind", ["bi", "cont"])
def test_verlet_cylinder_with_walls_matches_brute_force(kind):
    """Dense random packing (0.3) in a Cylinder on a closed OrificePlate at z = 0, walls
    present: the Verlet list is exactly the brute-force set within r_i + r_j + skin."""
    rng = np.random.default_rng(2000 + (kind == "cont"))
    rad = draw_radii(rng, 1500, kind)
    radius = 20e-3
    pos = random_packing(rng, rad, "cylinder", 0.3, radius=radius)
    sim = static_system(pos, rad, walls=[silodem.Cylinder(radius), silodem.OrificePlate(0.0)])
    assert_verlet_exact(sim, pos, rad)


@pytest.mark.parametrize("skin_factor", [0.05, 1.0, 3.0])
def test_verlet_custom_skin(skin_factor):
    """An explicit skin (small, comparable to and larger than the radii) is honoured exactly."""
    rng = np.random.default_rng(3000)
    rad = draw_radii(rng, 1200, "bi")
    pos = random_packing(rng, rad, "box", 0.2)
    skin = skin_factor * R_SMALL
    sim = static_system(pos, rad, skin=skin)
    assert sim.skin == skin
    assert_verlet_exact(sim, pos, rad)


def test_verlet_near_walls():
    """Spheres crowded against the Cylinder surface and against an OrificePlate at z = 0
    (gaps from slightly overlapping to about a skin): the list is exact."""
    rng = np.random.default_rng(4000)
    radius = 20e-3
    walls = [silodem.Cylinder(radius), silodem.OrificePlate(orifice_radius=4e-3, z=0.0)]
    rad_all = draw_radii(rng, 6000, "cont")
    pos, rad = [], []
    for r in rad_all:
        gap = rng.uniform(-0.3 * r, 0.4 * R_SMALL)    # negative: overlapping the wall
        if rng.random() < 0.5:                        # against the cylinder
            rho = radius - r - gap
            th = rng.uniform(0, 2 * math.pi)
            p = (rho * math.cos(th), rho * math.sin(th), rng.uniform(r, 60e-3))
        else:                                         # on the solid part of the plate
            rho = math.sqrt(rng.uniform(4e-3 ** 2, (radius - r) ** 2))
            th = rng.uniform(0, 2 * math.pi)
            p = (rho * math.cos(th), rho * math.sin(th), r + gap)
        if pos:                                       # keep only non-overlapping spheres
            q = np.array(pos)
            if np.any(np.sum((q - p) ** 2, axis=1) < (np.array(rad) + r) ** 2):
                continue
        pos.append(p)
        rad.append(r)
    pos, rad = np.array(pos), np.array(rad)
    assert len(rad) > 400
    sim = static_system(pos, rad, walls=walls)
    assert sim.wall_contacts()["particle"].size > 20
    assert_verlet_exact(sim, pos, rad)


def test_verlet_cutoff_is_strict():
    """Pairs set a hair (1e-9 relative) inside / outside r_i + r_j + skin, along all axes and
    diagonals, are in / out of the list; touching and overlapping pairs are in."""
    skin = 0.2 * R_SMALL
    dirs = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, -1, 1), (-1, 2, 3)]
    pos, rad, inside, outside = [], [], set(), set()
    x0 = 0.0
    for d in dirs:
        u = np.array(d, float) / np.linalg.norm(d)
        for ra, rb in [(R_SMALL, R_SMALL), (R_SMALL, R_LARGE), (R_LARGE, R_LARGE)]:
            cut = ra + rb + skin
            for factor, bucket in [(1 - 1e-9, inside), (1 + 1e-9, outside),
                                   ((ra + rb) / cut, inside),          # touching
                                   (0.9 * (ra + rb) / cut, inside)]:   # overlapping
                c = np.array([x0, 0.0, 0.0])
                k = len(rad)
                pos += [c, c + factor * cut * u]
                rad += [ra, rb]
                bucket.add((k, k + 1))
                x0 += 20e-3                 # far from every other pair
    pos, rad = np.array(pos), np.array(rad)
    sim = static_system(pos, rad, skin=skin)
    got = as_set(sim.verlet_pairs())
    assert inside <= got
    assert not (outside & got)
    assert got == set(brute_pairs(pos, rad, skin))


def test_verlet_degenerate_layouts():
    """One sphere; all spheres in one plane (zero extent in z); on one line; and two dense
    clusters 50 m apart (the cell grid must coarsen): the list is still exact."""
    rng = np.random.default_rng(5000)
    sim = static_system([[0.0, 0.0, 0.0]], [R_SMALL])
    assert sim.verlet_pairs().shape == (0, 2)

    rad = draw_radii(rng, 400, "bi")
    grid = np.stack(np.meshgrid(np.arange(20), np.arange(20), indexing="ij"), -1).reshape(-1, 2)
    plane = np.zeros((400, 3))
    plane[:, :2] = grid * 2 * R_LARGE * 1.04 + rng.uniform(0, 0.5e-3, (400, 2))
    assert_verlet_exact(static_system(plane, rad), plane, rad)

    line = np.zeros((400, 3))
    line[:, 1] = np.arange(400) * 2 * R_LARGE * 1.02
    assert_verlet_exact(static_system(line, rad), line, rad)

    a = random_packing(rng, rad[:200], "box", 0.3)
    b = random_packing(rng, rad[200:], "box", 0.3) + np.array([50.0, -30.0, 20.0])
    two = np.concatenate([a, b])
    assert_verlet_exact(static_system(two, rad), two, rad)


# ---------------------------------------------------------------------------- after motion
def test_contacts_and_verlet_after_settling_motion():
    """1500 dense random spheres with random velocities fall and collide in a Cylinder on a
    closed OrificePlate(0) for 400 steps (several rebuilds): contacts() is exactly the
    brute-force set of pairs closer than r_i + r_j with overlap r_i + r_j - d, and the Verlet
    list contains every such pair and nothing farther than r_i + r_j + 2 skin."""
    rng = np.random.default_rng(6000)
    rad = draw_radii(rng, 1500, "bi")
    radius = 20e-3
    pos = random_packing(rng, rad, "cylinder", 0.3, radius=radius)
    vel = rng.normal(0.0, 0.5, size=pos.shape)
    sim = silodem.System(positions=pos, radii=rad, densities=RHO, velocities=vel,
                         walls=[silodem.Cylinder(radius), silodem.OrificePlate(0.0)])
    sim.step(400)
    assert sim.rebuilds > 2

    p, r = sim.positions, sim.radii
    np.testing.assert_array_equal(r, rad)
    touching = brute_pairs(p, r, 0.0)
    c = sim.contacts()
    got = list(zip(c["i"].tolist(), c["j"].tolist()))
    assert len(touching) > 50, "the test should produce many contacts"
    assert len(got) == len(set(got))
    assert set(got) == set(touching)
    i, j = c["i"], c["j"]
    want = np.array([r[a] + r[b] - math.sqrt(touching[(a, b)]) for a, b in got])
    scale = r[i] + r[j]
    # 1e-12 relative, plus a few ulps of r_i + r_j for overlaps that are themselves tiny
    assert np.all(np.abs(c["overlap"] - want) <= 1e-12 * np.abs(want) + 4 * np.finfo(float).eps * scale)
    assert np.all(c["overlap"] > 0)

    verlet = as_set(sim.verlet_pairs())
    check_verlet_format(sim.verlet_pairs(), len(r))
    assert set(touching) <= verlet
    assert verlet <= set(brute_pairs(p, r, 2.0 * sim.skin))


def brute_wall_contacts(sim):
    """Every (particle, wall, overlap) with a positive overlap, from every wall slot."""
    from silodem.walls import encode_walls, wall_contact
    wtype, wpar, owner = encode_walls(sim.walls)
    p, r = sim.positions, sim.radii
    found = {}
    for k in range(sim.n_particles):
        for t, par, w in zip(wtype, wpar, owner):
            delta = wall_contact(t, par, p[k, 0], p[k, 1], p[k, 2], r[k])[0]
            if delta > 0:
                found.setdefault((k, int(w)), []).append(delta)
    return found


def test_wall_lists_find_every_wall_contact():
    """Grains poured through an open orifice (cylinder, faces, rim): at every 10th of 300
    steps, wall_contacts() is exactly the brute-force set of positive overlaps over every
    wall slot, although only the slots within reach at the last rebuild are evaluated."""
    rng = np.random.default_rng(6100)
    rad = draw_radii(rng, 800, "bi")
    radius = 15e-3
    pos = random_packing(rng, rad, "cylinder", 0.3, radius=radius)
    vel = rng.normal(0.0, 0.3, size=pos.shape)
    sim = silodem.System(positions=pos, radii=rad, densities=RHO, velocities=vel,
                         walls=[silodem.Cylinder(radius), silodem.OrificePlate(6e-3, z=pos[:, 2].min() + 4e-3)])
    seen = set()
    for _ in range(30):
        sim.step(10)
        want = brute_wall_contacts(sim)
        got = sim.wall_contacts()
        pairs = list(zip(got["particle"].tolist(), got["wall"].tolist()))
        got_map = {}
        for key, d in zip(pairs, got["overlap"].tolist()):
            got_map.setdefault(key, []).append(d)
        assert set(got_map) == set(want)
        for key, d in want.items():
            np.testing.assert_allclose(sorted(got_map[key]), sorted(d), rtol=1e-12)
        seen |= {w for _, w in want}
    assert sim.rebuilds > 2
    assert seen == {0, 1}, "the test should produce contacts with both walls"


def test_wall_springs_are_carried_over_a_rebuild():
    """Frictional grains sliding on the floor of a cylinder (a layer with random horizontal
    velocities, gravity tilted towards an arc of them against the wall): a rebuild with
    another skin reorders them by cell and lists every wall slot afresh; every wall contact
    is kept, and so is its tangential spring: the next step's forces are those of a copy
    stepped without the rebuild (to the round-off of the reordered pair sums)."""
    rng = np.random.default_rng(6200)
    r, radius = 1e-3, 12e-3
    x, y = np.meshgrid(np.arange(-11e-3, 11.1e-3, 2.2e-3), np.arange(-11e-3, 11.1e-3, 2.2e-3))
    inside = np.hypot(x, y) < radius - 3.2 * r
    angle = np.linspace(-np.pi / 3, np.pi / 3, 9)       # an arc against the wall, pressed on it
    ring = (radius - r + 1e-6) * np.column_stack([np.cos(angle), np.sin(angle)])
    xy = np.vstack([np.column_stack([x[inside], y[inside]]), ring])
    pos = np.column_stack([xy, np.full(len(xy), r)])
    vel = np.column_stack([rng.normal(0.0, 0.05, (len(pos), 2)), np.zeros(len(pos))])
    sim = silodem.System(positions=pos, radii=r, densities=RHO, velocities=vel, gravity=(5.0, 0.0, -9.81),
                         walls=[silodem.Cylinder(radius), silodem.Plane((0, 0, 0), (0, 0, 1))])
    sim.step(2000)
    touching = sim.wall_contacts()
    assert touching["particle"].size > 30 and set(touching["wall"]) == {0, 1}
    order, twin = sim.internal_arrays()["particle"].copy(), copy.deepcopy(sim)
    sim.set_skin(3.0 * sim.skin)                       # wider cells: another order
    assert (sim.internal_arrays()["particle"] != order).any(), "the rebuild should reorder the grains"
    # a spring lost in the rebuild would drop the tangential force of a grain sliding on a
    # wall (up to mu F_n, about 2e-5 N here); after one step the wall contacts and the forces
    # are the twin's to round-off
    sim.step(1)
    twin.step(1)
    for key in ("particle", "wall"):
        np.testing.assert_array_equal(sim.wall_contacts()[key], twin.wall_contacts()[key], err_msg=key)
    np.testing.assert_allclose(sim.wall_contacts()["overlap"], twin.wall_contacts()["overlap"], rtol=1e-9)
    np.testing.assert_allclose(sim.forces, twin.forces, rtol=0, atol=1e-12)


def test_verlet_particle_with_more_pairs_than_the_scratch_slots():
    """A coarse sphere under a cap of fines, all of them within its reach and later in the cell
    order, holds more pairs than the rebuild's scratch list has slots: its list is scanned
    again and is still exact, as are its neighbours'."""
    from silodem.neighbours import SCRATCH_SLOTS
    rng = np.random.default_rng(6000)
    big, small = 5e-3, 0.5e-3
    pos, rad = [np.zeros(3)], [big]
    shell = big + small + 0.05 * small
    while len(rad) < 3 * SCRATCH_SLOTS:
        u = rng.normal(size=3)
        u[2] = abs(u[2]) + 0.3
        p = shell * u / np.linalg.norm(u)
        if len(pos) == 1 or np.all(np.sum((np.array(pos[1:]) - p) ** 2, axis=1) >= (2 * small) ** 2):
            pos.append(p)
            rad.append(small)
    pos, rad = np.array(pos), np.array(rad)
    sim = static_system(pos, rad)
    got = assert_verlet_exact(sim, pos, rad)
    assert sum(1 for i, j in got if 0 in (i, j)) == len(rad) - 1 > SCRATCH_SLOTS
