"""The time loop, entirely in numba: velocity Verlet (kick-drift-kick), second order.

One step: v += dt/2 F/m (and omega += dt/2 T/I); x += dt v; scan (crossings of the recording
plane, re-feeding, displacement since the last neighbour build); rebuild the Verlet list if any
particle moved more than skin/2; pair forces at the new positions with the half-step
velocities; per-particle sums; v += dt/2 F/m.  Free fall is integrated exactly.
"""
import numpy as np
from numba import prange

from ._jit import kernel, parallel_kernel
from .forces import INV_INERTIA, INV_MASS, RADIUS, all_pair_forces, particle_forces
from .neighbours import rebuild, slot_particles

N_EVENT_FIELDS = 7   # t, x, y, vx, vy, vz, direction (+1 upward, -1 downward)


@parallel_kernel
def kick_drift(pos, vel, omg, frc, trq, scal, zprev, xref, disp2, flag, dt, zc, refeed_below):
    """Half kick with the current forces, then a full drift.  zprev keeps z before the drift;
    disp2 receives the squared displacement since the last neighbour build [m^2]; flag is 1
    for particles that crossed z = zc or fell below refeed_below (handled by ``scan``)."""
    h = 0.5 * dt
    for i in prange(pos.shape[1]):
        im = h * scal[INV_MASS, i]
        ii = h * scal[INV_INERTIA, i]
        for c in range(3):
            vel[c, i] += im * frc[c, i]
            omg[c, i] += ii * trq[c, i]
        z0 = pos[2, i]
        zprev[i] = z0
        for c in range(3):
            pos[c, i] += dt * vel[c, i]
        z = pos[2, i]
        dx = pos[0, i] - xref[0, i]
        dy = pos[1, i] - xref[1, i]
        dz = z - xref[2, i]
        disp2[i] = dx * dx + dy * dy + dz * dz
        crossed = (z0 > zc and z <= zc) or (z0 <= zc and z > zc)
        flag[i] = 1 if (crossed or z < refeed_below) else 0


@kernel
def _clear_history(i, start, rstart, rpair, hist, wstart, wsp):
    for p in range(start[i], start[i + 1]):
        hist[0, p] = 0.0
        hist[1, p] = 0.0
        hist[2, p] = 0.0
    for q in range(rstart[i], rstart[i + 1]):
        p = rpair[q]
        hist[0, p] = 0.0
        hist[1, p] = 0.0
        hist[2, p] = 0.0
    for q in range(wstart[i], wstart[i + 1]):
        wsp[0, q] = 0.0
        wsp[1, q] = 0.0
        wsp[2, q] = 0.0


@kernel
def scan(t, dt, pos, vel, ids, zprev, disp2, flag, zc, refeed_below, refeed_shift,
         start, rstart, rpair, hist, wstart, wsp, ev_f, ev_i, nev):
    """Serial pass over the particles flagged by kick_drift, in index order: record crossings
    of z = zc (interpolated within the step) and re-feed particles below refeed_below.
    Returns (max squared displacement since the last build [m^2], ev_f, ev_i, nev); a
    re-fed particle forces a rebuild (infinite displacement)."""
    maxd2 = 0.0
    for i in range(pos.shape[1]):
        if disp2[i] > maxd2:
            maxd2 = disp2[i]
    for i in range(pos.shape[1]):
        if flag[i] == 0:
            continue
        z = pos[2, i]
        z0 = zprev[i]
        if (z0 > zc and z <= zc) or (z0 <= zc and z > zc):
            if nev == ev_i.shape[0]:
                grown_f = np.zeros((2 * nev + 16, ev_f.shape[1]))
                grown_i = np.zeros(2 * nev + 16, dtype=np.int64)
                grown_f[:nev] = ev_f[:nev]
                grown_i[:nev] = ev_i[:nev]
                ev_f = grown_f
                ev_i = grown_i
            frac = (z0 - zc) / (z0 - z)              # fraction of the step before the crossing
            back = (1.0 - frac) * dt
            ev_f[nev, 0] = t + frac * dt
            ev_f[nev, 1] = pos[0, i] - back * vel[0, i]
            ev_f[nev, 2] = pos[1, i] - back * vel[1, i]
            ev_f[nev, 3] = vel[0, i]
            ev_f[nev, 4] = vel[1, i]
            ev_f[nev, 5] = vel[2, i]
            ev_f[nev, 6] = 1.0 if z > z0 else -1.0
            ev_i[nev] = ids[i]
            nev += 1
        if z < refeed_below:
            pos[2, i] = z + refeed_shift
            _clear_history(i, start, rstart, rpair, hist, wstart, wsp)
            maxd2 = np.inf
    return maxd2, ev_f, ev_i, nev


@kernel
def advance(nsteps, t0, dt, pos, vel, omg, frc, trq, scal, ids, xref, zprev,
            start, pi, pj, rstart, rpair, hist, pf, pt, pdel,
            wstart, wslot, wtype, wpar, wsp, wdel, par, wall_par, gravity, skin, cell_size,
            zc, refeed_below, refeed_shift, ev_f, ev_i, nev):
    """Advance ``nsteps`` steps of ``dt`` [s] from time ``t0`` [s], all in compiled code.
    par, wall_par: contact parameters of particle pairs and of walls (ContactParams.as_array).

    Returns (steps_done, nrebuild, lost, start, pi, pj, rstart, rpair, hist, pf, pt, pdel,
    wstart, wslot, wsp, wdel, ev_f, ev_i, nev).  It stops early only if a rebuild lost a
    contact history (lost > 0).
    """
    nrebuild = 0
    lost = 0
    half_skin2 = (0.5 * skin) ** 2
    done = 0
    n = pos.shape[1]
    disp2 = np.empty(n)
    flag = np.empty(n, dtype=np.uint8)
    wpart = slot_particles(wstart)
    for s in range(nsteps):
        kick_drift(pos, vel, omg, frc, trq, scal, zprev, xref, disp2, flag, dt, zc, refeed_below)
        maxd2, ev_f, ev_i, nev = scan(t0 + s * dt, dt, pos, vel, ids, zprev, disp2, flag, zc,
                                      refeed_below, refeed_shift, start, rstart, rpair,
                                      hist, wstart, wsp, ev_f, ev_i, nev)
        if maxd2 > half_skin2:
            start, pi, pj, rstart, rpair, hist, wstart, wslot, wsp, wdel, lost = rebuild(
                cell_size, skin, pos, vel, omg, frc, trq, scal, ids, wtype, wpar,
                xref, start, pj, hist, wstart, wslot, wsp)
            npair = pi.shape[0]
            pf = np.empty((3, npair))
            pt = np.empty((3, npair))
            pdel = np.empty(npair)
            wpart = slot_particles(wstart)
            nrebuild += 1
        all_pair_forces(pi, pj, pos, vel, omg, scal[RADIUS], hist, pf, pt, pdel, par, dt)
        particle_forces(pos, vel, omg, frc, trq, scal, start, rstart, rpair, pf, pt, pdel,
                        wstart, wpart, wslot, wtype, wpar, wsp, wdel, wall_par, gravity, dt, 0.5 * dt)
        done += 1
        if lost > 0:
            break
    return (done, nrebuild, lost, start, pi, pj, rstart, rpair, hist, pf, pt, pdel,
            wstart, wslot, wsp, wdel, ev_f, ev_i, nev)
