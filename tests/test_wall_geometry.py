"""The walls' contact geometry (``walls.wall_geometry``, written without branches) against
closed forms: the overlap and unit normal of a sphere with a plane, the silo's cylinder, the
orifice plate's faces, its rim (the rim point nearest to the centre) and the opposite rim
point, at random centres and at the edge cases each branch of the closed form has."""
import numpy as np
import pytest

from silodem.walls import Cylinder, OrificePlate, Plane, encode_walls, wall_contact

R = 1.0e-3
HOLE = 5.0e-3


def geometry(wall, centre, r=R):
    """[(delta, n)] of every contact slot of ``wall`` for a sphere at ``centre``."""
    types, params, _ = encode_walls([wall])
    return [(d, np.array(n)) for d, *n in (wall_contact(t, p, *centre, r) for t, p in zip(types, params))]


def rim_points(centre, hole):
    """The rim points nearest to and opposite the centre's vertical plane through the axis."""
    rho = np.hypot(centre[0], centre[1])
    e = np.array([centre[0], centre[1], 0.0]) / rho if rho > 0 else np.array([1.0, 0.0, 0.0])
    return hole * e, -hole * e


def contact_with_point(centre, point, r=R):
    d = np.linalg.norm(point - centre)
    return r - d, (point - centre) / d


def assert_contact(got, want):
    (d, n), (wd, wn) = got, want
    assert d == pytest.approx(wd, rel=1e-12, abs=1e-18)
    np.testing.assert_allclose(n, wn, rtol=1e-12, atol=1e-15)


def test_plane_overlap_is_radius_minus_signed_distance():
    rng = np.random.default_rng(1)
    point, normal = np.array([0.01, -0.02, 0.005]), np.array([1.0, -2.0, 0.5])
    unit = normal / np.linalg.norm(normal)
    for centre in point + rng.uniform(-0.003, 0.003, (50, 3)):
        (got,) = geometry(Plane(tuple(point), tuple(normal)), centre)
        assert_contact(got, (R - (centre - point) @ unit, -unit))


def test_cylinder_overlap_and_radial_normal():
    rng = np.random.default_rng(2)
    rs = 0.02
    for rho, phi, z in zip(rng.uniform(0.0, rs, 50), rng.uniform(0, 2 * np.pi, 50), rng.uniform(-1, 1, 50)):
        centre = np.array([rho * np.cos(phi), rho * np.sin(phi), z])
        (got,) = geometry(Cylinder(rs), centre)
        assert_contact(got, (R - (rs - rho), np.array([np.cos(phi), np.sin(phi), 0.0])))
    (got,) = geometry(Cylinder(rs), np.zeros(3))                   # on the axis: the x direction
    assert_contact(got, (R - rs, np.array([1.0, 0.0, 0.0])))


def test_plate_faces_outside_the_hole():
    plate = OrificePlate(orifice_radius=HOLE, z=0.01)
    for rho, phi in ((HOLE, 0.3), (1.7 * HOLE, 2.0), (4 * HOLE, -1.0)):
        for dz, normal_z in ((4e-4, -1.0), (0.0, -1.0), (-3e-4, 1.0)):
            centre = np.array([rho * np.cos(phi), rho * np.sin(phi), 0.01 + dz])
            face, far = geometry(plate, centre)
            assert_contact(face, (R - abs(dz), np.array([0.0, 0.0, normal_z])))
            assert far[0] == -1.0                                   # the opposite point: not over the hole


def test_closed_floor_is_a_face_everywhere():
    (got,) = geometry(OrificePlate(orifice_radius=0.0), np.array([0.0, 0.0, 6e-4]))
    assert_contact(got, (R - 6e-4, np.array([0.0, 0.0, -1.0])))


def test_rim_points_over_the_hole():
    """Over the hole the plate touches at the nearest rim point and the second slot at the
    opposite one (a sphere seated in the hole), also on the axis (the x direction)."""
    rng = np.random.default_rng(3)
    plate = OrificePlate(orifice_radius=HOLE, z=-0.002)
    centres = [np.array([rho * np.cos(phi), rho * np.sin(phi), -0.002 + dz]) for rho, phi, dz in
               zip(rng.uniform(0.0, HOLE, 50), rng.uniform(0, 2 * np.pi, 50), rng.uniform(-2 * R, 2 * R, 50))]
    centres.append(np.array([0.0, 0.0, -0.002 + 3e-3]))
    for centre in centres:
        near, far = rim_points(centre, HOLE)
        shift = np.array([0.0, 0.0, -0.002])
        got_near, got_far = geometry(plate, centre, r=6e-3)
        assert_contact(got_near, contact_with_point(centre, near + shift, r=6e-3))
        assert_contact(got_far, contact_with_point(centre, far + shift, r=6e-3))
