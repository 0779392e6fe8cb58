"""Bitwise reproducibility: results must not depend on the number of threads, nor differ
between two identical runs, nor on how the steps are split between step() calls.

The engine promises this (no atomics, fixed summation order, no fastmath); the test system is
a dense bidisperse packing (size ratio 2.5) in a silo with an open orifice, gravity on, the
paper's contact law and random initial velocities (drifting towards the plate), so that the steps include rebuilds of the
Verlet list, pair contacts with tangential history, and cylinder, plate and rim contacts.
A whole silo run (fill, discharge with reinsertion, probes, crossing log) gives the same file
on 1 and 2 threads.  Without 2 threads the comparisons are skipped, except in CI (CI set),
where they fail.
"""
import math

import numba
import numpy as np
import pytest

import silodem
from conftest import skip_or_fail

N = 1500
R_SMALL, R_LARGE = 1.0e-3, 2.5e-3
SILO_RADIUS = 20e-3
ORIFICE_RADIUS = 6e-3
STEPS = 300
FIELDS = ("positions", "velocities", "angular_velocities", "forces", "torques")


@numba.njit(cache=False)
def _rsa_kernel(rad, pos, k, u, radius, height):
    """Random sequential insertion of rad[k:] into the cylinder x^2 + y^2 < radius^2,
    0 < z < height, at the uniform draws u; returns (number placed, draws used)."""
    used = 0
    while k < rad.size and used < u.shape[0]:
        r = rad[k]
        rho = (radius - r) * math.sqrt(u[used, 0])
        th = 2.0 * math.pi * u[used, 1]
        x, y, z = rho * math.cos(th), rho * math.sin(th), r + u[used, 2] * (height - 2.0 * r)
        used += 1
        ok = True
        for m in range(k):
            c = rad[m] + r
            if (pos[m, 0] - x) ** 2 + (pos[m, 1] - y) ** 2 + (pos[m, 2] - z) ** 2 < c * c:
                ok = False
                break
        if ok:
            pos[k] = (x, y, z)
            k += 1
    return k, used


def silo_state(seed=7, phi=0.3):
    """Positions (random insertion, volume fraction phi), radii and initial velocities."""
    rng = np.random.default_rng(seed)
    radii = rng.choice([R_SMALL, R_LARGE], size=N)
    height = float(np.sum(4.0 / 3.0 * math.pi * radii**3)) / phi / (math.pi * SILO_RADIUS**2)
    order = np.argsort(-radii, kind="stable")
    rad = np.ascontiguousarray(radii[order])
    pos = np.zeros((N, 3))
    k = 0
    for _ in range(100):
        k, _used = _rsa_kernel(rad, pos, k, rng.random((100_000, 3)), SILO_RADIUS, height)
        if k == N:
            break
    assert k == N, "random insertion stalled"
    positions = np.empty_like(pos)
    positions[order] = pos
    velocities = rng.normal(0.0, 0.5, size=(N, 3)) + (0.0, 0.0, -1.0)   # towards the plate
    spins = rng.normal(0.0, 50.0, size=(N, 3))
    return positions, radii, velocities, spins


def make_silo(state):
    pos, rad, vel, omg = (a.copy() for a in state)
    return silodem.System(positions=pos, radii=rad, densities=2500.0, velocities=vel,
                          angular_velocities=omg, contact=silodem.PAPER_CONTACT,
                          walls=[silodem.Cylinder(SILO_RADIUS),
                                 silodem.OrificePlate(orifice_radius=ORIFICE_RADIUS, z=0.0)])


def snapshot(sim):
    out = {name: getattr(sim, name) for name in FIELDS}
    out["verlet"] = sim.verlet_pairs()
    c = sim.contacts()
    out.update({"c_" + k: v for k, v in c.items()})
    w = sim.wall_contacts()
    out.update({"w_" + k: v for k, v in w.items()})
    out["rebuilds"] = np.array(sim.rebuilds)
    return out


def assert_bitwise_equal(a, b, label):
    for key in a:
        assert a[key].shape == b[key].shape, f"{label}: {key} shapes differ"
        assert np.array_equal(a[key], b[key]), (
            f"{label}: {key} differs in {np.count_nonzero(a[key] != b[key])} entries, "
            f"max |diff| {np.max(np.abs(a[key] - b[key]))}")


@pytest.fixture
def restore_threads():
    """Put numba's thread count back to what it was (normally NUMBA_NUM_THREADS)."""
    before = numba.get_num_threads()
    yield
    numba.set_num_threads(before)


@pytest.fixture(scope="module")
def state():
    return silo_state()


def run(state, threads, steps=STEPS):
    silodem.set_threads(threads)
    sim = make_silo(state)
    sim.step(steps)
    return sim


def require_two_threads():
    """Skip without 2 numba threads; in CI (CI set) fail instead, so that CI cannot pass
    without comparing thread counts."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        skip_or_fail(f"needs NUMBA_NUM_THREADS >= 2 (have {numba.config.NUMBA_NUM_THREADS})")


def test_thread_count_independence(state, restore_threads):
    """Stepping the same silo on 1 and on 2 threads gives bitwise identical positions,
    velocities, angular velocities, forces, torques and contact/Verlet lists."""
    require_two_threads()
    one = run(state, 1)
    two = run(state, 2)
    # the run must exercise what could break thread independence
    assert one.rebuilds >= 2
    assert one.contacts()["i"].size > 50
    walls = one.wall_contacts()["wall"]
    assert np.any(walls == 0) and np.any(walls == 1)
    assert_bitwise_equal(snapshot(one), snapshot(two), "1 vs 2 threads")


def test_repeated_runs_identical(state, restore_threads):
    """Two runs with the same (maximal) thread count give bitwise identical results, and
    splitting the steps over several step() calls changes nothing."""
    top = numba.config.NUMBA_NUM_THREADS
    a = snapshot(run(state, top))
    b = snapshot(run(state, top))
    assert_bitwise_equal(a, b, "repeated run")
    silodem.set_threads(top)
    sim = make_silo(state)
    for n in (1, 99, 0, 200):
        sim.step(n)
    assert sim.steps == STEPS
    assert_bitwise_equal(a, snapshot(sim), "split steps")


WHOLE_RUN = {"case": "A", "chi_f": 0.5, "n_particles": 300, "orifice_radius": 4.5e-3, "silo_radius": 10e-3,
             "discharge": {"steady_crossings": 40, "transient_mass_fraction": 0.05}, "seed": 9}


def test_whole_run_is_thread_count_independent(tmp_path, restore_threads):
    """A whole small run (random fill and settling, discharge with reinsertion, bulk probes,
    crossing log) on 1 and on 2 threads writes identical files, timing attributes apart."""
    import xarray as xr
    from silodem import runner
    from silodem.output import TIMING_ATTRS
    from silodem.spec import load_spec
    require_two_threads()
    files = []
    for threads in (1, 2):
        silodem.set_threads(threads)
        out = runner.run(load_spec(WHOLE_RUN), tmp_path / f"threads{threads}.nc")
        with xr.open_dataset(out) as ds:
            ds = ds.load()
        for key in TIMING_ATTRS:
            ds.attrs.pop(key, None)
        files.append(ds)
    one, two = files
    assert one.attrs["status"] == "completed" and one.attrs["reinserted"] > 0
    assert one.sizes["crossing"] > 40 and one.sizes["probe"] > 10
    xr.testing.assert_identical(one, two)
