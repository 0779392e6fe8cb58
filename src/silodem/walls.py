"""Analytic, infinitely massive walls: planes, the silo's cylinder and the orifice plate.

Every wall is described to the kernels by a type code and a row of parameters; its contact
with a sphere of centre x and radius r is an overlap delta and the unit normal n pointing from
the sphere's centre towards the contact point.  The lever arm of the contact is r - delta
(the contact point lies on the wall surface).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._jit import kernel

PLANE, CYLINDER, ORIFICE_PLATE = 0, 1, 2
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
        return PLANE, np.array([*self.point, *self.normal])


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
        return CYLINDER, np.array([self.radius, 0, 0, 0, 0, 0], dtype=float)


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
        return ORIFICE_PLATE, np.array([self.z, self.orifice_radius, 0, 0, 0, 0], dtype=float)


WALL_TYPES = (Plane, Cylinder, OrificePlate)


def encode_walls(walls) -> tuple[np.ndarray, np.ndarray]:
    """Type codes (int64, shape (W,)) and parameters (float64, shape (W, 6)) for the kernels."""
    types = np.zeros(len(walls), dtype=np.int64)
    params = np.zeros((len(walls), N_WALL_PARAMS), dtype=np.float64)
    for w, wall in enumerate(walls):
        types[w], params[w] = wall.encode()
    return types, params


@kernel
def wall_contact(wtype, wp, x, y, z, r):
    """Overlap delta [m] (<= 0: no contact) and unit normal (towards the wall) of a sphere."""
    if wtype == PLANE:
        d = (x - wp[0]) * wp[3] + (y - wp[1]) * wp[4] + (z - wp[2]) * wp[5]
        return r - d, -wp[3], -wp[4], -wp[5]
    if wtype == CYLINDER:
        rho = math.sqrt(x * x + y * y)
        if rho > 0.0:
            ex = x / rho
            ey = y / rho
        else:
            ex = 1.0
            ey = 0.0
        return r - (wp[0] - rho), ex, ey, 0.0
    # orifice plate
    dz = z - wp[0]
    rho = math.sqrt(x * x + y * y)
    hole = wp[1]
    if rho >= hole:                      # above or below the solid face
        if dz >= 0.0:
            return r - dz, 0.0, 0.0, -1.0
        return r + dz, 0.0, 0.0, 1.0
    if rho > 0.0:                        # over the hole: nearest point of the rim circle
        ex = x / rho
        ey = y / rho
    else:
        ex = 1.0
        ey = 0.0
    gx = (hole - rho) * ex
    gy = (hole - rho) * ey
    gz = -dz
    d = math.sqrt(gx * gx + gy * gy + gz * gz)
    if d > 0.0:
        return r - d, gx / d, gy / d, gz / d
    return r, 0.0, 0.0, -1.0
