"""Silo discharge runs: mass balance, Beverloo, the bulk slab flux, no segregation, clogging,
blow-up reports, shared fills, the run file's self-description.  The fast tier reads the
600-grain TINY run (tests/conftest.py); the end-to-end tier makes a 4000-grain monodisperse and
a 3000-grain binary run, long enough for Beverloo, the flux balance and a shift of 0.045 of the
fine fraction.  Same spec,
same file: test_threads (a whole run on 1 and 2 threads) and test_faults (resumed runs)."""
import math

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import TINY, comparable, one_line_error
from silodem import runner
from silodem.spec import load_spec
from silodem.summary import flow_rate

# 3000 steady crossings (about 1.1 s of flow): long enough for the bulk slab flux check to
# resolve a 5 % error of phi_B or v_S (test_flow_rate_equals_the_bulk_slab_flux)
MONO = {"case": "A", "chi_f": 1.0, "n_particles": 4000, "orifice_radius": 7.0e-3, "silo_radius": 17.5e-3,
        "discharge": {"steady_crossings": 3000}, "seed": 3}
BINARY = {"case": "A", "chi_f": 0.5, "n_particles": 3000, "orifice_radius": 7.5e-3, "silo_radius": 18.75e-3,
          "discharge": {"steady_crossings": 800}, "seed": 4}
SPECS = {"tiny": TINY, "mono": MONO, "binary": BINARY}


def simulated(tmp_path_factory, name, spec):
    out = tmp_path_factory.mktemp(name) / "run.nc"
    runner.run(load_spec(spec), out)
    with xr.open_dataset(out) as ds:
        return ds.load()


@pytest.fixture(scope="module")
def mono(tmp_path_factory):
    return simulated(tmp_path_factory, "mono", MONO)


@pytest.fixture(scope="module")
def binary(tmp_path_factory):
    return simulated(tmp_path_factory, "binary", BINARY)


@pytest.fixture(scope="module")
def tiny(tiny_run_file):
    with xr.open_dataset(tiny_run_file) as ds:
        return ds.load()


def steady(ds):
    down = ds.direction.values < 0
    sel = down & (ds.crossing_time.values >= ds.attrs["steady_start_s"])
    return sel


def test_mass_balance_and_no_crossing_through_the_plate(tiny):
    """Net crossed mass = reinserted mass + mass in flight below the plate (grains were
    reinserted); no grain centre crossed z = 0 outside the orifice (that would be a grain
    through the plate: the engine's raw events are counted before the log keeps those inside);
    the run completed with the steady crossings asked for."""
    a = tiny.attrs
    signed = np.where(tiny.direction.values < 0, tiny.mass.values, -tiny.mass.values).sum()
    assert a["crossings_outside_orifice"] == 0       # first: a hole in the plate also breaks the balance
    assert a["reinserted"] > 0
    assert signed == pytest.approx(a["reinserted_mass_kg"] + a["in_flight_mass_kg"], rel=1e-12)
    assert a["crossed_mass_kg"] == pytest.approx(signed, rel=1e-12)
    assert a["status"] == "completed" and a["steady_crossings"] >= TINY["discharge"]["steady_crossings"]


@pytest.mark.slow
def test_monodisperse_flow_is_steady_and_close_to_beverloo(mono):
    """D/d = 7 monodisperse glass beads: W within 15 % of Beverloo (C = 0.58, k = 1.5) with
    the bulk density rho phi_B measured in the slab probe, and the flow is steady: the rates
    of the two halves of the steady window agree within three combined standard errors."""
    a = mono.attrs
    sel = steady(mono)
    t, m = mono.crossing_time.values[sel], mono.mass.values[sel]
    t0, t1 = a["steady_start_s"], a["steady_end_s"]
    w, err, _ = flow_rate(t, m, t0, t1)
    probes = mono.probe_time.values >= t0
    phi_b = float(mono.slab_volume_fraction.values[probes].mean())
    assert 0.5 < phi_b < 0.64                # a flowing dense packing, looser than random close packing
    d, D = 2e-3, 14e-3
    w_bev = 0.58 * 2400 * phi_b * math.sqrt(9.81) * (D - 1.5 * d) ** 2.5
    # Beverloo's constants are empirical: the usual ranges C = 0.58 +- 0.05 and k = 1.5 +- 0.2
    # move W by +-9 % each at D/d = 7 (d ln W / dk = 2.5 d / (D - k d) = 0.45), +-13 % together;
    # the statistical error of W (1-2 %) adds little
    assert err < 0.02 * w
    assert abs(w / w_bev - 1) < 0.15, (w, w_bev)
    mid = 0.5 * (t0 + t1)
    w1, e1, _ = flow_rate(t, m, t0, mid)
    w2, e2, _ = flow_rate(t, m, mid, t1)
    assert abs(w1 - w2) < 3 * math.hypot(e1, e2), (w1, e1, w2, e2)   # 3 sigma: a 0.3 % false alarm


@pytest.mark.parametrize("which", ["tiny", pytest.param("binary", marks=pytest.mark.slow)])
def test_binary_outflow_keeps_the_bulk_fine_fraction(which, request):
    """chi_f = 0.5, size ratio 1.5: the fine number fraction of the steady outflow equals the
    bulk one (0.77) within three binomial standard errors (no segregation during discharge):
    TINY's 100 crossings resolve a shift of 0.13, the 800 of the end-to-end tier 0.045."""
    ds = request.getfixturevalue(which)
    fine = ds.species.values[steady(ds)] == 0
    n = fine.size
    nf = load_spec(SPECS[which]).derived["fine_number_fraction"]
    sigma = math.sqrt(nf * (1 - nf) / n)
    assert abs(fine.mean() - nf) < 3 * sigma, (fine.mean(), nf, sigma, n)


def test_cli_info_and_errors(silodem_main, tiny_run_file, tmp_path):
    """'silodem info' summarises a run; a bad spec fails with the key named and exit code 2."""
    code, out, _ = silodem_main("info", tiny_run_file)
    assert code == 0 and "W = " in out and "kg/s" in out and "completed" in out
    bad = tmp_path / "bad.yaml"
    bad.write_text("chi_f: 3\nn_particles: 1000\n")
    line = one_line_error(*silodem_main("run", bad, "--out", tmp_path / "x.nc")[::2])
    assert "'chi_f' = 3 must be <= 1" in line
    assert not (tmp_path / "x.nc").exists()


def clog_times_follow_the_rule(ds, clog_time):
    """Every clog is recorded clog_time after the last crossing or unclogging kick before it
    (within one chunk of steps, the protocol's time resolution)."""
    chunk_s = yaml.safe_load(ds.attrs["spec_yaml"])["chunk_steps"] * ds.attrs["dt_s"]
    t = ds.crossing_time.values
    previous = 0.0
    for c in ds.clog_time.values:
        last = max([previous, *t[t < c]])
        assert clog_time <= c - last <= clog_time + chunk_s, (c, last)
        previous = c


def test_small_orifice_clogs_and_the_run_ends(tmp_path):
    """D/d = 1.6: grains flow, then an arch forms; the run records the clog clog_time after
    the last crossing and ends, instead of waiting for max_time; with unclog on, kicks break
    arches (grains cross between clogs) and the run goes on until max_clogs."""
    spec = {"case": "A", "chi_f": 1.0, "n_particles": 400, "orifice_radius": 1.6e-3, "silo_radius": 8e-3,
            "discharge": {"clog_time": 0.03, "max_time": 5.0}, "seed": 6}
    out = tmp_path / "clog.nc"
    runner.run(load_spec(spec), out)
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "clogged" and ds.attrs["clogged"] == 1
        assert ds.sizes["clog"] == 1 and ds.attrs["discharge_time_s"] < 1.0
        assert np.any(ds.crossing_time.values < ds.clog_time.values[0])       # it flowed first
        clog_times_follow_the_rule(ds, 0.03)
    spec["discharge"].update(unclog=True, max_clogs=2, unclog_speed=0.3)
    runner.run(load_spec(spec), out)
    with xr.open_dataset(out) as ds:
        assert ds.attrs["status"] == "clogged" and ds.sizes["clog"] == 3
        t, c = ds.crossing_time.values, ds.clog_time.values
        assert np.any((t > c[0]) & (t < c[-1]))                              # a kick broke an arch
        clog_times_follow_the_rule(ds, 0.03)


def test_blow_up_is_reported_with_step_and_grain(silodem_main, tmp_path):
    """An overlap above checks.max_overlap_fraction stops the run with a message naming the
    step and the grains (CLI exit code 3), a wall overlap its grain; a non-finite state is
    caught the same way."""
    import silodem
    from silodem.silo import BlowUpError, check_state
    spec_file = tmp_path / "s.yaml"
    spec_file.write_text(yaml.safe_dump({**TINY, "checks": {"max_overlap_fraction": 1e-4}}))
    line = one_line_error(*silodem_main("fill", spec_file, "--out", tmp_path / "f.fill", "--quiet")[::2],
                          expected_code=3)
    assert "exceeds 0.0001 x radius at step" in line and "grain" in line
    sim = silodem.System([[0, 0, 0.01], [0, 0, 0.02]], [1e-3, 1e-3], 2400.0)
    a = sim.internal_arrays()
    a["velocity"][1, np.flatnonzero(a["particle"] == 1)[0]] = np.nan     # as a blow-up would
    with pytest.raises(BlowUpError, match="non-finite velocity of grain 1 at step 0"):
        check_state(sim, 0.5)
    # a wall overlap names its grain: grain 1 pressed 0.3 r into the floor between two at rest,
    # the one before it in reach of the cylinder too (two listed wall slots)
    walls = [silodem.Plane((0, 0, 0), (0, 0, 1)), silodem.Cylinder(7.05e-3)]
    sim = silodem.System([[-6e-3, 0, 1e-3], [0, 0, 0.7e-3], [3e-3, 0, 1e-3]], [1e-3] * 3, 2400.0, walls=walls)
    check_state(sim, 0.5)
    with pytest.raises(BlowUpError, match="wall overlap 3.000e-04 m of grain 1 exceeds 0.2 x radius"):
        check_state(sim, 0.2)


def test_shared_fill_and_snapshot(silodem_main, tiny_spec_file, tiny_fill_file, tiny_reference, tmp_path):
    """'silodem fill' saves a settled state that 'silodem run --fill' uses (the same crossings,
    probes and counts as filling in the run) and that 'silodem snapshot' exports as extended
    XYZ; a fill made from another material spec is refused."""
    a = tmp_path / "a.nc"
    assert silodem_main("run", tiny_spec_file, "--out", a, "--fill", tiny_fill_file, "--quiet")[0] == 0
    shared = comparable(a)
    xr.testing.assert_identical(shared.drop_attrs(), tiny_reference.drop_attrs())
    for key in ("status", "steady_crossings", "reinserted", "steps", "crossed_mass_kg"):
        assert shared.attrs[key] == tiny_reference.attrs[key], key
    line = one_line_error(*silodem_main("run", tiny_spec_file, "--out", a, "--fill", tiny_fill_file,
                                        "--set", "chi_f=0.4")[::2])
    assert "different run spec" in line
    xyz = tmp_path / "fill.xyz"
    assert silodem_main("snapshot", tiny_fill_file, "--out", xyz)[0] == 0
    import ase.io
    from silodem.checkpoint import load_state
    atoms = ase.io.read(xyz)
    f = load_state(tiny_fill_file, "fill")
    assert len(atoms) == 600 and set(atoms.get_chemical_symbols()) == {"H", "He"}
    np.testing.assert_allclose(atoms.positions, f.system.positions, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(atoms.arrays["radius"], f.system.radii, rtol=1e-8)
    np.testing.assert_array_equal(atoms.arrays["grain_species"], f.species)


# 10 blocks of about 0.1 s (mono): the mass stored below the slab fluctuates on short times and
# only its bounded change enters the whole window, so short blocks overstate the error of the
# difference (the mono run of MONO: 1.6 % with 20 blocks, 1.2 % with 10, 0.5 % with 5, while
# the window's difference is +0.25 %); 10 keep 9 degrees of freedom for the error
PAIRED_BLOCKS = 10


def paired_flux_error(ds, blocks=PAIRED_BLOCKS):
    """Standard error of W - rho phi_B pi R_S^2 v_S from paired blocks of the same steady
    window: in each of ``blocks`` equal sub-windows, W_b from the crossings in it minus
    rho pi R_S^2 phi_b v_b from the probe samples in it; std(ddof=1) / sqrt(blocks)."""
    a = ds.attrs
    spec = yaml.safe_load(a["spec_yaml"])
    t0, t1 = a["steady_start_s"], a["steady_end_s"]
    sel = steady(ds)
    w_b = flow_rate(ds.crossing_time.values[sel], ds.mass.values[sel], t0, t1, blocks)[2]
    pt = ds.probe_time.values
    inside = (pt >= t0) & (pt < t1)
    edges = np.linspace(t0, t1, blocks + 1)
    n = np.histogram(pt[inside], bins=edges)[0]
    assert n.min() >= 5, n                   # probe samples in every block
    phi_b, v_b = (np.histogram(pt[inside], bins=edges, weights=x[inside])[0] / n
                  for x in (ds.slab_volume_fraction.values, ds.slab_velocity.values))
    d_b = w_b - spec["density"] * math.pi * spec["silo_radius"] ** 2 * phi_b * v_b
    return float(d_b.std(ddof=1) / math.sqrt(blocks))


# the largest relative error of phi_B or v_S each run must resolve at 3 standard errors
# (mono: the long run; binary: its window of 800 crossings, which keeps the test cheap)
RESOLVES = {"mono": 0.05, "binary": 0.12}


@pytest.mark.slow
@pytest.mark.parametrize("which", ["mono", "binary"])
def test_flow_rate_equals_the_bulk_slab_flux(which, request, tmp_path):
    """Mass conservation on a real run file: W from the orifice crossings equals the mass flux
    through the bulk slab, rho phi_B pi R_S^2 v_S from the probes (siloflow's values), within
    three standard errors of their difference; on the monodisperse run that error is small
    enough for a 5 % error of phi_B or v_S to fail; the fine and coarse profiles of a mixture
    add up to its mass flux per annulus."""
    from siloflow.datasets import summarize_run
    ds = request.getfixturevalue(which)
    path = tmp_path / f"{which}.nc"
    ds.to_netcdf(path)
    s = summarize_run(path, blocks=10).squeeze()
    w = float(s.W)
    bulk = float(s.rho * s.phi_B * math.pi * s.silo_radius**2 * s.v_S)
    assert 0 < float(s.W_err) and 0 < float(s.phi_B_err) and 0 < float(s.v_S_err)
    # Over a window T the crossed mass and the time integral of the slab flux differ only by
    # the change of the mass stored below the slab (bounded), so W - rho phi_B pi R_S^2 v_S
    # is zero up to statistics. Its error comes from paired blocks of the same window
    # (PAIRED_BLOCKS, each much longer than the ~10 ms correlation time of the slab velocity),
    # so that fluctuations common to W and the slab flux cancel instead of being added twice.
    # Seen to fail: phi of the slab probe computed with 0.97 R_S (phi_B +6.3 %) gives a
    # difference of -6.0 % at 4.8 errors on the mono run.
    err = paired_flux_error(ds)
    assert 0 < err < RESOLVES[which] * w / 3, (err / w, which)     # errors that can fail the check
    # 3 sigma: a 1.5 % false alarm for Student's t with 9 degrees of freedom
    assert abs(bulk - w) < 3 * err, (w, bulk, err)
    if which == "binary":
        np.testing.assert_allclose(s.J.sel(species="fine") + s.J.sel(species="coarse"), s.J.sel(species="all"),
                                   rtol=1e-12)


def test_run_file_describes_itself_and_old_files_are_refused(tiny, tmp_path):
    """A run file carries its case, chi_f, R, seed, radii and density as plain attributes, equal
    to its spec's; siloflow refuses a file of an older results version (no self-description),
    naming the file and the version, instead of guessing from the spec text."""
    from siloflow.datasets import summarize_run
    a = tiny.attrs
    spec = load_spec(TINY)
    assert (a["case"], a["chi_f"], a["orifice_radius_m"], a["seed"]) == ("A", 0.5, 5.0e-3, 5)
    assert (a["r_fine_m"], a["r_coarse_m"], a["density_kg_m3"]) == (spec["r_fine"], spec["r_coarse"], spec["density"])
    assert a["r_e_m"] == spec.derived["r_e_m"] and a["n_fine"] == spec.derived["n_fine"]
    old = tiny.copy()
    old.attrs = {k: v for k, v in a.items() if k not in ("case", "chi_f", "r_fine_m")} | {"results_version": 6}
    path = tmp_path / "old.nc"
    old.to_netcdf(path)
    with pytest.raises(ValueError, match=r"old.nc \(silodem results version 6\) lacks the attributes case, chi_f, "
                                         r"r_fine_m: .* rerun the simulation"):
        summarize_run(path)
