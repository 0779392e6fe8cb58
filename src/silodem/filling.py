"""The paper's experiment, first half: fill the closed silo and let the grains settle.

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
  the grains not yet poured cost nothing until their layer is inserted.  Soft grains (case B)
  ring long after landing, so each of their layers waits the full time.  The time step and the Verlet skin are the whole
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
  volume fraction in the probe slab is recorded with the fill (``Fill.bulk_volume_fraction``,
  ``bulk_volume_fraction``); a discharge measures it again in its own spec's slab, so that a
  fill serves runs of any ``probes`` block.
* Polydispersity (``polydispersity`` p > 0): each grain's radius is drawn uniformly in
  r_species x [1 - p, 1 + p] (its own random stream, so p = 0 leaves every other draw as it
  was); the crossing log records each grain's own radius and mass.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from .insertion import random_fill
from .spec import RunSpec, contact_laws
from .system import System, shortest_contact_time, sphere_masses
from .walls import Cylinder, OrificePlate
from .silo import COARSE, FINE, check_state, slab_bounds, slab_probe, surface_height


class Fill:
    """A settled fill (the System with the lid closed), the species of every grain, the
    packing's volume fraction in the bulk probe slab (``bulk_volume_fraction``) and the
    volume fraction the grains were inserted at (``insert_packing_fraction``)."""

    def __init__(self, spec: RunSpec, system: System, species: np.ndarray, settle_time: float, wall_s: float,
                 insert_packing_fraction: float):
        self.insert_packing_fraction = insert_packing_fraction
        self.fill_digest = spec.fill_digest()
        self.system = system
        self.species = species
        self.settle_time = settle_time
        self.wall_s = wall_s
        self.height = surface_height(system.positions[:, 2])
        self.bulk_volume_fraction = bulk_volume_fraction(system, self.height, spec)

    def _upgrade(self, version: int) -> None:
        """Called by silodem.state after loading a file of an older format ``version``: a
        version 1 fill may lack the insertion packing fraction (None: the spec's was used)."""
        vars(self).setdefault("insert_packing_fraction", None)


def bulk_volume_fraction(system: System, height: float, spec: RunSpec) -> float:
    """Volume fraction [-] of the settled grains of ``system`` in the probe slab of ``spec``
    (``probes.slab``, fractions of the fill height ``height`` [m])."""
    a = system.internal_arrays()
    return slab_probe(a["position"], a["velocity"], a["radius"], *slab_bounds(height, spec["probes"]["slab"]),
                      spec["silo_radius"])[0]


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
