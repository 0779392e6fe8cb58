"""benchmarks/compare_peers.py: the same column and contact law handed to every code."""
import math
import re
import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import compare_peers as peers  # noqa: E402

PEERS = [c for c in peers.CODES if c != "silodem"]


@pytest.fixture(scope="module")
def kit_column():
    data, rs = peers.kit_packing()
    return data, rs, peers.column_parameters(data, rs)


DECKS = {("column", "lammps-hooke-history"): "lammps/column_hooke_history.in",
         ("column", "lammps-granular"): "lammps/column_granular.in",
         ("column", "liggghts"): "liggghts/column.in", ("silo", "liggghts"): "liggghts/discharge.in"}


@pytest.mark.parametrize("problem, code", list(DECKS))
def test_each_deck_gets_exactly_the_variables_it_uses(problem, code, kit_column, tmp_path):
    """Every ${VAR} of the code's input deck that the deck does not compute itself is passed
    on its command line, and every variable passed is used (a renamed variable cannot fall
    back to a deck's stale value); the deck is the one the command runs."""
    data, rs, par = kit_column
    given = peers.peer_vars(code, par, tmp_path / "x", 2, 10, 20, problem)
    text = (peers.KIT / DECKS[problem, code]).read_text()
    used = set(re.findall(r"\$\{(\w+)\}", text))
    computed = set(re.findall(r"^variable\s+(\w+)\s+equal", text, re.M))
    assert used - computed == set(given)
    assert (given["PZ"], given["NWARM"], given["NSTEPS"]) == (2, 10, 20) if problem == "column" else \
        (given["PX"], given["NTRANS"], given["NSTEADY"], given["SKIN"]) == (2, 10, 20, par["skin"])
    if peers.peer_command(code, given, 2, tmp_path / "log", problem) is not None:
        cmd = peers.peer_command(code, given, 2, tmp_path / "log", problem)
        assert cmd[cmd.index("-in") + 1] == str(peers.KIT / DECKS[problem, code])


def test_every_code_gets_the_papers_law_and_time_step(kit_column, tmp_path):
    """dt = t_c / 50 of the kit (3.1499e-6 s); the damping rates LAMMPS's gran/hooke/history
    multiplies by the reduced mass (m/2 for a pair, m at a wall) give back the absolute
    gamma_n = 0.03 and gamma_t = 0.02 N s/m of silodem and LIGGGHTS; the granular style gets
    them absolute, gamma_t as a fraction of gamma_n."""
    data, rs, par = kit_column
    m = 4.0 / 3.0 * math.pi * 1e-3**3 * 2400.0
    assert par["dt"] == pytest.approx(3.1499e-6, rel=1e-4)
    assert par["skin"] == pytest.approx(2e-4) and par["silo_radius"] == 22.5e-3
    hh = peers.peer_vars("lammps-hooke-history", par, "x", 1, 1, 1)
    assert hh["GN"] * m / 2 == pytest.approx(0.03) and hh["GT"] * m / 2 == pytest.approx(0.02)
    assert hh["GNW"] * m == pytest.approx(0.03) and hh["GTW"] * m == pytest.approx(0.02)
    gran = peers.peer_vars("lammps-granular", par, "x", 1, 1, 1)
    assert gran["ETAN"] == 0.03 and gran["ETAN"] * gran["XGT"] == pytest.approx(0.02)
    lig = peers.peer_vars("liggghts", par, "x", 1, 1, 1)
    assert (lig["GN"], lig["GT"], lig["KN"], lig["MU"]) == (0.03, 0.02, 2000.0, 0.55)
    assert lig["KT"] == pytest.approx(2000.0 * 2 / 7)


def test_data_file_holds_every_grain_exactly_inside_its_box(kit_column, tmp_path):
    data, rs, _ = kit_column
    path = tmp_path / "column.data"
    peers.write_data_file(path, data, rs)
    head, atoms = path.read_text().split("Atoms\n\n")
    rows = np.array([[float(v) for v in ln.split()] for ln in atoms.splitlines() if ln.strip()])
    assert f"{len(data)} atoms" in head
    np.testing.assert_array_equal(rows[:, 0], np.arange(1, len(data) + 1))
    np.testing.assert_array_equal(rows[:, 2], 2 * data[:, 3])
    np.testing.assert_array_equal(rows[:, 4:], data[:, :3])
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = [tuple(map(float, re.search(rf"(\S+) (\S+) {a}lo {a}hi", head).groups()))
                                          for a in "xyz"]
    lo, hi = rows[:, 4:] - data[:, 3:], rows[:, 4:] + data[:, 3:]
    assert xlo < lo[:, 0].min() and hi[:, 0].max() < xhi and ylo < lo[:, 1].min() and hi[:, 1].max() < yhi
    assert zlo < 0.0 and hi[:, 2].max() < zhi


def test_two_sizes_of_grain_are_refused():
    data, rs = peers.kit_packing()
    data = data.copy()
    data[0, 3] = 1.5e-3
    with pytest.raises(SystemExit, match="one grain size"):
        peers.column_parameters(data, rs)


def test_the_log_of_the_timed_run_gives_the_speed_and_contacts():
    """The second run's 'Loop time' line and its last thermo row (contacts summed over atoms)."""
    log = """Step Atoms KinEng c_ncontacts
       0    10000    0     41000
    1000    10000    1.5e-09     42000
Loop time of 9.5 on 1 procs for 1000 steps with 10000 atoms
Step Atoms KinEng c_ncontacts
    1000    10000    1.5e-09     42000
    5000    10000    1.2e-09     42080
Loop time of 20 on 2 procs for 4000 steps with 10000 atoms
"""
    speed, contacts = peers.parse_log(log)
    assert speed == 10000 * 4000 / 20 and contacts == pytest.approx(4.208)
    with pytest.raises(RuntimeError, match="Loop time"):
        peers.parse_log("ERROR: Lost atoms")


def test_silodem_side_reports_its_speed_and_the_columns_contacts(kit_column, tmp_path, capsys):
    """The column at rest keeps its contacts: about 4.2 a grain in the kit's packing (the peers
    count 4.20-4.21 at the same steps)."""
    data, rs, _ = kit_column
    (case, _, _), = peers.prepare_cases(["column"], ["10k"], tmp_path).values()
    peers.measure_silodem(case, 1, 10, 20)
    fields = dict(kv.split("=") for kv in capsys.readouterr().out.split())
    assert float(fields["particle_steps_per_s"]) > 0
    assert 4.0 < float(fields["contacts_per_grain"]) < 4.4


def test_the_silo_case_opens_the_orifice_and_refeeds_in_both_codes(kit_column, tmp_path):
    """The silo problem: LIGGGHTS's box runs from the re-feeding plane 20 mm below the plate to
    20 mm above the packing (periodic in z in its deck), its plate mesh has the orifice's
    radius inside and the silo's outside; silodem's case names the same orifice and top."""
    data, rs, _ = kit_column
    (case, folder, _), = peers.prepare_cases(["silo"], ["10k"], tmp_path).values()
    top = float((data[:, 2] + data[:, 3]).max())
    head = (folder / "packing.data").read_text().split("Atoms")[0]
    zlo, zhi = map(float, re.search(r"(\S+) (\S+) zlo zhi", head).groups())
    assert zlo == -0.02 and zhi == pytest.approx(top + 0.02)
    vertices = np.array([[float(v) for v in ln.split()[1:]] for ln in (folder / "bottom.stl").read_text().splitlines()
                         if ln.strip().startswith("vertex")])
    radius = np.hypot(vertices[:, 0], vertices[:, 1])
    assert radius.min() == pytest.approx(7.5e-3) and radius.max() == pytest.approx(rs + 1e-3)
    assert np.all(vertices[:, 2] == 0.0)
    side = np.array([[float(v) for v in ln.split()[1:]] for ln in (folder / "cyl.stl").read_text().splitlines()
                     if ln.strip().startswith("vertex")])
    assert np.hypot(side[:, 0], side[:, 1]).min() >= rs and side[:, 2].max() == pytest.approx(top + 0.019)
    with np.load(case) as f:
        assert float(f["orifice_radius"]) == 7.5e-3 and float(f["ztop"]) == pytest.approx(top + 0.02)


def test_the_1e5_packing_is_the_paper_point_a_at_chi_f_1_with_its_provenance(tmp_path, monkeypatch):
    """make_paper_packing pours point A, chi_f = 1, seed 1 of config/paper_points.yaml (case A's
    pure fines in the 32.2 mm silo) and saves the settled grains with the spec, the revision
    and the fill's wall time; the silodem fill itself is replaced by a stand-in here."""
    import json
    import types
    import silodem.filling

    poured = []

    def stand_in(spec):
        poured.append(spec)
        grains = np.column_stack([np.zeros(3), np.zeros(3), np.arange(1, 4) * 2e-3])
        return types.SimpleNamespace(system=types.SimpleNamespace(positions=grains, radii=np.full(3, 1e-3),
                                                                  n_particles=3))

    monkeypatch.setattr(silodem.filling, "make_fill", stand_in)
    path = tmp_path / "column.npz"
    peers.make_paper_packing(path)
    (spec,) = poured
    assert [spec[k] for k in ("case", "chi_f", "seed", "silo_radius", "orifice_radius")] == ["A", 1.0, 1, 0.0322, 0.015]
    assert spec["fill_height"] == 0.2575
    with np.load(path) as f:
        assert f["positions"].shape == (3, 3) and float(f["silo_radius"]) == 0.0322
        info = json.loads(str(f["provenance"]))
    assert info["fill_spec"]["chi_f"] == 1.0 and info["git_revision"] and "fill_wall_s" in info
    assert sorted(p.name for p in tmp_path.iterdir()) == ["column.npz"]
