"""The state file format of fills and checkpoints: data only (no pickles), versioned, every
attribute restored exactly, unsupported attributes refused at save time."""
import json
import pickle

import numpy as np
import pytest

from conftest import assert_same_fill
from silodem import state
from silodem.checkpoint import StateFileError, load_state, save_state
from silodem.discharge import Discharge
from silodem.filling import make_fill
from silodem.spec import load_spec

SMALL = {"case": "A", "chi_f": 0.5, "n_particles": 300, "orifice_radius": 5.0e-3, "silo_radius": 10.0e-3,
         "discharge": {"steady_crossings": 50, "transient_mass_fraction": 0.05}, "seed": 5}


@pytest.fixture(scope="module")
def spec():
    return load_spec(SMALL)


@pytest.fixture(scope="module")
def fill_file(spec, tmp_path_factory):
    path = tmp_path_factory.mktemp("fill") / "small.fill"
    save_state(path, "fill", spec.fill_digest(), make_fill(spec))
    return path


def running(spec, fill_file, chunks=15):
    disc = Discharge(spec, load_state(fill_file, "fill", spec.fill_digest()))
    for _ in range(chunks):
        disc.run_chunk()
    return disc


def assert_same(a, b, path="state"):
    """a and b equal in type and value, recursively through vars(), exactly (NaN == NaN)."""
    assert type(a) is type(b), path
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, path
        np.testing.assert_array_equal(a, b, err_msg=path)
    elif isinstance(a, np.random.Generator):
        assert_same(a.bit_generator.state, b.bit_generator.state, path + ".bit_generator.state")
    elif isinstance(a, dict):
        assert list(a) == list(b), path
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for k, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{k}]")
    elif hasattr(a, "__dict__"):
        assert_same(vars(a), vars(b), path)
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b), path
    else:
        assert a == b, path


def finished(disc, spec):
    """Run the Discharge ``disc`` to its end; its run file's dataset without timing attributes."""
    from silodem.output import TIMING_ATTRS, build_dataset
    while disc.status == "running":
        disc.run_chunk()
    ds = build_dataset(disc, spec, 0.0)
    for key in TIMING_ATTRS:
        ds.attrs.pop(key, None)
    return ds


def test_discharge_round_trip_goes_on_to_the_same_run_file(spec, fill_file, tmp_path):
    """A running discharge (crossings, probes, clogs, the Generator, the System with its walls
    and contact law) saved and loaded goes on to the run file of the one never saved, and so
    does a second copy loaded from the same file."""
    import xarray as xr
    disc = running(spec, fill_file, chunks=60)
    assert disc.crossings and disc.probes
    path = tmp_path / "run.checkpoint"
    save_state(path, "checkpoint", spec.digest(), {"run": disc, "fill_wall_s": 1.5})
    back = load_state(path, "checkpoint", spec.digest())
    assert back["fill_wall_s"] == 1.5
    reference = finished(disc, spec)
    assert reference.attrs["status"] == "completed" and reference.sizes["crossing"] > 50
    xr.testing.assert_identical(finished(back["run"], spec), reference)


def test_a_clog_holding_nan_comes_back(spec, fill_file, tmp_path):
    """A clog record is a tuple holding a NaN (a clog not yet cleared): it comes back equal."""
    disc = running(spec, fill_file, chunks=1)
    disc.clogs.append((0.01, float("nan"), 3))
    path = tmp_path / "run.checkpoint"
    save_state(path, "checkpoint", spec.digest(), {"run": disc})
    assert_same(load_state(path, "checkpoint", spec.digest())["run"].clogs, disc.clogs)


def test_state_files_hold_no_pickles_and_old_pickles_run_nothing(spec, fill_file, tmp_path):
    """The file is an npz archive that numpy loads with allow_pickle=False; a pickle (the old
    format, or a malicious file named .fill) is refused without running the code it holds."""
    with np.load(fill_file, allow_pickle=False) as npz:
        header = json.loads(bytes(npz[state.HEADER]).decode())
        assert header["format"] == state.FORMAT and header["version"] == state.VERSION
        assert header["kind"] == "fill"
    marker = tmp_path / "pwned"

    class Evil:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    evil = tmp_path / "shared.fill"
    evil.write_bytes(pickle.dumps({"magic": "silodem-state-v1", "kind": "fill", "digest": "", "state": Evil()}))
    with pytest.raises(StateFileError, match="not a usable silodem fill file.*not an npz archive"):
        load_state(evil, "fill")
    assert not marker.exists()


def test_version_kind_and_spec_are_checked_on_load(spec, fill_file, tmp_path):
    """Another format version, a checkpoint given as a fill and a fill of another spec are
    refused, each saying what to do."""
    newer = tmp_path / "newer.fill"
    with np.load(fill_file, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    header = json.loads(bytes(arrays[state.HEADER]).decode())
    header["version"] = state.VERSION + 1
    arrays[state.HEADER] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    with open(newer, "wb") as f:
        np.savez(f, **arrays)
    with pytest.raises(StateFileError, match=f"state format version {state.VERSION + 1}; this silodem reads "
                                             f"versions 1 to {state.VERSION}"):
        load_state(newer, "fill")
    with pytest.raises(StateFileError, match="is a silodem fill file, not a checkpoint file"):
        load_state(fill_file, "checkpoint")
    with pytest.raises(StateFileError, match="different run spec; make one for this spec with 'silodem fill'"):
        load_state(fill_file, "fill", load_spec({**SMALL, "chi_f": 0.4}).fill_digest())
    with pytest.raises(FileNotFoundError, match="fill file .* not found"):
        load_state(tmp_path / "missing.fill", "fill")


@pytest.mark.parametrize("damage", ["zeroed", "flipped"])
def test_bytes_overwritten_anywhere_are_refused_as_a_bad_file(fill_file, tmp_path, damage):
    """64 bytes zeroed or with every bit flipped at any of 300 places of a fill file (its
    archive directory, a member's header, its data), wherever that changes them: loading
    refuses it with StateFileError, never another exception (a member's header is parsed by
    numpy with ast.literal_eval)."""
    data = fill_file.read_bytes()
    bad = tmp_path / "bad.fill"
    for at in np.linspace(0, len(data) - 64, 300).astype(int):
        old = data[at:at + 64]
        new = bytes(64) if damage == "zeroed" else bytes(b ^ 0xFF for b in old)
        if new == old:
            continue
        bad.write_bytes(data[:at] + new + data[at + 64:])
        with pytest.raises(StateFileError, match="not a usable silodem fill file"):
            load_state(bad, "fill")


@pytest.mark.parametrize("value, kind", [({1, 2}, "builtins.set"), (object(), "builtins.object"),
                                         (np.array([None]), "dtype object"), ({1: 2}, "dict key 1"),
                                         (lambda: 0, "builtins.function"),
                                         ({"a": {"b": np.ones(1)}, "a.b": np.ones(1)}, "two arrays")])
def test_unsupported_attribute_fails_at_save_time_naming_it(spec, fill_file, tmp_path, value, kind):
    """A new attribute of a type the format cannot store fails when saving, naming its path
    and type, instead of being dropped; nothing is written."""
    disc = running(spec, fill_file, chunks=1)
    disc.new_thing = {"inner": [value]}
    path = tmp_path / "x.checkpoint"
    with pytest.raises(state.UnsupportedStateError, match=r"state\.run\.new_thing\.inner\[0\].*" + kind):
        save_state(path, "checkpoint", spec.digest(), {"run": disc})
    assert not path.exists() and not list(tmp_path.iterdir())


def test_shared_reference_is_refused(spec, fill_file):
    """Two attributes holding one array would come back as two copies: refused at save time."""
    disc = running(spec, fill_file, chunks=1)
    disc.species_alias = disc.species
    with pytest.raises(state.UnsupportedStateError, match=r"state\.species_alias is the same ndarray object "
                                                          r"as state\.species"):
        state.to_bytes("checkpoint", "", disc)


def test_pour_resumed_from_a_saved_state_makes_the_same_fill(tmp_path):
    """A layered fill (3 layers) saved mid-pour and resumed in a fresh object ends with the
    same settled fill, bit for bit (apart from the wall time), as the one poured through."""
    from silodem.filling import Pour

    spec = load_spec({**SMALL, "fill": {"layers": 3}})
    pour = Pour(spec)
    while pour.layer < 2:
        pour.run_chunk()
    path = tmp_path / "pour.checkpoint"
    save_state(path, "fill checkpoint", spec.fill_digest(), pour)
    resumed = load_state(path, "fill checkpoint", spec.fill_digest())
    for p in (pour, resumed):
        while p.status != "settled":
            p.run_chunk()
    a, b = pour.fill(), resumed.fill()
    assert a.system.n_particles == spec.derived["n_particles"]
    assert_same_fill(a, b)
    with pytest.raises(StateFileError, match="is a silodem fill checkpoint file, not a fill file"):
        load_state(path, "fill")


def test_version_1_fill_with_wall_springs_per_grain_is_upgraded_on_load(spec, fill_file, tmp_path):
    """A version 1 fill or checkpoint written before the wall springs were kept per listed
    slot holds them per slot and grain, (S, 3, N), and the overlaps (S, N): loading it gives
    the same springs and overlaps in the listed slots, and the discharge goes on as from the
    new file, bit for bit; a version 1 fill without the insertion packing fraction gets None
    (the spec's value); the same layout stated as the current version is not upgraded."""
    fill = load_state(fill_file, "fill", spec.fill_digest())
    sim = fill.system
    assert np.count_nonzero(sim._wsp) > 10           # grains resting on the floor and the wall
    n, slots = sim.n_particles, sim._wtype.size
    particle = np.repeat(np.arange(n), np.diff(sim._wstart))
    whist, wdel = np.zeros((slots, 3, n)), np.zeros((slots, n))
    whist[sim._wslot, :, particle] = sim._wsp.T
    wdel[sim._wslot, particle] = sim._wdel
    old = load_state(fill_file, "fill", spec.fill_digest())
    old.system._whist, old.system._wdel = whist, wdel
    del old.system._wsp
    del old.insert_packing_fraction
    path = tmp_path / "old.fill"
    with open(path, "wb") as f:
        state.dump(f, "fill", spec.fill_digest(), old, version=1)
    back = load_state(path, "fill", spec.fill_digest())
    assert back.insert_packing_fraction is None and "_whist" not in vars(back.system)
    current = tmp_path / "current.fill"
    save_state(current, "fill", spec.fill_digest(), old)
    assert "_whist" in vars(load_state(current, "fill", spec.fill_digest()).system)
    for key, value in sim.wall_contacts().items():
        np.testing.assert_array_equal(back.system.wall_contacts()[key], value, err_msg=key)
    a, b = Discharge(spec, fill), Discharge(spec, back)
    for _ in range(40):
        a.run_chunk()
        b.run_chunk()
    np.testing.assert_array_equal(a.sim.positions, b.sim.positions)


def test_version_1_checkpoint_without_later_counters_resumes(spec, fill_file, tmp_path):
    """A version 1 discharge checkpoint written before the crossings through the plate and the
    fill's insertion packing fraction were recorded resumes with 0 and NaN for them."""
    import math
    run = Discharge(spec, load_state(fill_file, "fill", spec.fill_digest()))
    run.run_chunk()
    del run.crossings_outside_orifice, run.fill_insert_packing_fraction
    path = tmp_path / "old.checkpoint"
    with open(path, "wb") as f:
        state.dump(f, "checkpoint", spec.digest(), {"run": run}, version=1)
    back = load_state(path, "checkpoint", spec.digest())["run"]
    assert back.crossings_outside_orifice == 0 and math.isnan(back.fill_insert_packing_fraction)
    back.run_chunk()
    assert back.steps_run > run.steps_run


def test_the_same_spec_makes_the_same_fill_file_arrays(spec, fill_file, tmp_path):
    """A fill made again from the same spec and seed stores the same bytes in every array of
    its file (no uninitialised buffer is saved)."""
    again = tmp_path / "again.fill"
    save_state(again, "fill", spec.fill_digest(), make_fill(spec))
    with np.load(fill_file, allow_pickle=False) as a, np.load(again, allow_pickle=False) as b:
        assert a.files == b.files
        different = [k for k in a.files if k != state.HEADER and a[k].tobytes() != b[k].tobytes()]
    assert different == []
