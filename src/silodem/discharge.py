"""The paper's experiment, second half: open the orifice and discharge with reinsertion.

Protocol (stated rules, all in the spec):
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
"""
from __future__ import annotations

import math
import time

import numpy as np

from .filling import Fill, bulk_volume_fraction
from .insertion import first_free_candidate
from .silo import check_state, slab_bounds, slab_probe
from .spec import RunSpec, contact_laws
from .system import shortest_contact_time, sphere_masses
from .walls import OrificePlate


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


class Discharge:
    """One discharge run: state, logs and the protocol step (picklable for checkpoints)."""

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
        self.fill_bulk_volume_fraction = bulk_volume_fraction(fill.system, fill.height, spec)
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
        self.crossings_outside_orifice = 0   # crossings of z = 0 at r >= R: through the plate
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

    def _upgrade(self, version: int) -> None:
        """Called by silodem.state after loading a checkpoint of an older format ``version``:
        a version 1 checkpoint may lack the count of crossings through the plate (none were
        counted: 0) and the fill's insertion packing fraction (not recorded: NaN)."""
        vars(self).setdefault("crossings_outside_orifice", 0)
        vars(self).setdefault("fill_insert_packing_fraction", math.nan)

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
        rs, rc = self.v["silo_radius"], self.v["r_coarse"]
        base = self.surface()
        # Spots are drawn from base + rc up; a grain more than 2 r_max below that cannot touch
        # one, so only the grains above that level (with a margin; not the ones being moved)
        # are searched, then each grain once placed: the same spots as a search over every
        # grain, found sooner.
        moving = np.zeros(z.size, dtype=bool)
        moving[slots] = True
        near = np.flatnonzero((z > base + rc - 2.1 * float(a["radius"].max())) & ~moving)
        pos = np.full((3, near.size + ids.size), 1e30)     # grains not yet placed block nothing
        pos[:, :near.size] = a["position"][:, near]
        rad = np.concatenate([a["radius"][near], radii])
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
            pos[:, near.size + k] = new[k]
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
