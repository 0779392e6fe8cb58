"""The shipped benchmark kit (benchmarks/kit): its packings load as the benchmarks read them,
and the reference codes' inputs it derives hold the same spheres and the silo's walls."""
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

KIT = ROOT / "benchmarks" / "kit"


@pytest.mark.parametrize("case, n, top", [("10k", 10_000, 0.048), ("40k", 40_000, 0.184)])
def test_packing_loads_as_the_benchmarks_read_it(case, n, top):
    """N spheres of r = 1 mm inside the 22.5 mm silo and on the plate (the soft law's settled
    overlaps with them below 5 % of a radius), settled to the stated height; the box reaches
    20 mm below the plate and above the packing."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from silo_bench import DEFAULT_BENCH, load_case
    assert DEFAULT_BENCH == KIT
    data, zlo, ztop = load_case(KIT, case)
    assert data.shape == (n, 4) and np.all(data[:, 3] == 1e-3)
    assert np.all(np.hypot(data[:, 0], data[:, 1]) + data[:, 3] <= 22.5e-3 + 5e-5)
    assert data[:, 2].min() - 1e-3 > -5e-5 and (data[:, 2] + data[:, 3]).max() == pytest.approx(top, abs=5e-4)
    assert zlo == -0.02 and ztop > (data[:, 2] + data[:, 3]).max()


def test_derived_inputs_hold_the_packing_and_the_walls(tmp_path):
    """make_case.py writes the LIGGGHTS data file with every sphere (diameter, density and
    position of the packing, in its order) and the two meshes; run.sh names an unknown case."""
    subprocess.run([sys.executable, str(KIT / "common/make_case.py"), str(KIT / "cases/N10k"), str(tmp_path)],
                   check=True)
    lines = (tmp_path / "packing.data").read_text().split("Atoms\n\n")[1].split("\n")
    atoms = np.array([[float(v) for v in ln.split()] for ln in lines if ln.strip()])
    packing = np.loadtxt(KIT / "cases/N10k/packing.txt")
    assert atoms.shape == (10_000, 7)
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, 10_001))
    np.testing.assert_allclose(atoms[:, 2], 2 * packing[:, 3]) and np.testing.assert_allclose(atoms[:, 3], 2400.0)
    np.testing.assert_allclose(atoms[:, 4:], packing[:, :3], rtol=0, atol=1e-12)
    for mesh, facets in (("cyl.stl", 2 * 64 * 17), ("bottom.stl", 2 * 64 * 4)):
        assert (tmp_path / mesh).read_text().count("facet normal") == facets, mesh
    res = subprocess.run(["bash", str(KIT / "run.sh"), "liggghts", "20k", "1"], capture_output=True, text=True)
    assert res.returncode == 2 and "no case N20k" in res.stderr
