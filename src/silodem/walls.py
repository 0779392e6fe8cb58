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

from ._jit import kernel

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


@kernel
def _radial(x, y):
    """Distance from the z axis and the horizontal unit vector away from it ((1, 0) on it)."""
    rho = math.sqrt(x * x + y * y)
    if rho > 0.0:
        return rho, x / rho, y / rho
    return rho, 1.0, 0.0


@kernel
def wall_contact(wtype, wp, x, y, z, r):
    """Overlap delta [m] (<= 0: no contact) and unit normal (towards the wall) of a sphere."""
    if wtype == PLANE:
        d = (x - wp[0]) * wp[3] + (y - wp[1]) * wp[4] + (z - wp[2]) * wp[5]
        return r - d, -wp[3], -wp[4], -wp[5]
    rho, ex, ey = _radial(x, y)
    if wtype == CYLINDER:
        return r - (wp[0] - rho), ex, ey, 0.0
    dz = z - wp[0]
    hole = wp[1]
    if wtype == RIM_FAR_POINT:           # opposite rim point, only while over the hole
        if rho >= hole:
            return -1.0, 0.0, 0.0, -1.0
        gx = -(hole + rho) * ex
        gy = -(hole + rho) * ey
        d = math.sqrt(gx * gx + gy * gy + dz * dz)
        return r - d, gx / d, gy / d, -dz / d
    # orifice plate: solid face or nearest rim point
    if rho >= hole:                      # above or below the solid face
        if dz >= 0.0:
            return r - dz, 0.0, 0.0, -1.0
        return r + dz, 0.0, 0.0, 1.0
    gx = (hole - rho) * ex               # over the hole: nearest point of the rim circle
    gy = (hole - rho) * ey
    gz = -dz
    d = math.sqrt(gx * gx + gy * gy + gz * gz)
    if d > 0.0:
        return r - d, gx / d, gy / d, gz / d
    return r, 0.0, 0.0, -1.0
