"""Particle snapshots in extended XYZ, which OVITO opens directly (and ParaView through its
XYZ/ASE readers): one line per grain with species, position [m] and radius [m]."""
from __future__ import annotations

import numpy as np

from .checkpoint import write_atomic


def write_xyz(path, positions, radii, species, time=0.0) -> None:
    """Write one frame (atomically)."""
    positions = np.asarray(positions)
    names = np.where(np.asarray(species) == 0, "fine", "coarse")

    def write(tmp):
        with open(tmp, "w") as f:
            f.write(f"{positions.shape[0]}\n")
            f.write(f'Properties=species:S:1:pos:R:3:radius:R:1 Time={time:.9g} units="m"\n')
            for name, (x, y, z), r in zip(names, positions, radii):
                f.write(f"{name} {x:.9g} {y:.9g} {z:.9g} {r:.9g}\n")
    write_atomic(path, write)
