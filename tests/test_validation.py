"""Input validation of the public API: bad input raises ValueError / TypeError (IndexError for
a wall index) with a message that names the offending quantity, and a valid system builds."""
import math

import numba
import numpy as np
import pytest

import silodem
from silodem import Cylinder, ContactParams, OrificePlate, Plane, System

R = 1.0e-3
RHO = 2400.0


def three_spheres():
    """Three well separated spheres above z = 0, inside a 10 mm cylinder."""
    pos = np.array([[0.0, 0.0, 2e-3], [3e-3, 0.0, 2e-3], [0.0, 3e-3, 5e-3]])
    return pos, np.array([R, R, 1.5 * R])


def make(**kw):
    pos, rad = three_spheres()
    args = dict(positions=pos, radii=rad, densities=RHO)
    args.update(kw)
    return System(**args)


def mass(r, rho):
    return 4.0 / 3.0 * math.pi * r**3 * rho


# ---------------------------------------------------------------------------- valid input
def test_valid_system_and_min_contact_time():
    """A valid system builds; min_contact_time is contact_time of the reduced mass of the two
    lightest particles (not the first two), and the default dt is 0.02 of it."""
    pos = np.array([[0.0, 0.0, 3e-3], [5e-3, 0.0, 3e-3], [0.0, 5e-3, 3e-3], [5e-3, 5e-3, 3e-3]])
    rad = np.array([2.5e-3, 1.2e-3, 2.0e-3, 1.0e-3])
    rho = np.array([1000.0, 3000.0, 500.0, 2400.0])
    contact = ContactParams(kn=1500.0, gamma_n=0.05)
    sim = System(positions=pos, radii=rad, densities=rho, contact=contact,
                 walls=[Cylinder(15e-3), OrificePlate(2e-3)])
    assert sim.n_particles == 4
    m = np.array([mass(r, d) for r, d in zip(rad, rho)])
    np.testing.assert_allclose(sim.masses, m, rtol=1e-14)
    lightest = np.sort(m)[:2]
    assert set(np.argsort(m)[:2]) == {2, 3}        # not the two smallest radii
    m_eff = lightest[0] * lightest[1] / (lightest[0] + lightest[1])
    tc = silodem.contact_time(m_eff, contact.kn, contact.gamma_n)
    assert sim.min_contact_time == pytest.approx(tc, rel=1e-13)
    assert sim.dt == pytest.approx(0.02 * tc, rel=1e-13)
    np.testing.assert_array_equal(sim.positions, pos)
    np.testing.assert_array_equal(sim.radii, rad)
    sim.step(0)
    sim.step(np.int64(3))
    assert sim.steps == 3


def test_single_particle_contact_time_is_wall_contact():
    """With one particle the shortest contact is against a wall: m_eff is its mass; a dt at
    exactly MAX_DT_FRACTION x t_c is accepted."""
    m = mass(R, RHO)
    tc = silodem.contact_time(m, 2000.0, 0.03)
    sim = System(positions=[0.0, 0.0, 2e-3], radii=[R], densities=[RHO],
                 dt=silodem.MAX_DT_FRACTION * tc * (1 - 1e-12))
    assert sim.min_contact_time == pytest.approx(tc, rel=1e-13)


# ---------------------------------------------------------------------------- particles
@pytest.mark.parametrize("bad", [0.0, -1e-3, math.nan, math.inf])
def test_bad_radius(bad):
    """A zero, negative or non-finite radius is rejected, naming 'radii' and the particle."""
    pos, rad = three_spheres()
    rad[1] = bad
    with pytest.raises(ValueError, match=r"radii of particle 1 .*finite and > 0"):
        System(positions=pos, radii=rad, densities=RHO)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_positions(bad):
    """NaN or infinite coordinates are rejected, naming 'positions' and the particle."""
    pos, rad = three_spheres()
    pos[2, 1] = bad
    with pytest.raises(ValueError, match=r"positions of particle 2 is not finite"):
        System(positions=pos, radii=rad, densities=RHO)


@pytest.mark.parametrize("name", ["velocities", "angular_velocities"])
def test_non_finite_velocities(name):
    """NaN velocities or angular velocities are rejected, naming the array."""
    v = np.zeros((3, 3))
    v[0, 0] = math.nan
    with pytest.raises(ValueError, match=rf"^{name} of particle 0 is not finite"):
        make(**{name: v})


@pytest.mark.parametrize("name, value, pattern", [
    ("positions", np.zeros((3, 2)), r"positions must have shape \(N, 3\), got \(3, 2\)"),
    ("positions", np.zeros((4, 3)), r"radii must have 4 entries"),
    ("positions", np.zeros(9), r"positions must have shape \(N, 3\)"),
    ("velocities", np.zeros((2, 3)), r"velocities must have shape \(3, 3\), got \(2, 3\)"),
    ("angular_velocities", np.zeros((3, 3, 1)), r"angular_velocities must have shape \(3, 3\)"),
    ("densities", [RHO, RHO], r"densities must have 3 entries"),
    ("gravity", (0.0, -9.81), r"gravity must be a finite 3-vector"),
    ("gravity", (0.0, 0.0, math.nan), r"gravity must be a finite 3-vector"),
])
def test_wrong_shapes(name, value, pattern):
    """Arrays of the wrong shape (and a bad gravity vector) are rejected with the expected
    and the received shape."""
    with pytest.raises(ValueError, match=pattern):
        make(**{name: value})


def test_empty_system():
    """A system with no particle is rejected."""
    with pytest.raises(ValueError, match="at least one particle"):
        System(positions=np.zeros((0, 3)), radii=[], densities=RHO)


@pytest.mark.parametrize("bad", [0.0, -2400.0, math.nan])
def test_bad_density(bad):
    """A non-positive or NaN density (scalar or per particle) is rejected, naming 'densities'."""
    with pytest.raises(ValueError, match=r"densities of particle 0 is .*must be finite and > 0"):
        make(densities=bad)
    with pytest.raises(ValueError, match=r"densities of particle 2 is .*must be finite and > 0"):
        make(densities=[RHO, RHO, bad])


def test_initial_overlap_larger_than_smaller_radius():
    """Two spheres overlapping by more than the smaller radius are not a valid start; an
    overlap just below it is accepted."""
    r_big, r_small = 2.5e-3, 1.0e-3
    d_bad = r_big + r_small - 1.01 * r_small
    with pytest.raises(ValueError, match=r"particles 0 and 1 overlap by .* more than the smaller radius"):
        System(positions=[[0, 0, 5e-3], [d_bad, 0, 5e-3]], radii=[r_big, r_small], densities=RHO,
               gravity=(0, 0, 0))
    with pytest.raises(ValueError, match=r"particles 0 and 1 overlap"):
        System(positions=[[0, 0, 5e-3], [0, 0, 5e-3]], radii=[r_small, r_small], densities=RHO)
    d_ok = r_big + r_small - 0.99 * r_small
    System(positions=[[0, 0, 5e-3], [d_ok, 0, 5e-3]], radii=[r_big, r_small], densities=RHO)


# ---------------------------------------------------------------------------- time step
def test_dt_above_safe_limit():
    """An explicit dt above MAX_DT_FRACTION x min_contact_time is rejected ('safe limit');
    non-positive dt and out-of-range dt_fraction are rejected too."""
    tc = make().min_contact_time
    make(dt=0.99 * silodem.MAX_DT_FRACTION * tc)
    with pytest.raises(ValueError, match=r"dt=.* larger than the safe limit"):
        make(dt=1.01 * silodem.MAX_DT_FRACTION * tc)
    for bad in (0.0, -1e-6, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"dt=.* must be a finite time > 0"):
            make(dt=bad)
    for bad in (0.0, -0.01, 1.01 * silodem.MAX_DT_FRACTION, math.nan):
        with pytest.raises(ValueError, match=r"dt_fraction=.* must be in"):
            make(dt_fraction=bad)


def test_bad_skin_and_heights():
    """skin must be finite and > 0; crossing_plane_z, refeed_below and refeed_shift finite."""
    for bad in (0.0, -1e-4, math.nan):
        with pytest.raises(ValueError, match=r"skin=.* must be a finite length > 0"):
            make(skin=bad)
    with pytest.raises(ValueError, match=r"crossing_plane_z=.* must be a finite height"):
        make(crossing_plane_z=math.inf)
    with pytest.raises(ValueError, match=r"refeed_below=.* must be a finite height"):
        make(refeed_below=math.nan)
    with pytest.raises(ValueError, match=r"refeed_shift=.* must be finite"):
        make(refeed_shift=math.inf)


def test_step_rejects_negative_and_non_integer():
    """step(-1) and step(1.5) are rejected, naming the number of steps; nothing advances."""
    sim = make()
    for bad in (-1, 1.5, "3"):
        with pytest.raises(ValueError, match=r"number of steps n=.* must be an integer >= 0"):
            sim.step(bad)
    assert sim.steps == 0 and sim.time == 0.0


# ---------------------------------------------------------------------------- walls
def test_particle_overlapping_new_wall():
    """A wall that cuts a particle deeper than its radius (centre beyond the surface) is
    rejected, in the constructor, add_wall and replace_wall, naming the wall type and the
    particle; an overlap smaller than the radius is accepted.  (The OrificePlate is two-sided,
    so it can overlap a sphere by at most its radius and never triggers this check.)"""
    with pytest.raises(ValueError, match=r"particle [12] overlaps the new Cylinder by .* more than its radius"):
        make(walls=[Cylinder(2.9e-3)])
    sim = make()
    with pytest.raises(ValueError, match=r"particle 2 overlaps the new Plane by 1.700e-03 m, "
                                         r"more than its radius 1.500e-03 m"):
        sim.add_wall(Plane(point=(0, 0, 4.8e-3), normal=(0, 0, -1)))
    assert sim.walls == ()
    floor = Plane(point=(0, 0, 1.5e-3), normal=(0, 0, 1))  # cuts particles 0, 1 by half a radius
    sim.add_wall(floor)
    assert len(sim.walls) == 1
    with pytest.raises(ValueError, match=r"particle [01] overlaps the new Plane"):
        sim.replace_wall(0, Plane(point=(0, 0, 2.5e-3), normal=(0, 0, 1)))
    assert sim.walls == (floor,)
    sim.add_wall(OrificePlate(0.0, z=5e-3))                # through particle 2's centre


@pytest.mark.parametrize("hole", [10e-3, 12e-3])
def test_orifice_not_smaller_than_cylinder(hole):
    """An OrificePlate whose orifice radius is >= the Cylinder radius is rejected whichever
    wall comes first (constructor list, add_wall in either order, replace_wall)."""
    pattern = r"orifice radius .* must be smaller than the silo \(cylinder\) radius"
    for walls in ([Cylinder(10e-3), OrificePlate(hole)], [OrificePlate(hole), Cylinder(10e-3)]):
        with pytest.raises(ValueError, match=pattern):
            make(walls=walls)
    sim = make(walls=[Cylinder(10e-3)])
    with pytest.raises(ValueError, match=pattern):
        sim.add_wall(OrificePlate(hole))
    sim = make(walls=[OrificePlate(hole)])
    with pytest.raises(ValueError, match=pattern):
        sim.add_wall(Cylinder(10e-3))
    sim = make(walls=[Cylinder(10e-3), OrificePlate(0.0)])
    with pytest.raises(ValueError, match=pattern):
        sim.replace_wall(1, OrificePlate(hole))
    sim.replace_wall(1, OrificePlate(4e-3))                  # opening the orifice is fine
    with pytest.raises(ValueError, match=pattern):
        sim.replace_wall(0, Cylinder(4e-3))                     # = the new orifice radius


def test_bad_wall_objects():
    """Wall constructors validate their parameters; add_wall rejects non-walls (TypeError)
    and replace_wall a bad index (IndexError)."""
    with pytest.raises(ValueError, match=r"Cylinder radius=.* must be > 0"):
        Cylinder(0.0)
    with pytest.raises(ValueError, match=r"Cylinder radius=.* must be finite"):
        Cylinder(math.nan)
    with pytest.raises(ValueError, match=r"OrificePlate orifice_radius=.* must be >= 0"):
        OrificePlate(-1e-3)
    with pytest.raises(ValueError, match=r"OrificePlate z=.* must be finite"):
        OrificePlate(0.0, z=math.inf)
    with pytest.raises(ValueError, match=r"Plane normal must not be the zero vector"):
        Plane((0, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError, match=r"Plane needs finite 3-vectors"):
        Plane((0, 0), (0, 0, 1))
    sim = make()
    with pytest.raises(TypeError, match=r"a wall must be one of .*got str"):
        sim.add_wall("floor")
    with pytest.raises(TypeError, match=r"a wall must be one of"):
        make(walls=[(0, 0, 1)])
    with pytest.raises(IndexError, match=r"wall index 0 out of range"):
        sim.replace_wall(0, Cylinder(10e-3))


# ---------------------------------------------------------------------------- contact law
@pytest.mark.parametrize("name", ["kt", "gamma_n", "gamma_t", "mu"])
def test_negative_contact_params(name):
    """A negative kt, gamma_n, gamma_t or mu is rejected, naming the parameter; zero is fine."""
    with pytest.raises(ValueError, match=rf"contact parameter {name}=-0.5 must be >= 0"):
        ContactParams(**{name: -0.5})
    ContactParams(**{name: 0.0})


@pytest.mark.parametrize("kn", [0.0, -2000.0])
def test_non_positive_kn(kn):
    """kn <= 0 is rejected, naming kn."""
    with pytest.raises(ValueError, match=r"contact parameter kn=.* must be > 0 N/m"):
        ContactParams(kn=kn)


@pytest.mark.parametrize("name", ["kn", "kt", "gamma_n", "gamma_t", "mu"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "1.0", None])
def test_non_finite_contact_params(name, bad):
    """NaN, infinite or non-numeric contact parameters are rejected, naming the parameter."""
    with pytest.raises(ValueError, match=rf"contact parameter {name}=.* must be a finite number"):
        ContactParams(**{name: bad})


def test_contact_must_be_contact_params():
    """contact= must be a ContactParams instance (TypeError naming 'contact')."""
    with pytest.raises(TypeError, match=r"contact must be a silodem.ContactParams, got dict"):
        make(contact={"kn": 2000.0})


def test_overdamped_contact():
    """contact_time raises for an overdamped contact (naming m_eff); a System whose lightest
    pair is overdamped cannot be built."""
    m = 1e-8
    gamma_crit = 2.0 * math.sqrt(2000.0 * m)
    assert silodem.contact_time(m, 2000.0, 0.99 * gamma_crit) > 0
    for g in (gamma_crit * 1.0000001, 10 * gamma_crit):
        with pytest.raises(ValueError, match=r"contact is overdamped for m_eff=1.000e-08 kg"):
            silodem.contact_time(m, 2000.0, g)
    with pytest.raises(ValueError, match=r"overdamped"):
        System(positions=[[0, 0, 0], [1e-3, 0, 0]], radii=[1e-5, 1e-5], densities=RHO)


# ---------------------------------------------------------------------------- threads
def test_set_threads_out_of_range():
    """set_threads accepts 1 .. NUMBA_NUM_THREADS and rejects 0, too many and non-integers,
    naming 'threads'; a rejected call leaves the thread count unchanged."""
    top = numba.config.NUMBA_NUM_THREADS
    before = numba.get_num_threads()
    try:
        for bad in (0, -1, top + 1, 1.0, "1", None):
            with pytest.raises(ValueError, match=rf"threads=.* must be an integer from 1 to {top}"):
                silodem.set_threads(bad)
            assert numba.get_num_threads() == before
        silodem.set_threads(1)
        assert numba.get_num_threads() == 1
        silodem.set_threads(np.int64(top))
        assert numba.get_num_threads() == top
    finally:
        numba.set_num_threads(before)
