"""Run specifications: one silo-discharge run per (case, chi_f, R, seed), validated up front.

A spec is a small nested mapping (YAML, read with ``SpecLoader``: PyYAML's safe loader, which
builds no Python objects, plus YAML 1.2 numbers such as 1e9 and 5e-2, which YAML 1.1 reads as
strings, and duplicate keys refused): the paper's cases A and B
are presets (silodem.presets) and any value can be overridden.  ``load_spec`` merges preset,
defaults, file and ``key.sub=value`` overrides, rejects unknown keys and bad values with one
message naming the key, the value and what is allowed, and derives the particle numbers from
the fine mass fraction.  Physically dubious but legal choices become warnings (kept in the
output's metadata).

Contact readings: the paper gives k_n, k_t, gamma_n, gamma_t, mu without saying whether they
act per contact or per material.  'contact' (default, as LIGGGHTS takes them) uses them in
every contact.  'yade_series' reads them as material values combined the way YADE (the paper's
code) does for two bodies: stiffnesses and damping coefficients in series, x1 x2 / (x1 + x2),
and friction as the smaller of the two; for two grains of one material that halves k and gamma
(k_n = 1000 N/m, gamma_n = 0.015 N s/m) and keeps mu.  Walls are a material of their own
(``wall_contact``, default the grains' values) combined with the grains' in the same way.
"""
from __future__ import annotations

import copy
import json
import math
import pathlib
import re
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import yaml

from .params import MAX_DT_FRACTION, TANGENTIAL_CAPS, ContactParams, contact_time
from .presets import CASES

#: Every key a spec may hold, with its default (None: derived or taken from the case preset).
DEFAULTS = {
    "case": "A",                  # preset of the material: 'A' or 'B'
    "chi_f": 0.5,                 # fine mass fraction [-]
    "density": None,              # grain density [kg/m^3] (preset)
    "r_fine": None,               # fine radius [m] (preset)
    "r_coarse": None,             # coarse radius [m] (preset)
    "orifice_radius": None,       # R [m] (preset: the paper's simulated R)
    "silo_radius": None,          # R_S [m] (default 2.5 R)
    "n_particles": None,          # total number of grains (or give fill_height)
    "fill_height": None,          # settled fill height [m] used to size n_particles (SIZING_PACKING_FRACTION)
    "contact": {"kn": 2000.0, "kt": 2000.0 * 2 / 7, "gamma_n": 0.03, "gamma_t": 0.02, "mu": 0.55},
    # particle-wall values (None: the particle value); e.g. wall_contact.mu = 0 for smooth walls
    "wall_contact": {"kn": None, "kt": None, "gamma_n": None, "gamma_t": None, "mu": None},
    "contact_reading": "contact",  # 'contact': the values above act in each contact (the
                                   # paper's numbers as contact values); 'yade_series': they are
                                   # material values combined as YADE does (module doc)
    "tangential_cap": "elastic",   # 'elastic' (YADE/LIGGGHTS) or 'total' (the paper's literal law)
    "polydispersity": 0.0,        # radii uniform in r_species x [1 - p, 1 + p] (0: two sizes)
    "gravity": 9.81,              # [m/s^2]
    "dt_fraction": 0.02,          # dt / t_c of the lightest pair
    "seed": 1,
    "chunk_steps": 200,           # steps between Python-level checks (reinsertion, probes, ...)
    "fill": {
        "insert_packing_fraction": 0.3,   # volume fraction of the random loose insertion
        "ke_threshold": 1.0e-4,           # settled when mean KE per grain < this x m g r (means)
        "max_time": 10.0,                 # [s] simulated settling time before giving up
        "max_impact_overlap": 0.1,        # speed cap while filling: impact overlap / r_fine
        "protocol": "loose",              # 'loose', or 'dense': settle without friction, then
                                          # restore it and settle again (silodem.filling doc)
        "layers": 1,                      # poured in this many layers, each just above the
                                          # grains already in (1: all at once; silodem.filling doc)
        "dt_fraction": None,              # dt / t_c while pouring and settling (None: the
                                          # run's dt_fraction); the discharge steps at dt_fraction
    },
    "discharge": {
        "transient_mass_fraction": 0.1,   # crossed mass (x silo contents) excluded as start-up
        "transient_time": None,           # [s] if set: the start-up lasts this long instead
        "transient_rate_bin": None,       # [s] if set: the start-up ends when the crossing rate
                                          # stops rising, judged in bins this long (silodem.discharge)
        "transient_rate_min_crossings": 400,  # crossings the earlier interval of that test must
                                          # hold (400: its rate known to 5 %)
        "steady_crossings": 2000,         # stop after this many crossings in the steady window
        "max_time": 10.0,                 # [s] simulated discharge time limit (stop rule too)
        "clog_time": 0.25,                # [s] without a crossing = clog
        "unclog": False,                  # after a clog: kick the grains near the orifice and go on
        "unclog_speed": 0.1,              # [m/s] magnitude of the random unclogging kicks
        "max_clogs": 5,                   # with unclog: give up after this many clogs
        "reinsert_depth": None,           # [m] reinsert below z = -depth (default 5 r_coarse)
        "reinsertion": True,              # false: the column drains (grains below are parked)
        "drain_min_height": None,         # [m] without reinsertion: stop when the free surface
                                          # falls below this (default 2 R, one orifice diameter)
        "skin_fraction": None,            # Verlet skin of the discharge / smallest radius (None:
                                          # the fill's, 0.2; a performance setting, no physics)
    },
    "probes": {
        "interval": 0.002,                # [s] simulated time between bulk samples
        "slab": [0.35, 0.65],             # slab [z_lo, z_hi] as fractions of the settled fill height
    },
    "checks": {"max_overlap_fraction": 0.5},  # stop if an overlap exceeds this x radius
    "checkpoint": {"interval_wall_s": 60.0},  # [s] wall time between checkpoints
    "output": {"snapshot_interval": None},    # [s] simulated time between snapshots (None: off)
}

#: keys added after fills and checkpoints were first written, with the default that gives the
#: behaviour from before them: left at it, a key is not part of the digests, so that those
#: files still match their spec
ADDED_KEYS = {"fill.dt_fraction": None, "discharge.skin_fraction": None}

#: sections that move no result: how often a job saves its state (a run stopped and resumed
#: from its checkpoint ends as the uninterrupted run does)
NON_RESULT_SECTIONS = ("checkpoint",)
#: keys the settled fill does not depend on: the orifice, the discharge's rules, its probes and
#: output, the blow-up guard (it stops a fill, never changes one that ends) and the sections of
#: NON_RESULT_SECTIONS
NOT_OF_FILL = ("orifice_radius", "discharge", "probes", "checks", "output", *NON_RESULT_SECTIONS)

SPECIES = ("fine", "coarse")
CONTACT_KEYS = ("kn", "kt", "gamma_n", "gamma_t", "mu")
CONTACT_READINGS = ("contact", "yade_series")
FILL_PROTOCOLS = ("loose", "dense")
MAX_POLYDISPERSITY = 0.2
#: volume fraction [-] that sizes a fill: fill_height <-> n_particles, the compaction a poured
#: layer is expected to undergo (silodem.filling)
SIZING_PACKING_FRACTION = 0.6


class SpecError(ValueError):
    """A run spec with an unknown key or an invalid value."""


@dataclass(frozen=True)
class RunSpec:
    """A validated spec (``values``, nested dict) with its derived quantities and warnings."""

    values: dict
    derived: dict
    warnings: tuple

    def __getitem__(self, key):
        return self.values[key]

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.values, sort_keys=True)

    def _digest_values(self) -> dict:
        """The values without the keys of ADDED_KEYS left at their defaults."""
        out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in self.values.items()}
        for key, default in ADDED_KEYS.items():
            section, leaf = key.split(".")
            if out[section][leaf] == default:
                del out[section][leaf]
        return out

    def digest(self) -> str:
        """Stable text of the values, used to match checkpoints and fills to their spec."""
        return json.dumps(self._digest_values(), sort_keys=True)

    def result_values(self) -> dict:
        """The values a run's results depend on: those of ``digest`` without the sections of
        NON_RESULT_SECTIONS."""
        return {k: v for k, v in self._digest_values().items() if k not in NON_RESULT_SECTIONS}

    def fill_values(self) -> dict:
        """The values the settled fill depends on: those of ``digest`` without NOT_OF_FILL."""
        return {k: v for k, v in self._digest_values().items() if k not in NOT_OF_FILL}

    def fill_digest(self) -> str:
        """Stable text of ``fill_values``, used to match a fill to the runs that start from it."""
        return json.dumps(self.fill_values(), sort_keys=True)


class SpecLoader(yaml.SafeLoader):
    """yaml.SafeLoader with YAML 1.2 floats (1e9, 5e-2) and duplicate mapping keys refused."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


SpecLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)[eE][-+]?[0-9]+$"), list("-+.0123456789"))


def read_yaml(text: str, where: str):
    """Parse ``text`` with SpecLoader; a syntax error, a Python tag or a duplicate key raises
    SpecError naming ``where`` and the line."""
    try:
        return yaml.load(text, Loader=SpecLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        at = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = exc.problem or exc.context
        if problem.startswith("could not determine a constructor"):
            problem += " (only plain YAML values are allowed: no Python tags)"
        raise SpecError(f"{where}{at}: {problem}") from None
    except yaml.YAMLError as exc:
        raise SpecError(f"{where}: {exc}") from None


def _merge(base: dict, extra: dict, where: str = "") -> dict:
    out = copy.deepcopy(base)
    for key, value in extra.items():
        path = f"{where}{key}"
        if key not in base:
            allowed = ", ".join(sorted(base))
            raise SpecError(f"unknown key '{path}' in run spec; allowed here: {allowed}")
        if isinstance(base[key], dict):
            if not isinstance(value, dict):
                raise SpecError(f"'{path}' must be a mapping with keys {sorted(base[key])}, got {value!r}")
            out[key] = _merge(base[key], value, path + ".")
        else:
            out[key] = value
    return out


def parse_override(text: str) -> dict:
    """'discharge.max_time=2.5' -> {'discharge': {'max_time': 2.5}} (value parsed as YAML)."""
    if "=" not in text:
        raise SpecError(f"override {text!r} must look like key=value or section.key=value")
    key, raw = text.split("=", 1)
    value = read_yaml(raw, f"override {text!r}")
    out = value
    for part in reversed(key.strip().split(".")):
        out = {part: out}
    return out


def load_spec(source=None, overrides=()) -> RunSpec:
    """Validated RunSpec from a YAML file path, a mapping or None, plus override strings."""
    if source is None:
        data = {}
    elif isinstance(source, Mapping):
        data = copy.deepcopy(dict(source))
    else:
        path = pathlib.Path(source)
        if not path.is_file():
            raise SpecError(f"run spec file {path} not found")
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise SpecError(f"run spec {path} cannot be read as text: {exc}") from None
        data = read_yaml(text, f"run spec {path}") or {}
        if not isinstance(data, dict):
            raise SpecError(f"run spec {path} must be a YAML mapping, got {type(data).__name__}")
    for text in overrides:
        data = _deep_update(data, parse_override(text))
    values = _merge(DEFAULTS, data)
    return _validate(values)


def _deep_update(a: dict, b: dict) -> dict:
    out = copy.deepcopy(a)
    for k, v in b.items():
        out[k] = _deep_update(out.get(k, {}), v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _number(values, key, low=None, high=None, low_open=True, integer=False):
    """Check values[key] (dotted path) is a number in range; returns it as float/int."""
    node, leaf = _node(values, key)
    v = node[leaf]
    kind = "an integer" if integer else "a number"
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not float(v).is_integer()):
        raise SpecError(f"'{key}' = {v!r} must be {kind}")
    if not math.isfinite(v):
        raise SpecError(f"'{key}' = {v!r} must be finite")
    if low is not None and (v <= low if low_open else v < low):
        raise SpecError(f"'{key}' = {v!r} must be {'>' if low_open else '>='} {low}")
    if high is not None and v > high:
        raise SpecError(f"'{key}' = {v!r} must be <= {high}")
    node[leaf] = int(v) if integer else float(v)
    return node[leaf]


def _choice(node, key, allowed, where=""):
    if not isinstance(node[key], str) or node[key] not in allowed:
        raise SpecError(f"'{where}{key}' = {node[key]!r} is not allowed; allowed: {list(allowed)}")


def contact_laws(v: dict) -> tuple[ContactParams, ContactParams]:
    """(particle-pair law, particle-wall law) of validated spec values, after the contact
    reading (module doc) and with the spec's tangential cap."""
    grain = {k: float(v["contact"][k]) for k in CONTACT_KEYS}
    wall = {k: grain[k] if v["wall_contact"][k] is None else float(v["wall_contact"][k]) for k in CONTACT_KEYS}
    if v["contact_reading"] == "yade_series":
        def series(a, b):
            return a * b / (a + b) if a + b > 0 else 0.0

        wall = {k: series(grain[k], wall[k]) for k in CONTACT_KEYS[:4]} | {"mu": min(grain["mu"], wall["mu"])}
        grain = {k: series(grain[k], grain[k]) for k in CONTACT_KEYS[:4]} | {"mu": grain["mu"]}
    cap = v["tangential_cap"]
    return ContactParams(**grain, tangential_cap=cap), ContactParams(**wall, tangential_cap=cap)


def number_fraction(chi_f: float, m_fine: float, m_coarse: float) -> float:
    """Fine number fraction n_f = (chi_f/m_f) / (chi_f/m_f + (1 - chi_f)/m_c)."""
    a, b = chi_f / m_fine, (1.0 - chi_f) / m_coarse
    return a / (a + b)


#: The keys a case preset fills when the spec leaves them None (silodem.presets).
PRESET_KEYS = ("density", "r_fine", "r_coarse", "orifice_radius")

#: Range rules of the spec's numbers, checked in this order: dotted key, then the keywords of
#: ``_number`` (default low=0, exclusive); ``optional``: None is allowed (the key is off).
NUMBER_RULES = (
    ("chi_f", dict(high=1, low_open=False)),
    ("silo_radius", {}),
    *((f"contact.{k}", dict(low_open=k == "kn")) for k in CONTACT_KEYS),
    *((f"wall_contact.{k}", dict(low_open=k == "kn", optional=True)) for k in CONTACT_KEYS),
    ("polydispersity", dict(low_open=False, high=MAX_POLYDISPERSITY)),
    ("gravity", {}),
    ("dt_fraction", {}),
    ("fill.dt_fraction", dict(optional=True)),
    ("seed", dict(low_open=False, integer=True)),
    ("chunk_steps", dict(integer=True)),
    ("fill.insert_packing_fraction", dict(high=0.45)),
    ("fill.ke_threshold", {}),
    ("fill.max_time", {}),
    ("fill.max_impact_overlap", dict(high=1)),
    ("fill.layers", dict(low=1, low_open=False, integer=True)),
    ("discharge.transient_mass_fraction", dict(low_open=False)),
    ("discharge.transient_time", dict(low_open=False, optional=True)),
    ("discharge.transient_rate_min_crossings", dict(low=1, low_open=False, integer=True)),
    ("discharge.transient_rate_bin", dict(optional=True)),
    ("discharge.skin_fraction", dict(high=1, optional=True)),
    ("discharge.steady_crossings", dict(integer=True)),
    ("discharge.max_time", {}),
    ("discharge.clog_time", {}),
    ("discharge.unclog_speed", {}),
    ("discharge.max_clogs", dict(integer=True)),
    ("discharge.drain_min_height", dict(low_open=False)),
    ("discharge.reinsert_depth", {}),
    ("probes.interval", {}),
    ("checks.max_overlap_fraction", dict(high=1)),
    ("checkpoint.interval_wall_s", {}),
    ("output.snapshot_interval", dict(optional=True)),
)

#: Choices among named values: dotted key, allowed values.
CHOICE_RULES = (("contact_reading", CONTACT_READINGS), ("tangential_cap", TANGENTIAL_CAPS),
                ("fill.protocol", FILL_PROTOCOLS))
#: Switches that must be true or false.
BOOLEAN_KEYS = ("discharge.unclog", "discharge.reinsertion")


def _node(values: dict, key: str) -> tuple[dict, str]:
    """(the mapping holding dotted ``key``, its last part)."""
    *parents, leaf = key.split(".")
    for part in parents:
        values = values[part]
    return values, leaf


def _validate(v: dict) -> RunSpec:
    """Fill the case's presets and the defaults that depend on other keys, check every rule
    (NUMBER_RULES, CHOICE_RULES, BOOLEAN_KEYS, then the relations between keys) and derive
    the grain counts, masses, contact times and time step.  Raises SpecError naming the key."""
    if not isinstance(v["case"], str) or v["case"] not in CASES:
        raise SpecError(f"'case' = {v['case']!r} is not a preset; allowed: {sorted(CASES)}")
    for key in PRESET_KEYS:
        if v[key] is None:
            v[key] = CASES[v["case"]][key]
        _number(v, key, low=0)
    _fill_dependent_defaults(v)
    for key, rule in NUMBER_RULES:
        rule = dict(rule)
        node, leaf = _node(v, key)
        if rule.pop("optional", False) and node[leaf] is None:
            continue
        _number(v, key, **{"low": 0, **rule})
    for key, allowed in CHOICE_RULES:
        node, leaf = _node(v, key)
        _choice(node, leaf, allowed, key[:-len(leaf)])
    for key in BOOLEAN_KEYS:
        node, leaf = _node(v, key)
        if not isinstance(node[leaf], bool):
            raise SpecError(f"'{key}' = {node[leaf]!r} must be true or false")
    _check_relations(v)
    derived, warnings = _derive(v)
    return RunSpec(values=v, derived=derived, warnings=tuple(warnings))


def _fill_dependent_defaults(v: dict) -> None:
    """Defaults that follow from other keys: R_S = 2.5 R, the drain's stop height 2 R, the
    reinsertion depth 5 r_c."""
    R, rc = v["orifice_radius"], v["r_coarse"]
    if v["silo_radius"] is None:
        v["silo_radius"] = 2.5 * R
    if v["discharge"]["drain_min_height"] is None:
        v["discharge"]["drain_min_height"] = 2 * R
    if v["discharge"]["reinsert_depth"] is None:
        v["discharge"]["reinsert_depth"] = 5 * rc


def _check_relations(v: dict) -> None:
    """The rules that tie keys together: grain sizes, orifice and silo, the time steps' safe
    limit, one rule for the transient's end, the probe slab."""
    R, RS, rf, rc = v["orifice_radius"], v["silo_radius"], v["r_fine"], v["r_coarse"]
    if rf > rc:
        raise SpecError(f"'r_fine' = {rf} must not exceed 'r_coarse' = {rc}")
    if R >= RS:
        raise SpecError(f"'orifice_radius' = {R} m must be smaller than 'silo_radius' = {RS} m")
    if R <= rf:
        raise SpecError(f"'orifice_radius' = {R} m must be larger than 'r_fine' = {rf} m: no grain can pass "
                        "an orifice narrower than the fine grains")
    if RS < 2 * rc:
        raise SpecError(f"'silo_radius' = {RS} m is too small for grains of radius {rc} m (needs >= {2 * rc})")
    for key in ("dt_fraction", "fill.dt_fraction"):
        node, leaf = _node(v, key)
        if node[leaf] is not None and node[leaf] > MAX_DT_FRACTION:
            raise SpecError(f"'{key}' = {node[leaf]} is above the safe limit {MAX_DT_FRACTION} "
                            "(time step as a fraction of the shortest contact time)")
    if v["discharge"]["transient_rate_bin"] is not None and v["discharge"]["transient_time"] is not None:
        raise SpecError("give only one of 'discharge.transient_time' and 'discharge.transient_rate_bin' "
                        "(two rules for the end of the start-up transient)")
    slab = v["probes"]["slab"]
    if not (isinstance(slab, (list, tuple)) and len(slab) == 2
            and all(isinstance(s, (int, float)) and not isinstance(s, bool) for s in slab)
            and 0 <= slab[0] < slab[1] <= 1):
        raise SpecError(f"'probes.slab' = {slab!r} must be [z_lo, z_hi] with 0 <= z_lo < z_hi <= 1 "
                        "(fractions of the settled fill height)")
    v["probes"]["slab"] = [float(s) for s in slab]


def _fill_size(v: dict, mean_volume: float) -> tuple[int, float]:
    """(grain count, fill height [m]) from whichever of n_particles and fill_height the spec
    gives, at SIZING_PACKING_FRACTION; grain volume ``mean_volume`` [m^3]."""
    area = math.pi * v["silo_radius"] ** 2
    if v["n_particles"] is None and v["fill_height"] is None:
        raise SpecError("give either 'n_particles' or 'fill_height' (m): the spec sets neither")
    if v["n_particles"] is not None and v["fill_height"] is not None:
        raise SpecError("give only one of 'n_particles' and 'fill_height', not both")
    if v["n_particles"] is not None:
        n = _number(v, "n_particles", low=0, integer=True)
        return n, n * mean_volume / (SIZING_PACKING_FRACTION * area)
    height = _number(v, "fill_height", low=0)
    return max(1, int(round(SIZING_PACKING_FRACTION * area * height / mean_volume))), height


def _derive(v: dict) -> tuple[dict, list]:
    """(derived values, warnings) of checked spec values: grain counts and masses, the fill
    height, r_e and R / r_e, the contact laws, contact times and the time step."""
    R, RS, rf, rc, chi = v["orifice_radius"], v["silo_radius"], v["r_fine"], v["r_coarse"], v["chi_f"]
    m_f, m_c = (4.0 / 3.0 * math.pi * r**3 * v["density"] for r in (rf, rc))
    n_f_frac = number_fraction(chi, m_f, m_c)
    n, height = _fill_size(v, 4.0 / 3.0 * math.pi * (n_f_frac * rf**3 + (1 - n_f_frac) * rc**3))
    if height < 4 * rc:
        raise SpecError(f"the fill of {n} grains is only {height:.4g} m high in a silo of radius {RS} m: "
                        f"needs at least 4 coarse radii ({4 * rc:.4g} m); raise n_particles or fill_height")
    if not v["discharge"]["reinsertion"] and v["discharge"]["drain_min_height"] >= height:
        raise SpecError(f"'discharge.drain_min_height' = {v['discharge']['drain_min_height']:.4g} m is not below the "
                        f"fill height {height:.4g} m: without reinsertion the run would stop at once; lower it "
                        "or raise the fill")
    n_fine = int(round(n_f_frac * n))
    if 0 < chi < 1:
        n_fine = min(max(n_fine, 1), n - 1)
    n_coarse = n - n_fine
    contact, wall = contact_laws(v)
    m_light = (m_f if n_fine > 0 else m_c) * (1 - v["polydispersity"]) ** 3
    tc = contact_time(m_light / 2, contact.kn, contact.gamma_n)
    r_e = chi * rf + (1 - chi) * rc
    warnings = []
    if R < 2.5 * 2 * rc:
        warnings.append(f"orifice radius R = {R} m is below 2.5 coarse diameters ({5 * rc:.4g} m): clogging is likely")
    if RS < 2.5 * R:
        warnings.append(f"silo radius R_S = {RS} m is below 2.5 R ({2.5 * R:.4g} m): the silo wall may affect the flow")
    if height < 1.2 * 2 * RS:
        warnings.append(f"fill height {height:.4g} m is below 1.2 silo diameters ({2.4 * RS:.4g} m): "
                        "the Janssen effect does not yet screen the fill height")
    derived = {
        "n_particles": n, "n_fine": n_fine, "n_coarse": n_coarse,
        "fine_number_fraction": n_fine / n, "fine_mass_fraction_actual": n_fine * m_f / (n_fine * m_f + n_coarse * m_c),
        "mass_fine_kg": m_f, "mass_coarse_kg": m_c, "r_e_m": r_e, "R_over_r_e": R / r_e,
        "fill_height_estimate_m": height, "contact_time_lightest_pair_s": tc, "dt_s": v["dt_fraction"] * tc,
        "contact_time_coarse_wall_s": contact_time(m_c, wall.kn, wall.gamma_n),
        "contact_pair": asdict(contact), "contact_wall": asdict(wall),
        "total_mass_kg": n_fine * m_f + n_coarse * m_c,
    }
    return derived, warnings
