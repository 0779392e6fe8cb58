"""The paper's experiment: fill a silo, open the orifice, discharge with reinsertion.

Protocol (stated rules, all in the spec):
* Fill: fine and coarse grains, pre-mixed in random order, are placed at random without overlap
  in the silo closed by a lid (a plate without a hole) at a loose volume fraction
  (``fill.insert_packing_fraction``; where random sequential addition jams before placing
  every grain, at a 5 % lower one, repeatedly, recorded with the fill), then settle under
  gravity until the mean kinetic energy per grain is below ``fill.ke_threshold`` x m g r
  (mean grain) and the free-fall time from the top of the insertion volume has passed.  While filling, speeds are capped at
  v_cap = ``fill.max_impact_overlap`` x r_f / sqrt(m_heavy / k_n), so that no impact of the
  preparation overlaps more than that fraction of the fine radius, even a heavy grain landing
  on a light one squeezed against the floor (two springs in series: overlap v sqrt(m/(2 k_n))).
  The cap is applied at least every quarter of the time gravity needs to add v_cap.  Soft,
  heavy grains such as case B would otherwise pass through each other when poured.
* Layers (``fill.layers`` = L > 1): the grains, in the same random order, are split into L
  equal layers, each inserted as above (the same loose volume fraction, its own jam retry)
  wholly above every grain already in and moving down at v_cap, once the layer before has
  landed: half its grains slower than v_cap / 10, or it had the time to fall its own height
  four times over at v_cap.  The grains land at the capped speed as in a one-shot pour, but
  the grains not yet poured cost nothing: case A at the paper's height (0.26 m), 16 layers,
  18 % less CPU time (README).  Soft grains (case B) ring long after landing, so each layer
  waits the full time: not a lever there.  The time step and the Verlet skin are the whole
  fill's.
* Time step of the fill (``fill.dt_fraction``, default None: ``dt_fraction``): the pour and
  the settling may step at their own fraction of the shortest contact time; the discharge
  steps at ``dt_fraction`` from its first step.
* Verlet skin: 0.2 r_min in the fill; the discharge keeps it unless
  ``discharge.skin_fraction`` sets its own (x r_min, ``System.set_skin``), a cost setting only.
* Fill protocols (``fill.protocol``): 'loose' as above; 'dense' settles the same insertion
  with friction switched off (mu = 0 for grains and walls: frictionless spheres slide into a
  dense random packing), then restores the friction and settles again (at least the time to
  fall one coarse diameter, sqrt(4 r_c / g)) before the orifice opens.  The settled packing's
  volume fraction in the probe slab is recorded with the fill (``Fill.bulk_volume_fraction``).
* Polydispersity (``polydispersity`` p > 0): each grain's radius is drawn uniformly in
  r_species x [1 - p, 1 + p] (its own random stream, so p = 0 leaves every other draw as it
  was); the crossing log records each grain's own radius and mass.
* Discharge: the lid is replaced by the plate with the orifice at t = 0 of the discharge.  Every
  downward or upward crossing of z = 0 inside the orifice is logged with a uid never reused.
  Grains below z = -reinsert_depth are put back at rest at random free spots between one and
  two coarse radii above the free surface (higher only if no spot is free), keeping their
  species.  With ``discharge.reinsertion: false`` the column drains instead: such grains are
  parked, immobile, on a lattice far enough below the plate that no falling grain reaches it
  (``System.park_particles``), and the run stops (status 'drained') once the free surface is
  below ``discharge.drain_min_height``.
* Start-up transient: the steady window opens when the crossed mass reaches
  ``discharge.transient_mass_fraction`` x the silo's contents, or, if
  ``discharge.transient_time`` is set, at that time after the opening (better for tall silos,
  whose contents take long to cross while the flow is steady after a few R/sqrt(g R)), or, if
  ``discharge.transient_rate_bin`` = tau is set, once the crossing rate has stopped rising:
  after k bins of width tau, the mean rate of the later half is compared with that of the
  quarter before, which must hold ``discharge.transient_rate_min_crossings`` crossings; when
  it exceeds it by at most two Poisson standard errors the window opens at the half,
  k tau / 2 (``steady_window_start``; every crossing after that time counts towards
  steady_crossings).  The run stops after
  ``discharge.steady_crossings`` downward crossings in the steady window, or at
  ``discharge.max_time`` of discharge.
* Clog: no crossing for ``discharge.clog_time`` records a clog (time, arch height); the run
  ends there unless ``discharge.unclog`` is set, in which case every grain within 2 R of the
  orifice centre gets a random velocity kick of ``discharge.unclog_speed`` (uniform direction)
  and the discharge goes on (at most ``discharge.max_clogs`` times).
* Free surface: the settled fill's height is the 98th percentile of its grain heights; during
  the discharge the surface is the fill-equivalent height h = V(z > 0) / (phi_fill pi R_S^2),
  with V the volume of the grains above the plate and phi_fill the settled fill's mean volume
  fraction.  (A percentile would follow the reinserted grains still falling onto the surface
  and run away upwards in small silos.)
* Blow-up: non-finite state or an overlap above ``checks.max_overlap_fraction`` x radius stops
  the run with an error naming the step and the grain; checkpoints are written only after the
  checks pass.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .insertion import first_free_candidate, random_fill
from .spec import SIZING_PACKING_FRACTION, RunSpec, contact_laws
from .system import System, shortest_contact_time, sphere_masses
from .walls import Cylinder, OrificePlate

FINE, COARSE = 0, 1


class BlowUpError(RuntimeError):
    """The simulation state became invalid (non-finite values or an excessive overlap)."""


def surface_height(z) -> float:
    """Height [m] of a settled packing's free surface: the 98th percentile of the heights
    above the plate."""
    above = z[z > 0]
    return float(np.percentile(above, 98)) if above.size else 0.0


def slab_probe(pos, vel, rad, z_lo, z_hi, silo_radius):
    """(volume fraction, volume-weighted mean downward velocity [m/s]) of the grains in the
    slab z_lo < z < z_hi of the silo; each sphere counts with its exact volume inside it."""
    z, r = pos[2], rad

    def below(zp):
        h = np.clip(zp - (z - r), 0.0, 2 * r)
        return np.pi * h * h * (3 * r - h) / 3.0

    v_in = below(z_hi) - below(z_lo)
    total = v_in.sum()
    phi = total / (np.pi * silo_radius**2 * (z_hi - z_lo))
    v_down = float(-(v_in * vel[2]).sum() / total) if total > 0 else math.nan
    return float(phi), v_down


def slab_bounds(height: float, slab) -> tuple[float, float]:
    """Heights [m] of the bulk probe slab: ``slab`` (fractions) of the settled fill height."""
    return slab[0] * height, slab[1] * height


class Fill:
    """A settled fill (the System with the lid closed), the species of every grain, the
    packing's volume fraction in the bulk probe slab (``bulk_volume_fraction``) and the
    volume fraction the grains were inserted at (``insert_packing_fraction``)."""

    #: None in fills saved before it was recorded (the spec's value was used)
    insert_packing_fraction = None

    def __init__(self, spec: RunSpec, system: System, species: np.ndarray, settle_time: float, wall_s: float,
                 insert_packing_fraction: float):
        self.insert_packing_fraction = insert_packing_fraction
        self.fill_digest = spec.fill_digest()
        self.system = system
        self.species = species
        self.settle_time = settle_time
        self.wall_s = wall_s
        self.height = surface_height(system.positions[:, 2])
        a = system.internal_arrays()
        self.bulk_volume_fraction = slab_probe(a["position"], a["velocity"], a["radius"],
                                               *slab_bounds(self.height, spec["probes"]["slab"]),
                                               spec["silo_radius"])[0]


def steady_window_start(mass, mass_sq, start: int = 4, min_crossings: int = 400):
    """First bin of the steady window by the crossing-rate rule, or None.

    mass, mass_sq: per bin of equal width, the crossed mass [kg] and the sum of the squared
    grain masses [kg^2] (complete bins only).  For each k >= max(start, 4) bins: the mean rate
    over the later half, bins [k // 2, k), is compared with the rate over the quarter before,
    bins [k // 4, k // 2); once the later one exceeds the earlier by at most two standard
    errors (Poisson counting: variance sum(m^2) / duration^2), the flow was steady since bin
    k // 4 and the window opens, conservatively, at bin k // 2.  The earlier interval must
    hold ``min_crossings`` grains (effective number (sum m)^2 / sum m^2; 400: its rate known
    to 5 %), so that the test resolves a rate still rising by about 12 %.  Both intervals grow
    with k, so the test sharpens as the start-up ends, whatever the rate."""
    for k in range(max(4, start), len(mass) + 1):
        q, h = k // 4, k // 2
        m_early, s_early = float(np.sum(mass[q:h])), float(np.sum(mass_sq[q:h]))
        if s_early <= 0 or m_early**2 / s_early < min_crossings:
            continue
        early, late = m_early / (h - q), float(np.sum(mass[h:k])) / (k - h)
        err = math.sqrt(s_early / (h - q) ** 2 + float(np.sum(mass_sq[h:k])) / (k - h) ** 2)
        if late - early <= 2.0 * err:
            return h
    return None


def fill_dt_fraction(values: dict) -> float:
    """Time step of the fill as a fraction of the shortest contact time: fill.dt_fraction, or
    the run's dt_fraction when that is None (the discharge always steps at dt_fraction)."""
    own = values["fill"]["dt_fraction"]
    return values["dt_fraction"] if own is None else own


def fill_speed_cap(values: dict, m_heavy: float) -> float:
    """Speed cap [m/s] while filling: fill.max_impact_overlap x r_small / sqrt(m_heavy / k_n),
    m_heavy [kg] the heaviest grain, r_small the smallest radius (r_f (1 - polydispersity)),
    k_n the softer of the pair and wall laws (module doc)."""
    pair, wall = contact_laws(values)
    r_small = values["r_fine"] * (1 - values["polydispersity"])
    return values["fill"]["max_impact_overlap"] * r_small / math.sqrt(m_heavy / min(pair.kn, wall.kn))


class Pour:
    """A fill in the making (module doc), advanced a chunk at a time by ``run_chunk`` until
    ``status`` is 'settled'; ``fill()`` then gives the Fill.  A Pour can be saved and resumed
    (silodem.state), so that a long fill keeps checkpoints (silodem.runner.fill).

    status: 'pouring' (layers still to insert), 'settling', 'settling with friction' (the
    dense protocol's second settling), 'settled'."""

    def __init__(self, spec: RunSpec):
        v, d = spec.values, spec.derived
        self.spec = spec
        self.rng = np.random.default_rng([v["seed"], 1])
        species = np.array([FINE] * d["n_fine"] + [COARSE] * d["n_coarse"], dtype=np.int8)
        self.rng.shuffle(species)
        self.species = species
        radii = np.where(species == FINE, v["r_fine"], v["r_coarse"])
        if v["polydispersity"] > 0:
            p = v["polydispersity"]
            radii = radii * np.random.default_rng([v["seed"], 3]).uniform(1 - p, 1 + p, radii.size)
        self.radii = radii
        self.r_max = v["r_coarse"] * (1 + v["polydispersity"])
        #: first grain index of each layer, and the end
        self.layer_bounds = np.array([k[0] for k in np.array_split(np.arange(radii.size),
                                                                     min(v["fill"]["layers"], radii.size))]
                                     + [radii.size], dtype=np.int64)
        first = slice(0, int(self.layer_bounds[1]))
        positions, self.phi_insert, z_top = _insertion_column(radii[first], v, 0.0, self.rng)
        start = time.perf_counter()
        pair, wall = contact_laws(v)
        if v["fill"]["protocol"] == "dense":
            pair, wall = replace(pair, mu=0.0), replace(wall, mu=0.0)
        # the time step and Verlet skin of the whole fill (a first layer may lack the lightest grains)
        masses = sphere_masses(radii, v["density"])
        dt = fill_dt_fraction(v) * shortest_contact_time(masses, pair, wall)
        self.system = System(positions, radii[first], v["density"], contact=pair, wall_contact=wall,
                             walls=[Cylinder(v["silo_radius"]), OrificePlate(orifice_radius=0.0)],
                             gravity=(0.0, 0.0, -v["gravity"]), dt=dt, skin=0.2 * float(radii.min()))
        self.v_cap = fill_speed_cap(v, float(masses.max()))
        self.steps = max(1, min(v["chunk_steps"], int(0.25 * self.v_cap / (v["gravity"] * self.system.dt))))
        self.ke_limit = v["fill"]["ke_threshold"] * float(masses.mean()) * v["gravity"] * float(radii.mean())
        self.ke = math.inf
        self.layer = 1                   # layers inserted
        self._layer_inserted(z_top)
        self.status = "pouring" if self.layer < self.n_layers else "settling"
        self.wall_s = time.perf_counter() - start

    @property
    def n_layers(self) -> int:
        return self.layer_bounds.size - 1

    def run_chunk(self) -> None:
        """Advance one chunk: step with the speed cap; insert the next layer once the last
        has landed; once all are in, settle (and, dense protocol, settle again with the
        spec's friction)."""
        start, sim, v = time.perf_counter(), self.system, self.spec.values
        _capped_chunk(sim, v, self.steps, self.v_cap)
        if self.status == "pouring":
            last = np.arange(self.layer_bounds[self.layer - 1], self.layer_bounds[self.layer])
            # landed: half its grains slower than v_cap / 10 (or it had the time to fall its
            # height four times over at v_cap: soft grains ring long after landing)
            if np.median(np.linalg.norm(sim.velocities[last], axis=1)) < 0.1 * self.v_cap \
                    or sim.time >= self.t_give_up:
                self._insert_next_layer()
            elif sim.time > v["fill"]["max_time"]:
                raise RuntimeError(f"the fill's layer {self.layer} of {self.n_layers} did not land within "
                                   f"fill.max_time = {v['fill']['max_time']} s")
        else:
            self.ke = sim.kinetic_energy() / sim.n_particles
            if sim.time > self.t_min and self.ke < self.ke_limit:
                if self.status == "settling" and v["fill"]["protocol"] == "dense":
                    sim.set_contact(*contact_laws(v))
                    self.t_min = sim.time + math.sqrt(4 * self.r_max / v["gravity"])
                    self.status = "settling with friction"
                else:
                    self.status = "settled"
            elif sim.time > v["fill"]["max_time"]:
                raise RuntimeError(f"the fill did not settle within fill.max_time = {v['fill']['max_time']} s "
                                   f"(KE per grain {self.ke:.3e} J, threshold {self.ke_limit:.3e} J)")
        self.wall_s += time.perf_counter() - start

    def _insert_next_layer(self) -> None:
        sim, v = self.system, self.spec.values
        layer = slice(int(self.layer_bounds[self.layer]), int(self.layer_bounds[self.layer + 1]))
        bottom = float(np.max(sim.positions[:, 2] + sim.radii))
        pos, phi, top = _insertion_column(self.radii[layer], v, bottom, self.rng)
        sim.add_particles(pos, self.radii[layer], v["density"], (0.0, 0.0, -self.v_cap))
        self.layer += 1
        self.phi_insert = min(self.phi_insert, phi)
        self._layer_inserted(top - bottom)
        if self.layer == self.n_layers:
            self.status = "settling"

    def _layer_inserted(self, height: float) -> None:
        """The clocks of a layer just inserted, ``height`` [m] high: settled no earlier than
        its free fall (t_min), landed at the latest after four falls at v_cap (t_give_up)."""
        t = self.system.time
        self.height = height
        self.t_min = t + math.sqrt(2 * height / self.spec["gravity"])
        self.t_give_up = t + 4 * height / self.v_cap

    def progress_text(self) -> str:
        t = self.system.time
        if self.status == "pouring":
            return f"fill: layer {self.layer} of {self.n_layers} landing, t={t:.3f} s"
        friction = " (frictionless)" if self.status == "settling" and self.spec["fill"]["protocol"] == "dense" \
            and self.spec["contact"]["mu"] > 0 else ""
        return f"fill{friction} t={t:.3f} s KE/grain={self.ke:.2e} J (target {self.ke_limit:.1e})"

    def fill(self) -> Fill:
        return Fill(self.spec, self.system, self.species, self.system.time, self.wall_s, self.phi_insert)


def make_fill(spec: RunSpec, progress=None) -> Fill:
    """Insert the grains at random in the closed silo and let them settle (module doc)."""
    pour = Pour(spec)
    while pour.status != "settled":
        pour.run_chunk()
        if progress:
            progress.update(pour.progress_text())
    return pour.fill()


def _insertion_column(radii, v: dict, z_bottom: float, rng):
    """Random non-overlapping centres (N, 3) [m] of grains ``radii`` in the silo above
    z_bottom [m], at fill.insert_packing_fraction (5 % lower, repeatedly, where random
    sequential addition jams); returns (centres, volume fraction used, top of the column [m])."""
    rs, rc = v["silo_radius"], v["r_coarse"] * (1 + v["polydispersity"])
    volume = float(np.sum(4.0 / 3.0 * np.pi * radii**3))
    phi = v["fill"]["insert_packing_fraction"]
    while True:
        z_top = z_bottom + volume / (phi * np.pi * (rs - rc) ** 2) + 2 * rc
        try:
            return random_fill(radii, rs, z_top, rng, z_bottom=z_bottom), phi, z_top
        except RuntimeError:
            # random sequential addition jams near 0.3 for some mixtures (case A, chi_f = 0.75,
            # 99,000 grains: 98.4 % placed): a 5 % looser insertion, down to half the spec's
            if phi * 0.95 < 0.5 * v["fill"]["insert_packing_fraction"]:
                raise
            phi *= 0.95


def _capped_chunk(sim: System, v: dict, steps: int, v_cap: float) -> None:
    """Advance ``steps`` steps, cap the speeds at v_cap [m/s], check the state."""
    sim.step(steps)
    sim.limit_speed(v_cap)
    check_state(sim, v["checks"]["max_overlap_fraction"])


def check_state(sim: System, max_overlap_fraction: float) -> None:
    """Raise BlowUpError if a position or velocity is not finite or an overlap is too large."""
    a = sim.internal_arrays()
    for name in ("position", "velocity"):
        bad = np.flatnonzero(~np.all(np.isfinite(a[name]), axis=0))
        if bad.size:
            raise BlowUpError(f"non-finite {name} of grain {a['particle'][bad[0]]} at step {sim.steps} "
                              f"(t = {sim.time:.6f} s)")
    r = a["radius"]
    pdel = a["pair_overlap"]
    if pdel.size and pdel.max() > 0:
        p = int(np.argmax(pdel))
        i, j = a["pair_i"][p], a["pair_j"][p]
        if pdel[p] > max_overlap_fraction * min(r[i], r[j]):
            raise BlowUpError(f"overlap {pdel[p]:.3e} m between grains {a['particle'][i]} and {a['particle'][j]} "
                              f"exceeds {max_overlap_fraction} x radius at step {sim.steps} (t = {sim.time:.6f} s)")
    wdel = a["wall_overlap"]
    if wdel.size:
        frac = wdel / r[a["wall_particle"]]
        q = int(np.argmax(frac))
        if frac[q] > max_overlap_fraction:
            grain = a["particle"][a["wall_particle"][q]]
            raise BlowUpError(f"wall overlap {wdel[q]:.3e} m of grain {grain} exceeds "
                              f"{max_overlap_fraction} x radius at step {sim.steps} (t = {sim.time:.6f} s)")


class Discharge:
    """One discharge run: state, logs and the protocol step (picklable for checkpoints)."""

    #: crossings of z = 0 at r >= R, through the plate (a class default, so that checkpoints
    #: written before this counter existed resume)
    crossings_outside_orifice = 0
    #: NaN in checkpoints written before the fill's insertion packing fraction was recorded
    fill_insert_packing_fraction = math.nan

    def __init__(self, spec: RunSpec, fill: Fill):
        if fill.fill_digest != spec.fill_digest():
            raise ValueError("the settled fill was made from a different spec (material, sizes, chi_f, "
                             "particle count, contact law, time step or seed differ)")
        v = spec.values
        self.spec_digest = spec.digest()
        self.v = v
        self.sim = fill.system
        self.species = fill.species
        self.fill_height = fill.height
        self.fill_settle_time = fill.settle_time
        self.fill_bulk_volume_fraction = fill.bulk_volume_fraction
        self.fill_insert_packing_fraction = (fill.insert_packing_fraction if fill.insert_packing_fraction is not None
                                             else v["fill"]["insert_packing_fraction"])
        self.radii = self.sim.radii
        a = self.sim.internal_arrays()
        self.fill_volume_fraction = float(np.sum(4.0 / 3.0 * np.pi * a["radius"] ** 3)
                                          / (np.pi * v["silo_radius"] ** 2 * fill.height))
        self.rng = np.random.default_rng([v["seed"], 2])
        if v["fill"]["dt_fraction"] is not None:    # the fill stepped at its own dt
            masses = sphere_masses(self.radii, v["density"])
            self.sim.dt = v["dt_fraction"] * shortest_contact_time(masses, *contact_laws(v))
        if v["discharge"]["skin_fraction"] is not None:
            self.sim.set_skin(v["discharge"]["skin_fraction"] * float(self.radii.min()))
        self.sim.replace_wall(1, OrificePlate(orifice_radius=v["orifice_radius"]))
        self.sim.crossing_plane_z = 0.0
        self.t0 = self.sim.time
        self.total_mass = float(self.sim.masses.sum())
        self.slab = slab_bounds(self.fill_height, v["probes"]["slab"])
        self.crossings = []               # dicts of arrays, one per chunk
        self.next_uid = 0
        self.crossed_mass = 0.0
        self.steady_start = None          # discharge time [s] when the steady window opened
        self.rate_bins = np.zeros((0, 2))  # per bin of transient_rate_bin: downward mass [kg], sum m^2
        self.rate_bins_checked = 4        # first bin count k not yet tested (steady_window_start)
        self.wall_at_steady_start = 0.0   # wall time [s] spent before it (for the ETA)
        self.steady_crossings = 0
        self.last_crossing = 0.0
        self.reinserted = 0
        self.reinserted_mass = 0.0
        self.drained = 0                  # grains parked below the plate (no reinsertion)
        self.drained_mass = 0.0
        self.parked = np.zeros(self.sim.n_particles, dtype=bool)
        self.probes = []
        self.next_probe = 0.0
        self.clogs = []                   # (time, arch height [m], grains near the orifice)
        self.status = "running"
        self.next_snapshot = 0.0          # [s] used by the runner's optional snapshots
        self.wall_s = 0.0
        self.steps_run = 0

    def surface(self) -> float:
        """Fill-equivalent height [m] of the free surface during the discharge (module doc)."""
        a = self.sim.internal_arrays()
        above = a["position"][2] > 0
        volume = float(np.sum(4.0 / 3.0 * np.pi * a["radius"][above] ** 3))
        return volume / (self.fill_volume_fraction * np.pi * self.v["silo_radius"] ** 2)

    @property
    def t(self) -> float:
        """Time since the orifice opened [s]."""
        return self.sim.time - self.t0

    def run_chunk(self) -> None:
        """Advance chunk_steps steps and apply the protocol (crossings, reinsertion, probes,
        clog detection, checks, stop rules)."""
        v, d = self.v, self.v["discharge"]
        start = time.perf_counter()
        # end the chunk at the next probe time, so that heavy grains with long time steps
        # (case B) are still probed every probes.interval
        steps = min(v["chunk_steps"], max(1, math.ceil((self.next_probe - self.t) / self.sim.dt - 1e-9)))
        self.sim.step(steps)
        self.steps_run += steps
        # before the reinsertion: moving grains rebuilds the neighbour list, whose overlaps
        # stay zero until the next step
        check_state(self.sim, v["checks"]["max_overlap_fraction"])
        self._log_crossings()
        self._reinsert()
        if self.t >= self.next_probe:
            self._probe()
            self.next_probe += v["probes"]["interval"]
        if self.t - self.last_crossing > d["clog_time"]:
            self._clog()
        if self.steady_start is not None and self.steady_crossings >= d["steady_crossings"]:
            self.status = "completed"
        elif not d["reinsertion"] and self.surface() < d["drain_min_height"] and self.status == "running":
            self.status = "drained"
        elif self.t >= d["max_time"] and self.status == "running":
            self.status = "time_limit"
        self.wall_s += time.perf_counter() - start

    def _log_crossings(self) -> None:
        ev = self.sim.pop_crossings()
        inside = np.hypot(ev["x"], ev["y"]) < self.v["orifice_radius"]
        self.crossings_outside_orifice += int(inside.size - inside.sum())
        ev = {k: a[inside] for k, a in ev.items()}
        n = ev["t"].size
        if n == 0:
            return
        ev["t"] = ev["t"] - self.t0
        ev["uid"] = np.arange(self.next_uid, self.next_uid + n, dtype=np.int64)
        self.next_uid += n
        sp = self.species[ev["particle"]]
        ev["species"] = sp
        ev["radius"] = self.radii[ev["particle"]]
        ev["mass"] = self.sim.masses[ev["particle"]]
        self.crossings.append(ev)
        down = ev["direction"] < 0
        signed = np.where(down, ev["mass"], -ev["mass"])
        if self.steady_start is None:
            d = self.v["discharge"]
            if d["transient_rate_bin"] is not None:
                start = self._rate_transient_end(ev, down)
                if start is not None:
                    # the window opens in the past: count every logged crossing since then
                    self._open_steady_window(start, sum(int(np.sum((c["direction"] < 0) & (c["t"] >= start)))
                                                        for c in self.crossings))
            else:
                if d["transient_time"] is not None:
                    hit = np.flatnonzero(ev["t"] >= d["transient_time"])
                else:
                    cum = self.crossed_mass + np.cumsum(signed)
                    hit = np.flatnonzero(cum >= d["transient_mass_fraction"] * self.total_mass)
                if hit.size:
                    self._open_steady_window(float(ev["t"][hit[0]]), int(np.sum(down[hit[0] + 1:])))
        else:
            self.steady_crossings += int(down.sum())
        self.crossed_mass += float(signed.sum())
        self.last_crossing = float(ev["t"][-1])

    def _open_steady_window(self, start: float, crossings: int) -> None:
        self.steady_start = start
        self.wall_at_steady_start = self.wall_s
        self.steady_crossings = crossings

    def _rate_transient_end(self, ev: dict, down: np.ndarray):
        """Start [s] of the steady window by the crossing-rate rule (discharge.transient_rate_bin
        = tau, ``steady_window_start``) from the downward crossings logged so far, binned in
        [k tau, (k+1) tau); None while the rate still rises."""
        tau = self.v["discharge"]["transient_rate_bin"]
        touched = int(math.floor(self.t / tau)) + 1
        if self.rate_bins.shape[0] < touched:
            self.rate_bins = np.vstack([self.rate_bins, np.zeros((touched - self.rate_bins.shape[0], 2))])
        k = np.floor(ev["t"][down] / tau).astype(np.int64)
        m = ev["mass"][down]
        np.add.at(self.rate_bins[:, 0], k, m)
        np.add.at(self.rate_bins[:, 1], k, m * m)
        complete = touched - 1                       # bins 0 .. complete-1 are over
        j = steady_window_start(self.rate_bins[:complete, 0], self.rate_bins[:complete, 1], self.rate_bins_checked,
                                self.v["discharge"]["transient_rate_min_crossings"])
        self.rate_bins_checked = max(self.rate_bins_checked, complete + 1)
        return None if j is None else j * tau

    def _reinsert(self) -> None:
        a = self.sim.internal_arrays()
        z = a["position"][2]
        slots = np.flatnonzero((z < -self.v["discharge"]["reinsert_depth"]) & ~self.parked[a["particle"]])
        if slots.size == 0:
            return
        ids = a["particle"][slots].copy()
        radii = a["radius"][slots].copy()
        masses = a["mass"][slots].copy()
        if not self.v["discharge"]["reinsertion"]:
            self._park(ids, masses)
            return
        pos = a["position"].copy()
        pos[:, slots] = 1e30                         # the grains being moved do not block
        rad = a["radius"]
        rs, rc = self.v["silo_radius"], self.v["r_coarse"]
        base = self.surface()
        new = np.empty((ids.size, 3))
        for k, r in enumerate(radii):
            band = 0.0
            while True:
                cand = self._candidates(64, rs - r, base + rc + band, base + 2 * rc + band)
                hit = first_free_candidate(pos, rad, cand, r)
                if hit >= 0:
                    break
                band += 2 * rc
            new[k] = cand[hit]
            pos[:, slots[k]] = new[k]
        self.sim.move_particles(ids, new)
        self.reinserted += ids.size
        self.reinserted_mass += float(masses.sum())

    def _park(self, ids, masses) -> None:
        """Park drained grains, immobile, on the next free spots of a lattice below the plate:
        spacing 2.2 r_max + skin (no pair within the Verlet skin), inside the silo's radius,
        its top 2 reinsert depths plus 4 r_max below the plate plus the fall of a grain in two
        chunks at the speed gained from 4 R above the orifice (none reaches it before parking)."""
        v, sim = self.v, self.sim
        r_max = float(self.radii.max())
        a = 2.2 * r_max + sim.skin
        fall = 2 * v["chunk_steps"] * sim.dt * math.sqrt(2 * v["gravity"] * (4 * v["orifice_radius"]
                                                                          + 2 * v["discharge"]["reinsert_depth"]))
        z_top = -(2 * v["discharge"]["reinsert_depth"] + 4 * r_max + fall)
        g = np.arange(-v["silo_radius"], v["silo_radius"] + a, a)
        gx, gy = np.meshgrid(g, g)
        inside = np.hypot(gx, gy) <= v["silo_radius"] - r_max
        layer = np.column_stack([gx[inside], gy[inside]])
        k = self.drained + np.arange(ids.size)
        spots = np.column_stack([layer[k % len(layer)], z_top - a * (k // len(layer))])
        self.sim.park_particles(ids, spots)
        self.parked[ids] = True
        self.drained += ids.size
        self.drained_mass += float(masses.sum())

    def _candidates(self, n, rmax, z_lo, z_hi):
        rho = rmax * np.sqrt(self.rng.random(n))
        phi = 2 * np.pi * self.rng.random(n)
        return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), self.rng.uniform(z_lo, z_hi, n)])

    def _probe(self) -> None:
        a = self.sim.internal_arrays()
        phi, v_down = slab_probe(a["position"], a["velocity"], a["radius"], *self.slab, self.v["silo_radius"])
        overl = np.concatenate([a["pair_overlap"][a["pair_overlap"] > 0], a["wall_overlap"][a["wall_overlap"] > 0]])
        self.probes.append(dict(
            t=self.t, slab_volume_fraction=phi, slab_velocity=v_down,
            surface_height=self.surface(),
            overlap_mean=float(overl.mean()) if overl.size else 0.0,
            overlap_max=float(overl.max()) if overl.size else 0.0,
            kinetic_energy=self.sim.kinetic_energy(), n_contacts=int(overl.size)))

    def _clog(self) -> None:
        a = self.sim.internal_arrays()
        x, y, z = a["position"]
        R = self.v["orifice_radius"]
        rho = np.hypot(x, y)
        near = (rho < R + self.v["r_coarse"]) & (z > 0) & (z < 3 * 2 * self.v["r_coarse"])
        over = near & (rho < R)
        arch = float(z[over].max()) if np.any(over) else math.nan
        self.clogs.append((self.t, arch, int(near.sum())))
        d = self.v["discharge"]
        if not d["unclog"] or len(self.clogs) > d["max_clogs"]:
            self.status = "clogged"
            return
        kick = np.hypot(rho, z) < 2 * R
        ids = a["particle"][kick]
        u = self.rng.normal(size=(ids.size, 3))
        u *= d["unclog_speed"] / np.linalg.norm(u, axis=1)[:, None]
        self.sim.add_velocities(ids, u)
        self.last_crossing = self.t

    def crossing_log(self) -> dict:
        """All crossings so far as one dict of arrays (t is time since the orifice opened)."""
        keys = ("t", "uid", "particle", "species", "radius", "mass", "x", "y", "vx", "vy", "vz", "direction")
        if not self.crossings:
            empty = {k: np.zeros(0) for k in keys}
            for k in ("uid", "particle"):
                empty[k] = np.zeros(0, dtype=np.int64)
            empty["species"] = np.zeros(0, dtype=np.int8)
            empty["direction"] = np.zeros(0, dtype=np.int8)
            return empty
        return {k: np.concatenate([c[k] for c in self.crossings]) for k in keys}

    @property
    def in_flight(self) -> tuple[int, float]:
        """Number and mass [kg] of the grains below the plate not yet reinserted or parked."""
        a = self.sim.internal_arrays()
        below = (a["position"][2] < 0) & ~self.parked[a["particle"]]
        return int(below.sum()), float(a["mass"][below].sum())
