"""The public Python API of the engine: build a system from arrays, add walls, step, read back.

Example::

    import numpy as np, silodem
    sim = silodem.System(positions=[[0, 0, 0.002]], radii=[1e-3], densities=[2400.0],
                         walls=[silodem.OrificePlate(orifice_radius=0.0)])
    sim.step(1000)
    sim.positions, sim.kinetic_energy()

All quantities are SI.  Particle indices are the rows of the arrays given at construction;
internally the engine reorders particles by cell, which callers never see.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .forces import INV_INERTIA, INV_MASS, MASS, N_SCALARS, RADIUS, all_pair_forces, particle_forces
from .integrator import N_EVENT_FIELDS, advance
from .neighbours import rebuild, slot_particles
from .params import MAX_DT_FRACTION, PAPER_CONTACT, ContactParams, contact_time
from .walls import WALL_TYPES, Cylinder, OrificePlate, encode_walls

EVENT_FIELDS = ("t", "x", "y", "vx", "vy", "vz", "direction")


def set_threads(n: int) -> None:
    """Number of threads numba's parallel kernels use (1 .. numba.config.NUMBA_NUM_THREADS)."""
    top = numba.config.NUMBA_NUM_THREADS
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= top:
        raise ValueError(f"threads={n!r}: must be an integer from 1 to {top} (NUMBA_NUM_THREADS)")
    numba.set_num_threads(int(n))


def _vectors(name, value, n):
    a = np.array(value, dtype=np.float64)
    if a.ndim == 1 and n == 1 and a.shape == (3,):
        a = a[None, :]
    if a.shape != (n, 3):
        raise ValueError(f"{name} must have shape ({n}, 3), got {a.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
    if bad.size:
        raise ValueError(f"{name} of particle {bad[0]} is not finite: {a[bad[0]].tolist()}")
    return a


def _checked_skin(skin) -> float:
    """The Verlet skin [m] as a float, refused unless a finite length > 0."""
    skin = float(skin)
    if not (math.isfinite(skin) and skin > 0):
        raise ValueError(f"skin={skin} must be a finite length > 0 m")
    return skin


def _cell_size(r_max: float, skin: float) -> float:
    """Neighbour-search cell width [m]: the widest pair, 2 r_max, plus the skin."""
    return 2.0 * r_max + skin


def _positive(name, value, n):
    a = np.array(value, dtype=np.float64).reshape(-1)
    if a.size == 1 and n > 1:          # one value for every particle
        a = np.full(n, a[0])
    if a.shape != (n,):
        raise ValueError(f"{name} must have {n} entries (one per particle), got {a.size}")
    bad = np.flatnonzero(~(np.isfinite(a) & (a > 0)))
    if bad.size:
        raise ValueError(f"{name} of particle {bad[0]} is {a[bad[0]]}: must be finite and > 0")
    return a


def sphere_masses(radii, densities):
    """Masses [kg] of spheres of ``radii`` [m] and ``densities`` [kg/m^3] (arrays or scalars)."""
    return 4.0 / 3.0 * math.pi * radii**3 * densities


def _scalars(rad, mass) -> np.ndarray:
    """The per-particle scalar rows (N_SCALARS, N): radius, mass, inverse mass and inertia."""
    scal = np.empty((N_SCALARS, rad.size))
    scal[RADIUS], scal[MASS] = rad, mass
    scal[INV_MASS], scal[INV_INERTIA] = 1.0 / mass, 1.0 / (0.4 * mass * rad**2)
    return scal


def shortest_contact_time(mass, contact: ContactParams, wall_contact: ContactParams) -> float:
    """Shortest contact time [s] among particles of masses ``mass`` (N,) [kg]: the lightest
    pair (reduced mass) under ``contact``, the lightest particle against a wall."""
    times = [contact_time(float(mass.min()), wall_contact.kn, wall_contact.gamma_n)]
    if mass.size > 1:
        light = np.sort(mass)[:2]
        times.append(contact_time(float(light[0] * light[1] / (light[0] + light[1])), contact.kn, contact.gamma_n))
    return min(times)


def _check_laws(contact, wall_contact):
    for name, law in (("contact", contact), ("wall_contact", wall_contact)):
        if not isinstance(law, ContactParams):
            raise TypeError(f"{name} must be a silodem.ContactParams, got {type(law).__name__}")



def _particle_arrays(positions, radii, densities, velocities, angular_velocities):
    """Checked (N, 3) positions [m], velocities [m/s], angular velocities [rad/s] and (N,)
    radii [m], densities [kg/m^3]; velocities default to rest."""
    pos = np.array(positions, dtype=np.float64)
    if pos.shape == (3,):
        pos = pos[None, :]
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ValueError(f"positions must have shape (N, 3), got {pos.shape}")
    n = pos.shape[0]
    if n == 0:
        raise ValueError("a System needs at least one particle (positions has shape (0, 3))")
    pos = _vectors("positions", pos, n)
    rad = _positive("radii", radii, n)
    rho = _positive("densities", densities, n)
    vel = _vectors("velocities", np.zeros((n, 3)) if velocities is None else velocities, n)
    omg = _vectors("angular_velocities", np.zeros((n, 3)) if angular_velocities is None else angular_velocities, n)
    return pos, vel, omg, rad, rho

class System:
    """Spheres, walls, the contact law and the time step: one DEM simulation.

    positions (N, 3) [m]; radii (N,) [m]; densities (N,) or scalar [kg/m^3]; velocities and
    angular_velocities (N, 3) [m/s, rad/s], default 0; contact: ContactParams of particle
    pairs; wall_contact: ContactParams of particle-wall contacts (None: the same as contact);
    walls: Plane, Cylinder, OrificePlate; gravity [m/s^2]; dt [s] or, if None, dt_fraction times the shortest
    contact time (lightest pair, reduced mass; the particle's mass against walls); skin [m] of
    the Verlet list (default 0.2 x smallest radius); crossing_plane_z [m]: heights whose
    crossings are logged (None: none); refeed_below, refeed_shift [m]: a particle that falls
    below refeed_below is moved up by refeed_shift keeping its velocity (periodic re-feeding
    as in the LIGGGHTS reference; None: off).
    """

    def __init__(self, positions, radii, densities, velocities=None, angular_velocities=None,
                 contact: ContactParams = PAPER_CONTACT, walls=(), gravity=(0.0, 0.0, -9.81),
                 wall_contact: ContactParams | None = None,
                 dt=None, dt_fraction=0.02, skin=None, crossing_plane_z=None,
                 refeed_below=None, refeed_shift=0.0):
        pos, vel, omg, rad, rho = _particle_arrays(positions, radii, densities, velocities, angular_velocities)
        wall_contact = contact if wall_contact is None else wall_contact
        _check_laws(contact, wall_contact)
        g = np.array(gravity, dtype=np.float64)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be a finite 3-vector in m/s^2, got {gravity!r}")
        self.contact = contact
        self.wall_contact = wall_contact
        self.gravity = g
        mass = sphere_masses(rad, rho)
        self.min_contact_time = self._min_contact_time(mass)
        self.dt = self._check_dt(dt, dt_fraction)
        if skin is None:
            skin = 0.2 * float(rad.min())
        self.skin = _checked_skin(skin)
        self._cell_size = _cell_size(float(rad.max()), self.skin)
        self.crossing_plane_z = self._optional_height("crossing_plane_z", crossing_plane_z, math.nan)
        self.refeed_below = self._optional_height("refeed_below", refeed_below, -math.inf)
        self.refeed_shift = float(refeed_shift)
        if not math.isfinite(self.refeed_shift):
            raise ValueError(f"refeed_shift={refeed_shift!r} must be finite")
        self._allocate(pos, vel, omg, rad, mass)
        self._rebuild(fresh=True)
        self._evaluate_forces()
        bad = np.flatnonzero(self._pdel > np.minimum(self._scal[RADIUS][self._pi], self._scal[RADIUS][self._pj]))
        if bad.size:
            p = bad[0]
            raise ValueError(
                f"particles {self._ids[self._pi[p]]} and {self._ids[self._pj[p]]} overlap by "
                f"{self._pdel[p]:.3e} m, more than the smaller radius: not a valid start")
        for wall in walls:
            self.add_wall(wall)

    def _allocate(self, pos, vel, omg, rad, mass) -> None:
        """The engine's arrays for particles (N, 3) ``pos``, ``vel``, ``omg`` and (N,) ``rad``,
        ``mass`` (stored per component, (3, N)), no walls yet, clocks at zero."""
        n = pos.shape[0]
        self.time = 0.0
        self.steps = 0
        self.rebuilds = 0
        self._pos = np.ascontiguousarray(pos.T)
        self._vel = np.ascontiguousarray(vel.T)
        self._omg = np.ascontiguousarray(omg.T)
        self._frc = np.zeros((3, n))
        self._trq = np.zeros((3, n))
        self._scal = _scalars(rad, mass)
        self._ids = np.arange(n, dtype=np.int64)
        self._xref = self._pos.copy()
        self._zprev = self._pos[2].copy()
        self._walls = []
        self._wtype, self._wpar, self._wowner = encode_walls([])
        self._wstart = np.zeros(n + 1, dtype=np.int64)    # wall list (CSR over particles)
        self._wslot = np.zeros(0, dtype=np.int64)
        self._wsp = np.zeros((3, 0))                     # springs [m] of the listed wall slots
        self._wdel = np.zeros(0)                         # their overlaps [m]
        self._ev_f = np.zeros((1024, N_EVENT_FIELDS))   # zeroed: fill files hold no stray bytes
        self._ev_i = np.zeros(1024, dtype=np.int64)
        self._nev = 0
        self._nlist = None

    def set_contact(self, contact: ContactParams | None = None, wall_contact: ContactParams | None = None) -> None:
        """Replace the contact law of particle pairs and/or of walls (None: keep), for example
        to settle a packing without friction; the time step must stay below its safe limit
        for the new stiffnesses.  Contact springs are kept (a law with mu = 0 resets them)."""
        contact = contact or self.contact
        wall_contact = wall_contact or self.wall_contact
        _check_laws(contact, wall_contact)
        tc = self._min_contact_time(self._scal[MASS], contact, wall_contact)
        if self.dt > MAX_DT_FRACTION * tc:
            raise ValueError(f"the new contact law has t_c = {tc:.4e} s: the time step dt = {self.dt:.4e} s "
                             f"would exceed its safe limit {MAX_DT_FRACTION} x t_c")
        self.contact, self.wall_contact = contact, wall_contact
        self.min_contact_time = tc
        self._evaluate_forces()

    # ------------------------------------------------------------------ validation helpers
    def _min_contact_time(self, mass, contact=None, wall_contact=None):
        return shortest_contact_time(mass, contact or self.contact, wall_contact or self.wall_contact)

    def _check_dt(self, dt, dt_fraction):
        tc = self.min_contact_time
        if dt is None:
            f = float(dt_fraction)
            if not (math.isfinite(f) and 0 < f <= MAX_DT_FRACTION):
                raise ValueError(f"dt_fraction={dt_fraction!r} must be in (0, {MAX_DT_FRACTION}]")
            return f * tc
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt={dt!r} must be a finite time > 0 s")
        if dt > MAX_DT_FRACTION * tc:
            raise ValueError(
                f"dt={dt:.4e} s is larger than the safe limit {MAX_DT_FRACTION} x t_c = "
                f"{MAX_DT_FRACTION * tc:.4e} s (shortest contact time t_c = {tc:.4e} s)")
        return dt

    @staticmethod
    def _optional_height(name, value, default):
        if value is None:
            return default
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{name}={value!r} must be a finite height in m or None")
        return v

    # ------------------------------------------------------------------ walls
    @property
    def walls(self):
        """The walls, in the order added (their index is used by wall_contacts)."""
        return tuple(self._walls)

    def add_wall(self, wall) -> int:
        """Add a Plane, Cylinder or OrificePlate; returns its index."""
        self._check_wall(wall, len(self._walls))
        self._walls.append(wall)
        self._wall_changed(index=len(self._walls) - 1)
        return len(self._walls) - 1

    def replace_wall(self, index: int, wall) -> None:
        """Replace wall ``index`` (for example open the orifice); its contact history is reset."""
        if not 0 <= index < len(self._walls):
            raise IndexError(f"wall index {index} out of range (have {len(self._walls)} walls)")
        self._check_wall(wall, index)
        self._walls[index] = wall
        self._wall_changed(index)

    def _check_wall(self, wall, index):
        if not isinstance(wall, WALL_TYPES):
            raise TypeError(f"a wall must be one of {[t.__name__ for t in WALL_TYPES]}, got {type(wall).__name__}")
        others = [w for k, w in enumerate(self._walls) if k != index] + [wall]
        cyl = [w.radius for w in others if isinstance(w, Cylinder)]
        hole = [w.orifice_radius for w in others if isinstance(w, OrificePlate)]
        if cyl and hole and max(hole) >= min(cyl):
            raise ValueError(f"orifice radius {max(hole)} m must be smaller than the silo (cylinder) "
                             f"radius {min(cyl)} m")
        from .walls import wall_contact
        wtype, wpar, _ = encode_walls([wall])
        r = self._scal[RADIUS]
        for k in range(self.n_particles):
            delta = max(wall_contact(t, p, self._pos[0, k], self._pos[1, k], self._pos[2, k], r[k])[0]
                        for t, p in zip(wtype, wpar))
            if delta > r[k]:
                raise ValueError(f"particle {self._ids[k]} overlaps the new {type(wall).__name__} by "
                                 f"{delta:.3e} m, more than its radius {r[k]:.3e} m")

    def _wall_changed(self, index):
        """Re-encode the walls; the contact history of wall ``index`` starts from zero."""
        wtype, wpar, owner = encode_walls(self._walls)
        renumber = np.full(self._wowner.size, -1, dtype=np.int64)     # old slot -> new slot
        renumber[self._wowner != index] = np.flatnonzero(owner != index)
        slot = renumber[self._wslot]
        kept = slot >= 0
        particle = self._slot_particles()
        counts = np.bincount(particle[kept], minlength=self.n_particles)
        self._wstart = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self._wslot, self._wsp = slot[kept], np.ascontiguousarray(self._wsp[:, kept])
        self._wtype, self._wpar, self._wowner = wtype, wpar, owner
        self._rebuild()          # the wall lists
        self._evaluate_forces()

    # ------------------------------------------------------------------ kernels
    def _rebuild(self, fresh=False):
        n = self.n_particles
        if fresh:
            old = (np.zeros(n + 1, dtype=np.int64), np.zeros(0, dtype=np.int32), np.zeros((3, 0)))
        else:
            old = (self._start, self._pj, self._hist)
        out = rebuild(self._cell_size, self.skin, self._pos, self._vel, self._omg, self._frc,
                      self._trq, self._scal, self._ids, self._wtype, self._wpar, self._xref, *old,
                      self._wstart, self._wslot, self._wsp)
        (self._start, self._pi, self._pj, self._rstart, self._rpair, self._hist,
         self._wstart, self._wslot, self._wsp, self._wdel, lost) = out
        self._check_lost(lost)
        npair = self._pi.size
        self._pf = np.zeros((3, npair))
        self._pt = np.zeros((3, npair))
        self._pdel = np.zeros(npair)

    @staticmethod
    def _check_lost(lost):
        if lost:
            raise RuntimeError(f"{lost} contact histories were lost at a neighbour-list rebuild "
                               "(a particle in contact moved more than the skin in one step): "
                               "the time step is too large or the simulation blew up")

    def _evaluate_forces(self):
        """Forces and torques at the current state without advancing the contact springs."""
        all_pair_forces(self._pi, self._pj, self._pos, self._vel, self._omg, self._scal[RADIUS],
                    self._hist, self._pf, self._pt, self._pdel, self.contact.as_array(), 0.0)
        particle_forces(self._pos, self._vel, self._omg, self._frc, self._trq, self._scal,
                        self._start, self._rstart, self._rpair, self._pf, self._pt, self._pdel,
                        self._wstart, self._slot_particles(), self._wslot, self._wtype, self._wpar,
                        self._wsp, self._wdel,
                        self.wall_contact.as_array(), self.gravity, 0.0, 0.0)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` time steps of ``dt``."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"number of steps n={n!r} must be an integer >= 0")
        if n == 0:
            return
        out = advance(int(n), self.time, self.dt, self._pos, self._vel, self._omg, self._frc,
                      self._trq, self._scal, self._ids, self._xref, self._zprev,
                      self._start, self._pi, self._pj, self._rstart, self._rpair, self._hist,
                      self._pf, self._pt, self._pdel, self._wstart, self._wslot, self._wtype,
                      self._wpar, self._wsp, self._wdel, self.contact.as_array(),
                      self.wall_contact.as_array(), self.gravity, self.skin,
                      self._cell_size, self.crossing_plane_z, self.refeed_below,
                      self.refeed_shift, self._ev_f, self._ev_i, self._nev)
        (done, nreb, lost, self._start, self._pi, self._pj, self._rstart, self._rpair, self._hist,
         self._pf, self._pt, self._pdel, self._wstart, self._wslot, self._wsp, self._wdel,
         self._ev_f, self._ev_i, self._nev) = out
        self.steps += done
        self.time += done * self.dt
        self.rebuilds += nreb
        self._check_lost(lost)

    def set_skin(self, skin: float) -> None:
        """Verlet skin [m] from now on (a finite length > 0); the neighbour lists are rebuilt
        with it at once.  Only the cost of a step depends on it: the list holds every pair
        within the skin and is rebuilt once a particle has moved half of it."""
        self.skin = _checked_skin(skin)
        self._cell_size = _cell_size(float(self._scal[RADIUS].max()), self.skin)
        self._rebuild()

    def move_particles(self, indices, positions) -> None:
        """Put particles ``indices`` at ``positions`` (K, 3) [m] at rest, with no contact
        history (used for reinsertion).  The caller makes sure the new spots are free."""
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        if idx.size == 0:
            return
        new = _vectors("positions", positions, idx.size)
        if idx.min() < 0 or idx.max() >= self.n_particles or np.unique(idx).size != idx.size:
            raise ValueError(f"indices must be distinct particle indices in [0, {self.n_particles})")
        slot = np.empty(self.n_particles, dtype=np.int64)
        slot[self._ids] = np.arange(self.n_particles)
        k = slot[idx]
        self._pos[:, k] = new.T
        self._vel[:, k] = 0.0
        self._omg[:, k] = 0.0
        moved = np.zeros(self.n_particles, dtype=bool)
        moved[k] = True
        self._hist[:, moved[self._pi] | moved[self._pj]] = 0.0
        self._wsp[:, moved[self._slot_particles()]] = 0.0
        self._frc[:, k] = self._scal[MASS][k] * self.gravity[:, None]
        self._trq[:, k] = 0.0
        self._rebuild()
        self.rebuilds += 1

    def add_particles(self, positions, radii, densities, velocity=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Add K particles at ``positions`` (K, 3) [m] with ``radii`` (K,) [m] and ``densities``
        (K,) or scalar [kg/m^3], all moving at ``velocity`` (3,) [m/s], without rotation or
        contact history (e.g. the next layer of a fill); every contact history already held is
        kept.  Returns their indices (the next ones).  The caller makes sure the new spots are
        free.  Refused if the time step is above the safe limit for the new masses."""
        pos = _vectors("positions", positions, len(positions))
        k = pos.shape[0]
        rad = _positive("radii", radii, k)
        rho = _positive("densities", densities, k)
        vel = _vectors("velocity", velocity, 1).T
        mass = sphere_masses(rad, rho)
        tc = self._min_contact_time(np.concatenate([self._scal[MASS], mass]))
        if self.dt > MAX_DT_FRACTION * tc:
            raise ValueError(f"dt={self.dt:.4e} s is larger than the safe limit {MAX_DT_FRACTION} x t_c = "
                             f"{MAX_DT_FRACTION * tc:.4e} s of the particles added (shortest contact time "
                             f"t_c = {tc:.4e} s)")
        n = self.n_particles
        self.min_contact_time = tc
        self._cell_size = max(self._cell_size, _cell_size(float(rad.max()), self.skin))
        self._pos = np.ascontiguousarray(np.hstack([self._pos, pos.T]))
        self._vel = np.ascontiguousarray(np.hstack([self._vel, np.repeat(vel, k, axis=1)]))
        self._omg = np.ascontiguousarray(np.hstack([self._omg, np.zeros((3, k))]))
        self._frc = np.ascontiguousarray(np.hstack([self._frc, mass * self.gravity[:, None]]))
        self._trq = np.ascontiguousarray(np.hstack([self._trq, np.zeros((3, k))]))
        self._scal = np.ascontiguousarray(np.hstack([self._scal, _scalars(rad, mass)]))
        self._ids = np.concatenate([self._ids, np.arange(n, n + k, dtype=np.int64)])
        self._xref = self._pos.copy()
        self._zprev = self._pos[2].copy()
        self._wstart = np.concatenate([self._wstart, np.full(k, self._wstart[-1], dtype=np.int64)])
        self._start = np.concatenate([self._start, np.full(k, self._start[-1], dtype=self._start.dtype)])
        self._rebuild()
        self.rebuilds += 1
        return np.arange(n, n + k)

    def park_particles(self, indices, positions) -> None:
        """Put particles ``indices`` at ``positions`` (K, 3) [m] at rest and make them immobile
        for good (zero inverse mass and inertia: forces no longer move them), e.g. grains
        drained from a silo that are not reinserted.  The caller picks spots where no other
        grain comes within reach."""
        self.move_particles(indices, positions)
        slot = np.empty(self.n_particles, dtype=np.int64)
        slot[self._ids] = np.arange(self.n_particles)
        k = slot[np.asarray(indices, dtype=np.int64).reshape(-1)]
        self._scal[INV_MASS, k] = 0.0
        self._scal[INV_INERTIA, k] = 0.0

    @property
    def immobile(self) -> np.ndarray:
        """True (N,) for the particles made immobile by park_particles."""
        return self._user_order(self._scal[INV_MASS] == 0.0)

    def add_velocities(self, indices, dv) -> None:
        """Add velocity changes dv (K, 3) [m/s] to particles ``indices`` (a kick)."""
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        dv = _vectors("dv", dv, idx.size)
        slot = np.empty(self.n_particles, dtype=np.int64)
        slot[self._ids] = np.arange(self.n_particles)
        self._vel[:, slot[idx]] += dv.T

    def limit_speed(self, vmax: float) -> int:
        """Scale down every velocity faster than vmax [m/s] to vmax; returns how many."""
        speed = np.sqrt(np.sum(self._vel**2, axis=0))
        fast = speed > vmax
        self._vel[:, fast] *= vmax / speed[fast]
        return int(fast.sum())

    def internal_arrays(self) -> dict:
        """Views of the state in the engine's internal (cell-sorted) order, for fast
        statistics: 'position', 'velocity', 'angular_velocity' (3, N), 'radius', 'mass' (N,),
        'particle' (N,) the user index of each column; 'pair_i', 'pair_j', 'pair_overlap' (P,)
        the Verlet pairs (columns) and their overlaps [m]; 'wall_particle', 'wall_overlap' (Q,)
        the listed wall slots (the column of each) and their overlaps [m].  Do not modify them."""
        return {"position": self._pos, "velocity": self._vel, "angular_velocity": self._omg,
                "radius": self._scal[RADIUS], "mass": self._scal[MASS], "particle": self._ids,
                "pair_i": self._pi, "pair_j": self._pj, "pair_overlap": self._pdel,
                "wall_particle": self._slot_particles(),
                "wall_overlap": self._wdel}

    def _slot_particles(self) -> np.ndarray:
        """The column (internal index) of each listed wall slot (Q,)."""
        return slot_particles(self._wstart)

    def _upgrade(self, version: int) -> None:
        """Called by silodem.state after loading a file of an older format ``version``: wall
        springs saved per slot and grain, (S, 3, N), and overlaps (S, N) (version 1 files
        written before they were kept per listed slot) go to the listed slots."""
        if version == 1 and "_whist" in vars(self):
            particle = self._slot_particles()
            self._wsp = np.ascontiguousarray(self._whist[self._wslot, :, particle].T)
            self._wdel = np.ascontiguousarray(self._wdel[self._wslot, particle])
            del self._whist

    def memory_bytes(self) -> int:
        """Bytes held by the engine's arrays: particle state, neighbour and wall lists, contact
        histories, pair results and the crossing buffer."""
        return sum(a.nbytes for a in vars(self).values() if isinstance(a, np.ndarray))

    # ------------------------------------------------------------------ state read-back
    def _user_order(self, a):
        out = np.empty((self.n_particles,) + a.shape[:-1][::-1], dtype=a.dtype) if a.ndim > 1 else np.empty_like(a)
        out[self._ids] = a.T if a.ndim > 1 else a
        return out

    @property
    def n_particles(self) -> int:
        return self._pos.shape[1]

    @property
    def positions(self) -> np.ndarray:
        """Centres (N, 3) [m]."""
        return self._user_order(self._pos)

    @property
    def velocities(self) -> np.ndarray:
        """Velocities (N, 3) [m/s] at the current time."""
        return self._user_order(self._vel)

    @property
    def angular_velocities(self) -> np.ndarray:
        """Angular velocities (N, 3) [rad/s]."""
        return self._user_order(self._omg)

    @property
    def forces(self) -> np.ndarray:
        """Total force (N, 3) [N] on each particle, gravity included, at the current positions."""
        return self._user_order(self._frc)

    @property
    def torques(self) -> np.ndarray:
        """Total torque (N, 3) [N m] about each particle's centre."""
        return self._user_order(self._trq)

    @property
    def radii(self) -> np.ndarray:
        return self._user_order(self._scal[RADIUS])

    @property
    def masses(self) -> np.ndarray:
        return self._user_order(self._scal[MASS])

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy [J]."""
        m = self._scal[MASS]
        inv = self._scal[INV_INERTIA]
        inertia = np.divide(1.0, inv, out=0.4 * m * self._scal[RADIUS] ** 2, where=inv > 0)   # parked: I
        return float(0.5 * np.sum(m * np.sum(self._vel**2, axis=0))
                     + 0.5 * np.sum(inertia * np.sum(self._omg**2, axis=0)))

    def contacts(self) -> dict:
        """Particle pairs in contact: {'i', 'j' (i < j), 'overlap' [m]}."""
        sel = np.flatnonzero(self._pdel > 0)
        a, b = self._ids[self._pi[sel]], self._ids[self._pj[sel]]
        i, j = np.minimum(a, b), np.maximum(a, b)
        order = np.lexsort((j, i))
        return {"i": i[order], "j": j[order], "overlap": self._pdel[sel][order]}

    def wall_contacts(self) -> dict:
        """Particle-wall contacts: {'particle', 'wall' (index in walls), 'overlap' [m]}, one row
        per contact point (a sphere seated in the orifice touches two rim points)."""
        sel = np.flatnonzero(self._wdel > 0)
        k = self._slot_particles()[sel]
        part, wall = self._ids[k], self._wowner[self._wslot[sel]]
        order = np.lexsort((wall, part))
        return {"particle": part[order], "wall": wall[order], "overlap": self._wdel[sel][order]}

    def max_overlap(self) -> float:
        """Largest overlap [m] of any contact, particle-particle or particle-wall."""
        m = float(self._pdel.max()) if self._pdel.size else 0.0
        return max(m, float(self._wdel.max()) if self._wdel.size else 0.0)

    def verlet_pairs(self) -> np.ndarray:
        """Pairs (M, 2) of particle indices, i < j, sorted, held by the Verlet list."""
        a, b = self._ids[self._pi], self._ids[self._pj]
        pairs = np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1)
        return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]

    def pop_crossings(self) -> dict:
        """Crossings of z = crossing_plane_z logged since the last call, then forget them.

        Keys: 'particle' and EVENT_FIELDS: time 't' [s], position 'x', 'y' [m] and velocity
        'vx', 'vy', 'vz' [m/s] at the crossing (interpolated within the step, where the motion
        is a straight drift), 'direction' (-1 downward, +1 upward).
        """
        n = self._nev
        out = {"particle": self._ev_i[:n].copy()}
        for k, name in enumerate(EVENT_FIELDS):
            out[name] = self._ev_f[:n, k].copy()
        out["direction"] = out["direction"].astype(np.int8)
        self._nev = 0
        return out
