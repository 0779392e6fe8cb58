"""Particle snapshots in extended XYZ, read by OVITO, ASE (``ase.io.read``) and so ParaView's
ASE-based readers: one line per grain with an element symbol (ASE accepts only element
symbols: ``H`` stands for the fine grains, ``He`` for the coarse ones, placeholders only), the
centre [m], the radius [m] and ``grain_species`` (0 fine, 1 coarse, as in the run file)."""
from __future__ import annotations

import numpy as np

from .provenance import write_atomic

#: Placeholder element symbol of each species (0 fine, 1 coarse).
SYMBOLS = ("H", "He")


def write_xyz(path, positions, radii, species, time=0.0) -> None:
    """Write one frame (atomically); time [s] goes into the comment line as ``Time``."""
    positions = np.asarray(positions)
    species = np.asarray(species)
    names = np.array(SYMBOLS)[species]

    def write(tmp):
        with open(tmp, "w") as f:
            f.write(f"{positions.shape[0]}\n")
            f.write('Properties=species:S:1:pos:R:3:radius:R:1:grain_species:I:1 '
                    f'Time={time:.9g} units="m" pbc="F F F"\n')
            for name, (x, y, z), r, s in zip(names, positions, radii, species):
                f.write(f"{name} {x:.9g} {y:.9g} {z:.9g} {r:.9g} {s:d}\n")
    write_atomic(path, write)
