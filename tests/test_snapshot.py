"""Extended-XYZ snapshots read back with ASE (the reader ParaView users are pointed at)."""
import numpy as np
import pytest

from silodem.snapshot import write_xyz

ase_io = pytest.importorskip("ase.io", reason="ase (pinned in environment-pip.txt) reads the snapshots back")


def test_snapshot_reads_back_with_ase(tmp_path):
    """Positions, radii, species and the time come back (species names that are not element
    symbols, 'fine' and 'coarse', made ASE refuse the file)."""
    rng = np.random.default_rng(1)
    pos = rng.uniform(-0.01, 0.01, (7, 3))
    species = np.array([0, 1, 1, 0, 0, 1, 0], dtype=np.int8)
    radii = np.where(species == 0, 1e-3, 1.5e-3)
    path = tmp_path / "frame.xyz"
    write_xyz(path, pos, radii, species, time=0.125)
    atoms = ase_io.read(path)
    np.testing.assert_allclose(atoms.positions, pos, rtol=1e-8, atol=1e-15)
    np.testing.assert_allclose(atoms.arrays["radius"], radii, rtol=1e-8)
    np.testing.assert_array_equal(atoms.arrays["grain_species"], species)
    assert atoms.get_chemical_symbols()[:2] == ["H", "He"] and atoms.info["Time"] == 0.125
    assert not atoms.pbc.any()
