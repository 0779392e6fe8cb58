"""Analytic, infinitely massive walls: planes, the silo's cylinder and the orifice plate.

Every wall is described to the kernels by a type code and a row of parameters; its contact
with a sphere of centre x and radius r is an overlap delta and the unit normal n pointing from
the sphere's centre towards the contact point.  The lever arm of the contact is r - delta
(the contact point lies on the wall surface).

The orifice rim is an edge contact at the rim point nearest to the sphere's centre.  A sphere
larger than the hole can rest in it like a ball in a seat; it then also touches the opposite
rim point (in the vertical plane through the axis and its centre), which the plate handles as
a second contact with its own history, so such a sphere is held centred and not pushed aside.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._jit import inline_kernel

PLANE, CYLINDER, ORIFICE_PLATE, RIM_FAR_POINT = 0, 1, 2, 3
N_WALL_PARAMS = 6


def _finite(name: str, value) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be finite")
    return value


@dataclass(frozen=True)
class Plane:
    """Infinite plane through ``point`` [m]; ``normal`` points into the half-space the
    particles live in (it is normalised here)."""

    point: tuple
    normal: tuple

    def __post_init__(self):
        p = np.asarray(self.point, dtype=float)
        n = np.asarray(self.normal, dtype=float)
        if p.shape != (3,) or n.shape != (3,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(n))):
            raise ValueError(f"Plane needs finite 3-vectors point and normal, got {self.point!r}, {self.normal!r}")
        norm = float(np.linalg.norm(n))
        if norm == 0:
            raise ValueError("Plane normal must not be the zero vector")
        object.__setattr__(self, "point", tuple(p))
        object.__setattr__(self, "normal", tuple(n / norm))

    def encode(self):
        return [(PLANE, np.array([*self.point, *self.normal]))]


@dataclass(frozen=True)
class Cylinder:
    """Inner surface of the vertical cylinder x^2 + y^2 = radius^2 [m] (the silo wall),
    unbounded in z."""

    radius: float

    def __post_init__(self):
        r = _finite("Cylinder radius", self.radius)
        if r <= 0:
            raise ValueError(f"Cylinder radius={r} must be > 0 m")
        object.__setattr__(self, "radius", r)

    def encode(self):
        return [(CYLINDER, np.array([self.radius, 0, 0, 0, 0, 0], dtype=float))]


@dataclass(frozen=True)
class OrificePlate:
    """Horizontal plate at height ``z`` [m] with a centred circular hole of radius
    ``orifice_radius`` [m] (0: a closed floor).  Spheres touch its faces (from above or below)
    and, over the hole, the rim circle as an edge contact."""

    orifice_radius: float
    z: float = 0.0

    def __post_init__(self):
        r = _finite("OrificePlate orifice_radius", self.orifice_radius)
        if r < 0:
            raise ValueError(f"OrificePlate orifice_radius={r} must be >= 0 m")
        object.__setattr__(self, "orifice_radius", r)
        object.__setattr__(self, "z", _finite("OrificePlate z", self.z))

    def encode(self):
        par = np.array([self.z, self.orifice_radius, 0, 0, 0, 0], dtype=float)
        if self.orifice_radius == 0.0:
            return [(ORIFICE_PLATE, par)]
        return [(ORIFICE_PLATE, par), (RIM_FAR_POINT, par.copy())]


WALL_TYPES = (Plane, Cylinder, OrificePlate)


def encode_walls(walls) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Kernel contact slots of the walls: type codes (int64, (S,)), parameters (float64,
    (S, 6)) and the index of the wall each slot belongs to (int64, (S,))."""
    slots = [(w, code, par) for w, wall in enumerate(walls) for code, par in wall.encode()]
    types = np.array([code for _, code, _ in slots], dtype=np.int64)
    params = np.zeros((len(slots), N_WALL_PARAMS), dtype=np.float64)
    for k, (_, _, par) in enumerate(slots):
        params[k] = par
    owner = np.array([w for w, _, _ in slots], dtype=np.int64)
    return types, params, owner


@inline_kernel
def wall_geometry(wtype, w0, w1, w2, w3, w4, w5, x, y, z, r):
    """Overlap delta [m] (<= 0: no contact) and unit normal (towards the wall) of a sphere of
    centre (x, y, z) and radius r with the wall slot of type ``wtype`` and parameters w0..w5
    (``encode_walls``: a plane's point and normal; a cylinder's radius; a plate's height and
    hole radius).

    Written without branches (every type's geometry computed, then selected) so that LLVM
    vectorises the flat loop over listed wall slots (forces.wall_slot_forces).  Off the axis the
    horizontal unit vector away from it is (x, y) / rho; on it, (1, 0).
    """
    dpl = (x - w0) * w3 + (y - w1) * w4 + (z - w2) * w5          # plane: signed distance
    rho = math.sqrt(x * x + y * y)
    off_axis = rho > 0.0
    ex = x / rho if off_axis else 1.0
    ey = y / rho if off_axis else 0.0
    dz = z - w0                                                # plate: height above it
    hole = w1
    over = rho < hole
    # orifice plate over the hole: nearest point of the rim circle
    gx = (hole - rho) * ex
    gy = (hole - rho) * ey
    gz = -dz
    gd = math.sqrt(gx * gx + gy * gy + gz * gz)
    on_rim = gd > 0.0
    # opposite rim point (in the vertical plane through the axis and the centre)
    fx = -(hole + rho) * ex
    fy = -(hole + rho) * ey
    fd = math.sqrt(fx * fx + fy * fy + dz * dz)
    above = dz >= 0.0
    plate_delta = (r - gd if on_rim else r) if over else (r - dz if above else r + dz)
    plate_nx = (gx / gd if on_rim else 0.0) if over else 0.0
    plate_ny = (gy / gd if on_rim else 0.0) if over else 0.0
    plate_nz = (gz / gd if on_rim else -1.0) if over else (-1.0 if above else 1.0)
    far_delta = r - fd if over else -1.0                       # only while over the hole
    far_nx = fx / fd if over else 0.0
    far_ny = fy / fd if over else 0.0
    far_nz = -dz / fd if over else -1.0
    is_plane = wtype == PLANE
    is_cylinder = wtype == CYLINDER
    is_far = wtype == RIM_FAR_POINT
    delta = r - dpl if is_plane else (r - (w0 - rho) if is_cylinder else (far_delta if is_far else plate_delta))
    nx = -w3 if is_plane else (ex if is_cylinder else (far_nx if is_far else plate_nx))
    ny = -w4 if is_plane else (ey if is_cylinder else (far_ny if is_far else plate_ny))
    nz = -w5 if is_plane else (0.0 if is_cylinder else (far_nz if is_far else plate_nz))
    return delta, nx, ny, nz


@inline_kernel
def wall_contact(wtype, wp, x, y, z, r):
    """wall_geometry of the wall slot with parameter row ``wp`` (6,)."""
    return wall_geometry(wtype, wp[0], wp[1], wp[2], wp[3], wp[4], wp[5], x, y, z, r)
