"""Run specs: presets, derived particle numbers, clear errors and warnings."""
import math

import pytest

from silodem.spec import SpecError, load_spec, number_fraction, parse_override


def test_case_b_number_fractions_match_the_paper():
    """Case B: chi_f = 0.02, 0.06, 0.16 are fine number fractions of about 0.25, 0.5, 0.75
    (paper Sec. II B), derived from the mass fraction with m = 4/3 pi r^3 rho."""
    for chi, nf in ((0.02, 0.25), (0.06, 0.5), (0.16, 0.75)):
        s = load_spec({"case": "B", "chi_f": chi, "n_particles": 4000})
        assert s.derived["fine_number_fraction"] == pytest.approx(nf, abs=0.02)
        assert s.derived["n_fine"] + s.derived["n_coarse"] == 4000
        assert s.derived["r_e_m"] == pytest.approx(chi * 5e-3 + (1 - chi) * 12.5e-3)
    assert number_fraction(0.0, 1, 2) == 0.0 and number_fraction(1.0, 1, 2) == 1.0


def test_preset_values_and_overrides():
    """Preset values fill unset keys; files, mappings and key=value overrides change them."""
    s = load_spec({"n_particles": 20000}, ["chi_f=0.16", "discharge.max_time=2.5", "contact.mu=0.3"])
    assert s["density"] == 2400.0 and s["r_fine"] == 1e-3 and s["orifice_radius"] == 1.5e-2
    assert s["chi_f"] == 0.16 and s["discharge"]["max_time"] == 2.5 and s["contact"]["mu"] == 0.3
    assert s["silo_radius"] == pytest.approx(2.5 * 1.5e-2)
    assert parse_override("a.b=[1, 2]") == {"a": {"b": [1, 2]}}


def test_fill_height_sizes_the_particle_count():
    """fill_height [m] gives N = 0.6 pi R_S^2 H / mean grain volume."""
    s = load_spec({"fill_height": 0.1, "chi_f": 1.0, "orifice_radius": 0.01, "silo_radius": 0.02})
    n = 0.6 * math.pi * 0.02**2 * 0.1 / (4 / 3 * math.pi * 1e-3**3)
    assert s.derived["n_particles"] == round(n)


@pytest.mark.parametrize("spec, pattern", [
    ({"chi_f": 1.5}, r"'chi_f' = 1.5 must be <= 1"),
    ({"chi_f": -0.1}, r"'chi_f' = -0.1 must be >= 0"),
    ({"r_fine": -1e-3}, r"'r_fine' = -0.001 must be > 0"),
    ({"density": 0}, r"'density' = 0 must be > 0"),
    ({"orifice_radius": 0.05, "silo_radius": 0.04}, r"'orifice_radius' = 0.05 m must be smaller than 'silo_radius'"),
    ({"silo_radius": 0.002, "orifice_radius": 0.0015}, r"'silo_radius' = 0.002 m is too small"),
    ({"dt_fraction": 0.2}, r"'dt_fraction' = 0.2 is above the safe limit"),
    ({"colour": "red"}, r"unknown key 'colour'"),
    ({"discharge": {"steady": 3}}, r"unknown key 'discharge.steady'"),
    ({"case": "C"}, r"'case' = 'C' is not a preset"),
    ({"discharge": {"unclog": "yes"}}, r"'discharge.unclog' = 'yes' must be true or false"),
    ({"probes": {"slab": [0.7, 0.3]}}, r"'probes.slab'"),
    ({"n_particles": 10, "fill_height": None}, r"fill of 10 grains is only"),
    ({"seed": 1.5}, r"'seed' = 1.5 must be an integer"),
    ({"case": ["A"]}, r"'case' = \['A'\] is not a preset; allowed: \['A', 'B'\]"),
    ({"case": {"A": 1}}, r"'case' = \{'A': 1\} is not a preset"),
    ({"fill": {"protocol": ["loose"]}}, r"'fill.protocol' = \['loose'\] is not allowed; allowed: \['loose', 'dense'\]"),
    ({"tangential_cap": {"total": 1}}, r"'tangential_cap' = \{'total': 1\} is not allowed"),
    ({"contact_reading": ["contact"]}, r"'contact_reading' = \['contact'\] is not allowed"),
])
def test_bad_specs_fail_with_the_key_and_value(spec, pattern):
    """Each invalid value fails before any work, naming the key, the value and what is allowed."""
    spec = {"n_particles": 2000, **spec}
    with pytest.raises(SpecError, match=pattern):
        load_spec(spec)


def test_n_particles_or_fill_height_exactly_one():
    with pytest.raises(SpecError, match="either 'n_particles' or 'fill_height'"):
        load_spec({})
    with pytest.raises(SpecError, match="only one of"):
        load_spec({"n_particles": 100, "fill_height": 0.1})


def test_dubious_choices_are_warnings():
    """R below 2.5 coarse diameters, a silo narrower than 2.5 R, a fill lower than 1.2 silo
    diameters: legal, but each gives a warning."""
    s = load_spec({"n_particles": 500, "orifice_radius": 0.006, "silo_radius": 0.012})
    text = " ".join(s.warnings)
    assert "clogging is likely" in text and "below 2.5 R" in text and "Janssen" in text
    assert load_spec({"n_particles": 200000}).warnings == ()


def test_spec_file_is_read_with_the_safe_loader(tmp_path):
    """YAML tags that would construct Python objects are refused, naming the file and line."""
    p = tmp_path / "bad.yaml"
    p.write_text("n_particles: 100\ncase: !!python/object/apply:os.system ['echo hacked']\n")
    with pytest.raises(SpecError, match=f"run spec {p} line 2, column 7: could not determine a constructor .*"
                                        "no Python tags"):
        load_spec(p)
    q = tmp_path / "ok.yaml"
    q.write_text("case: B\nchi_f: 0.06\nn_particles: 3000\n")
    assert load_spec(q)["density"] == 10000.0


def test_campaign_case_run_keys_merge_over_shared_ones():
    """A case's own ``run`` keys override the shared ones key by key (nested), and the fill
    spec of that case uses them too; the shared mapping is left untouched."""
    from siloflow.campaign import fill_spec, run_spec
    shared = {"discharge": {"transient_time": 0.05, "steady_crossings": 1000, "max_time": 0.6}}
    case = {"silo_radius": 0.25, "fill_height": 0.2, "orifice_radius": [0.05, 0.1],
            "run": {"discharge": {"transient_time": 0.15, "max_time": 3.0}}}
    spec = run_spec("B", case, shared, 0.16, 0.075, 2)
    assert spec["discharge"] == {"transient_time": 0.15, "steady_crossings": 1000, "max_time": 3.0}
    assert spec["orifice_radius"] == 0.075 and spec["seed"] == 2 and "run" not in spec
    assert shared["discharge"]["max_time"] == 0.6
    assert fill_spec("B", case, shared, 0.16, 2)["discharge"]["max_time"] == 3.0
    load_spec(spec)          # a valid silodem run spec


def test_exponent_numbers_are_numbers(tmp_path):
    """1e9, 5e-2 and 2E3 are numbers (YAML 1.2), not strings as YAML 1.1 reads them, in a file
    and in --set overrides; '1e' stays a string (and is refused as one)."""
    p = tmp_path / "s.yaml"
    p.write_text("n_particles: 2e3\norifice_radius: 5e-3\nsilo_radius: 1.25E-2\ncontact: {kn: 2e3}\n")
    s = load_spec(p, ["discharge.max_time=5e-1"])
    assert s["n_particles"] == 2000 and s["orifice_radius"] == 0.005 and s["silo_radius"] == 0.0125
    assert s["contact"]["kn"] == 2000.0 and s["discharge"]["max_time"] == 0.5
    with pytest.raises(SpecError, match="'chi_f' = '1e' must be a number"):
        load_spec(p, ["chi_f=1e"])


def test_yaml_errors_name_the_file_and_line(tmp_path):
    """A syntax error or a duplicate key (silently overwritten before) fails naming the file
    (or the override) and the line."""
    p = tmp_path / "s.yaml"
    p.write_text("n_particles: 2000\nchi_f: [0.5\n")
    with pytest.raises(SpecError, match=f"run spec {p} line 3"):
        load_spec(p)
    p.write_text("n_particles: 2000\ndischarge:\n  max_time: 1\n  max_time: 2\n")
    with pytest.raises(SpecError, match=f"run spec {p} line 4, column 3: duplicate key 'max_time'"):
        load_spec(p)
    with pytest.raises(SpecError, match="override 'chi_f={0.5' line 1"):
        load_spec({"n_particles": 2000}, ["chi_f={0.5"])
    p.write_bytes(bytes(range(128, 256)))
    with pytest.raises(SpecError, match=f"run spec {p} cannot be read as text"):
        load_spec(p)


def test_orifice_narrower_than_the_fine_grains_is_refused():
    """No grain can pass an orifice of radius <= r_fine: an error, not a clogging warning."""
    with pytest.raises(SpecError, match=r"'orifice_radius' = 0.001 m must be larger than 'r_fine' = 0.001 m"):
        load_spec({"n_particles": 2000, "orifice_radius": 1e-3, "silo_radius": 0.01})
    assert "clogging is likely" in " ".join(load_spec({"n_particles": 2000, "orifice_radius": 1.2e-3,
                                                      "silo_radius": 0.01}).warnings)


def test_eta_never_negative():
    """Past the target (the last chunk overshoots it) the ETA reads 0 s, not -0 s."""
    from types import SimpleNamespace
    from silodem.runner import _progress_text
    disc = SimpleNamespace(t=0.5, next_uid=120, steady_start=0.1, wall_s=10.0, wall_at_steady_start=2.0,
                           steady_crossings=105, reinserted=90)
    assert _progress_text(disc, 100).endswith("ETA 0 s")


def test_keys_added_later_leave_the_digests_of_older_files_alone():
    """A key of ADDED_KEYS at its default is not in the digests, so fills and checkpoints
    written before it existed (digests of the values without it) still match their spec;
    set to another value it is in both."""
    import json
    from silodem.spec import ADDED_KEYS
    base = {"case": "A", "chi_f": 0.5, "n_particles": 300, "orifice_radius": 5e-3, "silo_radius": 1e-2}
    spec = load_spec(base)
    before = {k: (dict(v) if isinstance(v, dict) else v) for k, v in spec.values.items()}
    for key in ADDED_KEYS:
        section, leaf = key.split(".")
        del before[section][leaf]
    assert spec.digest() == json.dumps(before, sort_keys=True)
    assert spec.values["fill"]["dt_fraction"] is None           # the values themselves keep it
    other = load_spec({**base, "fill": {"dt_fraction": 0.04}})
    assert json.loads(other.fill_digest())["fill"]["dt_fraction"] == 0.04
    assert other.digest() != spec.digest() and other.fill_digest() != spec.fill_digest()
