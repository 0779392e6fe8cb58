"""The run's netCDF file: the crossing log, bulk probes and metadata (CF-style attributes)."""
from __future__ import annotations

import json

import numpy as np
import xarray as xr

from .provenance import provenance

CROSSING_VARS = {
    "t": ("s", "time of the crossing of z = 0 since the orifice opened"),
    "uid": ("1", "crossing identifier, never reused"),
    "particle": ("1", "grain index"),
    "species": ("1", "grain species (0 fine, 1 coarse)"),
    "radius": ("m", "grain radius"),
    "mass": ("kg", "grain mass"),
    "x": ("m", "x of the centre at the crossing"),
    "y": ("m", "y of the centre at the crossing"),
    "vx": ("m s-1", "x velocity at the crossing"),
    "vy": ("m s-1", "y velocity at the crossing"),
    "vz": ("m s-1", "vertical velocity at the crossing (negative downward)"),
    "direction": ("1", "crossing direction (-1 downward, +1 upward)"),
}
PROBE_VARS = {
    "slab_volume_fraction": ("1", "volume fraction in the bulk slab"),
    "slab_velocity": ("m s-1", "volume-weighted mean downward velocity in the bulk slab"),
    "surface_height": ("m", "fill-equivalent free-surface height V(z > 0) / (phi_fill pi R_S^2)"),
    "overlap_mean": ("m", "mean overlap of the contacts"),
    "overlap_max": ("m", "largest overlap of any contact"),
    "kinetic_energy": ("J", "total kinetic energy"),
    "n_contacts": ("1", "number of contacts (particle-particle and particle-wall)"),
}

RUN_TITLE = "silodem silo discharge run"

#: The run's own description as plain attributes ({attribute: spec key}, then {attribute:
#: derived key}; units in the names), so that an analysis never parses the spec text.
RUN_ATTRS = {"case": "case", "chi_f": "chi_f", "orifice_radius_m": "orifice_radius", "seed": "seed",
             "r_fine_m": "r_fine", "r_coarse_m": "r_coarse", "density_kg_m3": "density",
             "silo_radius_m": "silo_radius", "gravity_m_s2": "gravity"}
DERIVED_ATTRS = {"r_e_m": "r_e_m", "n_fine": "n_fine", "n_coarse": "n_coarse",
                 "fine_number_fraction": "fine_number_fraction"}

#: Attributes that depend on the machine and the moment, not on the physics.
TIMING_ATTRS = ("wall_clock_s", "wall_clock_transient_s", "particle_steps_per_s", "fill_wall_clock_s", "created",
                "git_revision")


def build_dataset(run, spec, fill_wall_s: float) -> xr.Dataset:
    """xarray Dataset of a finished (or stopped) Discharge run."""
    log = run.crossing_log()
    data = {}
    for name, (units, long_name) in CROSSING_VARS.items():
        data["crossing_time" if name == "t" else name] = (
            "crossing", log[name], {"units": units, "long_name": long_name})
    data["species"][2].update(flag_values=np.array([0, 1], dtype=np.int8), flag_meanings="fine coarse")
    probes = {k: np.array([p[k] for p in run.probes]) for k in ["t", *PROBE_VARS]}
    for name, (units, long_name) in PROBE_VARS.items():
        data[name] = ("probe", probes[name], {"units": units, "long_name": long_name})
    data["probe_time"] = ("probe", probes["t"], {"units": "s", "long_name": "time of the probe since the orifice opened"})
    clogs = np.array(run.clogs, dtype=float).reshape(-1, 3)
    data["clog_time"] = ("clog", clogs[:, 0], {"units": "s", "long_name": "time of a clog (no crossing for clog_time)"})
    data["clog_arch_height"] = ("clog", clogs[:, 1], {"units": "m", "long_name": "height of the highest grain over the orifice at the clog"})
    ds = xr.Dataset(data)
    v, d = spec.values, spec.derived
    steady_end = float(log["t"][-1]) if log["t"].size else 0.0
    ds.attrs.update({
        "title": RUN_TITLE,
        "Conventions": "CF-1.10",
        "spec_yaml": spec.to_yaml(),
        "derived": json.dumps(d, sort_keys=True),
        "warnings": json.dumps(list(spec.warnings)),
        **{name: v[key] for name, key in RUN_ATTRS.items()},
        **{name: d[key] for name, key in DERIVED_ATTRS.items()},
        "status": run.status,
        "clogged": int(run.status == "clogged"),
        "n_clogs": len(run.clogs),
        "steady_start_s": run.steady_start if run.steady_start is not None else np.nan,
        "steady_start_rule": _start_rule(v["discharge"]),
        "steady_end_s": steady_end,
        "steady_crossings": run.steady_crossings,
        "discharge_time_s": run.t,
        "fill_settle_time_s": run.fill_settle_time,
        "fill_height_m": run.fill_height,
        "fill_volume_fraction": run.fill_volume_fraction,
        "slab_z_lo_m": run.slab[0], "slab_z_hi_m": run.slab[1],
        "total_mass_kg": run.total_mass,
        "crossed_mass_kg": run.crossed_mass,
        "fill_protocol": v["fill"]["protocol"],
        "fill_bulk_volume_fraction": run.fill_bulk_volume_fraction,
        "fill_insert_packing_fraction": run.fill_insert_packing_fraction,
        "crossings_outside_orifice": run.crossings_outside_orifice,
        "reinserted": run.reinserted, "reinserted_mass_kg": run.reinserted_mass,
        "drained": run.drained, "drained_mass_kg": run.drained_mass,
        "surface_height_end_m": run.surface(),
        "in_flight": run.in_flight[0], "in_flight_mass_kg": run.in_flight[1],
        "n_particles": run.sim.n_particles,
        "steps": run.steps_run,
        "dt_s": run.sim.dt,
        "wall_clock_s": run.wall_s,
        "wall_clock_transient_s": run.wall_at_steady_start if run.steady_start is not None else run.wall_s,
        "fill_wall_clock_s": fill_wall_s,
        "particle_steps_per_s": run.sim.n_particles * run.steps_run / run.wall_s if run.wall_s > 0 else np.nan,
    })
    for key, value in provenance(v).items():
        if key != "config":
            ds.attrs[key] = value
    return ds


def _start_rule(d: dict) -> str:
    """The rule that ended the start-up transient (silodem.discharge doc), in words."""
    if d["transient_rate_bin"] is not None:
        return f"crossing rate stopped rising (bins of {d['transient_rate_bin']:g} s)"
    if d["transient_time"] is not None:
        return f"fixed time {d['transient_time']:g} s"
    return f"crossed mass {d['transient_mass_fraction']:g} x contents"

