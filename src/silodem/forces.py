"""Force kernels: the loop over the flat Verlet list of pairs, the loop over the flat list of
wall slots, and the per-particle pass that adds gravity to each particle's pair and wall
forces, summed in a fixed order (no atomics, so the sums do not depend on the number of
threads)."""
import math

import numpy as np
from numba import prange

from ._jit import inline_kernel, kernel, parallel_kernel
from .contact import contact_force_elastic, contact_force_total
from .walls import wall_geometry

# rows of the per-particle scalar array ``scal``
RADIUS, MASS, INV_MASS, INV_INERTIA = 0, 1, 2, 3
N_SCALARS = 4


@inline_kernel
def _pair_geometry(p, pi, pj, pos, vel, omg, rad):
    """(gap2, nx, ny, nz, delta, vcx, vcy, vcz) of listed pair p: d^2 - (r_i + r_j)^2 [m^2]
    (< 0: touching), the unit normal from i to j, the overlap [m] and the velocity of i's
    contact point relative to j's (lever arms r - delta/2).  The caller compares gap2 with 0
    (exactly d^2 < (r_i + r_j)^2): a boolean in the returned tuple stops LLVM vectorising the
    pair loop (2.3 times slower, measured)."""
    i = pi[p]
    j = pj[p]
    dx = pos[0, j] - pos[0, i]
    dy = pos[1, j] - pos[1, i]
    dz = pos[2, j] - pos[2, i]
    d2 = dx * dx + dy * dy + dz * dz
    rs = rad[i] + rad[j]
    dist = math.sqrt(d2)
    nx = dx / dist
    ny = dy / dist
    nz = dz / dist
    delta = rs - dist
    ai = rad[i] - 0.5 * delta
    aj = rad[j] - 0.5 * delta
    wx = ai * omg[0, i] + aj * omg[0, j]
    wy = ai * omg[1, i] + aj * omg[1, j]
    wz = ai * omg[2, i] + aj * omg[2, j]
    vcx = vel[0, i] - vel[0, j] + wy * nz - wz * ny
    vcy = vel[1, i] - vel[1, j] + wz * nx - wx * nz
    vcz = vel[2, i] - vel[2, j] + wx * ny - wy * nx
    return d2 - rs * rs, nx, ny, nz, delta, vcx, vcy, vcz


@inline_kernel
def _pair_store(p, touch, nx, ny, nz, delta, fn, ftx, fty, ftz, sx, sy, sz, hist, pf, pt, pdel):
    """Write pair p's spring, force, torque factor and overlap (zeros when apart)."""
    hist[0, p] = sx if touch else 0.0
    hist[1, p] = sy if touch else 0.0
    hist[2, p] = sz if touch else 0.0
    pf[0, p] = ftx - fn * nx if touch else 0.0
    pf[1, p] = fty - fn * ny if touch else 0.0
    pf[2, p] = ftz - fn * nz if touch else 0.0
    pt[0, p] = ny * ftz - nz * fty if touch else 0.0
    pt[1, p] = nz * ftx - nx * ftz if touch else 0.0
    pt[2, p] = nx * fty - ny * ftx if touch else 0.0
    pdel[p] = delta if touch else 0.0


@parallel_kernel
def pair_forces(pi, pj, pos, vel, omg, rad, hist, pf, pt, pdel, par, dt_spring):
    """Contact force of every listed pair on its first particle, elastic cap.

    par: pair contact parameters (kn, kt, gamma_n, gamma_t, mu, cap_total).
    Writes pf (3, P): force on i [N] (j gets -pf); pt (3, P): n x F_t [N], the torque on each
    body being its lever arm (r - delta/2) times pt; pdel (P,): overlap [m], 0 when apart;
    hist (3, P): tangential springs [m], updated in place.
    """
    kn, kt, gn, gt, mu = par[0], par[1], par[2], par[3], par[4]
    # Branch-free: every pair is evaluated and pairs apart get zeros by selection, so that
    # LLVM vectorises this loop (gathers of the particle data, four pairs per instruction).
    for p in prange(pi.shape[0]):
        gap2, nx, ny, nz, delta, vcx, vcy, vcz = _pair_geometry(p, pi, pj, pos, vel, omg, rad)
        fn, ftx, fty, ftz, sx, sy, sz = contact_force_elastic(
            nx, ny, nz, delta, vcx, vcy, vcz, hist[0, p], hist[1, p], hist[2, p], kn, kt, gn, gt, mu, dt_spring)
        _pair_store(p, gap2 < 0.0, nx, ny, nz, delta, fn, ftx, fty, ftz, sx, sy, sz, hist, pf, pt, pdel)


@parallel_kernel
def pair_forces_total(pi, pj, pos, vel, omg, rad, hist, pf, pt, pdel, par, dt_spring):
    """pair_forces with the total cap (a kernel of its own, so that each loop vectorises)."""
    kn, kt, gn, gt, mu = par[0], par[1], par[2], par[3], par[4]
    for p in prange(pi.shape[0]):
        gap2, nx, ny, nz, delta, vcx, vcy, vcz = _pair_geometry(p, pi, pj, pos, vel, omg, rad)
        fn, ftx, fty, ftz, sx, sy, sz = contact_force_total(
            nx, ny, nz, delta, vcx, vcy, vcz, hist[0, p], hist[1, p], hist[2, p], kn, kt, gn, gt, mu, dt_spring)
        _pair_store(p, gap2 < 0.0, nx, ny, nz, delta, fn, ftx, fty, ftz, sx, sy, sz, hist, pf, pt, pdel)


@kernel
def all_pair_forces(pi, pj, pos, vel, omg, rad, hist, pf, pt, pdel, par, dt_spring):
    """pair_forces or pair_forces_total, by the cap in par[5]."""
    if par[5] != 0.0:
        pair_forces_total(pi, pj, pos, vel, omg, rad, hist, pf, pt, pdel, par, dt_spring)
    else:
        pair_forces(pi, pj, pos, vel, omg, rad, hist, pf, pt, pdel, par, dt_spring)


@inline_kernel
def _wall_slot_geometry(q, wpart, wslot, pos, vel, omg, rad, wtype, wpar):
    """(delta, nx, ny, nz, a, vcx, vcy, vcz) of listed wall slot q: overlap [m], unit normal
    towards the wall, lever arm r - delta [m] and the velocity of the contact point [m/s]."""
    i = wpart[q]
    w = wslot[q]
    r = rad[i]
    delta, nx, ny, nz = wall_geometry(wtype[w], wpar[w, 0], wpar[w, 1], wpar[w, 2], wpar[w, 3], wpar[w, 4],
                                      wpar[w, 5], pos[0, i], pos[1, i], pos[2, i], r)
    a = r - delta
    vcx = vel[0, i] + a * (omg[1, i] * nz - omg[2, i] * ny)
    vcy = vel[1, i] + a * (omg[2, i] * nx - omg[0, i] * nz)
    vcz = vel[2, i] + a * (omg[0, i] * ny - omg[1, i] * nx)
    return delta, nx, ny, nz, a, vcx, vcy, vcz


@inline_kernel
def _wall_slot_store(q, delta, nx, ny, nz, a, fn, ftx, fty, ftz, sx, sy, sz, wsp, wdel, wf, wt):
    """Write slot q's spring, overlap, force and torque (zeros when apart)."""
    touch = delta > 0.0
    wsp[0, q] = sx if touch else 0.0
    wsp[1, q] = sy if touch else 0.0
    wsp[2, q] = sz if touch else 0.0
    wdel[q] = delta if touch else 0.0
    wf[0, q] = ftx - fn * nx if touch else 0.0
    wf[1, q] = fty - fn * ny if touch else 0.0
    wf[2, q] = ftz - fn * nz if touch else 0.0
    wt[0, q] = a * (ny * ftz - nz * fty) if touch else 0.0
    wt[1, q] = a * (nz * ftx - nx * ftz) if touch else 0.0
    wt[2, q] = a * (nx * fty - ny * ftx) if touch else 0.0


@parallel_kernel
def wall_slot_forces(wpart, wslot, pos, vel, omg, rad, wtype, wpar, wsp, wdel, wf, wt, wall_par, dt_spring):
    """Contact of every listed wall slot with its particle, elastic cap (branch-free, so that
    LLVM vectorises the loop).

    wpart (Q,): the particle of each listed slot; wslot (Q,): its wall slot.  Writes wf (3, Q):
    force on the particle [N]; wt (3, Q): torque [N m]; wdel (Q,): overlap [m], 0 when apart;
    wsp (3, Q): springs [m], updated in place.
    """
    kn, kt, gn, gt, mu = wall_par[0], wall_par[1], wall_par[2], wall_par[3], wall_par[4]
    for q in prange(wpart.shape[0]):
        delta, nx, ny, nz, a, vcx, vcy, vcz = _wall_slot_geometry(q, wpart, wslot, pos, vel, omg, rad, wtype, wpar)
        fn, ftx, fty, ftz, sx, sy, sz = contact_force_elastic(
            nx, ny, nz, delta, vcx, vcy, vcz, wsp[0, q], wsp[1, q], wsp[2, q], kn, kt, gn, gt, mu, dt_spring)
        _wall_slot_store(q, delta, nx, ny, nz, a, fn, ftx, fty, ftz, sx, sy, sz, wsp, wdel, wf, wt)


@parallel_kernel
def wall_slot_forces_total(wpart, wslot, pos, vel, omg, rad, wtype, wpar, wsp, wdel, wf, wt, wall_par, dt_spring):
    """wall_slot_forces with the total cap."""
    kn, kt, gn, gt, mu = wall_par[0], wall_par[1], wall_par[2], wall_par[3], wall_par[4]
    for q in prange(wpart.shape[0]):
        delta, nx, ny, nz, a, vcx, vcy, vcz = _wall_slot_geometry(q, wpart, wslot, pos, vel, omg, rad, wtype, wpar)
        fn, ftx, fty, ftz, sx, sy, sz = contact_force_total(
            nx, ny, nz, delta, vcx, vcy, vcz, wsp[0, q], wsp[1, q], wsp[2, q], kn, kt, gn, gt, mu, dt_spring)
        _wall_slot_store(q, delta, nx, ny, nz, a, fn, ftx, fty, ftz, sx, sy, sz, wsp, wdel, wf, wt)


@parallel_kernel
def particle_sums(vel, omg, frc, trq, scal, start, rstart, rpair, pf, pt, pdel, wstart, wf, wt, gravity,
                  half_kick):
    """Total force and torque on every particle, then (if half_kick > 0) v += half_kick*F/m.

    Gravity m*g, the particle's own pairs (start) and the pairs where it is second
    (rstart/rpair), then its listed wall slots (wstart; forces wf and torques wt), summed in
    that fixed order.  Each particle's sum is formed in one fixed order by one thread, which
    keeps the result bitwise independent of the thread count.
    """
    for i in prange(frc.shape[1]):
        r = scal[RADIUS, i]
        m = scal[MASS, i]
        fx = m * gravity[0]
        fy = m * gravity[1]
        fz = m * gravity[2]
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for p in range(start[i], start[i + 1]):
            fx += pf[0, p]
            fy += pf[1, p]
            fz += pf[2, p]
            a = r - 0.5 * pdel[p]
            tx += a * pt[0, p]
            ty += a * pt[1, p]
            tz += a * pt[2, p]
        for q in range(rstart[i], rstart[i + 1]):
            p = rpair[q]
            fx -= pf[0, p]
            fy -= pf[1, p]
            fz -= pf[2, p]
            a = r - 0.5 * pdel[p]
            tx += a * pt[0, p]
            ty += a * pt[1, p]
            tz += a * pt[2, p]
        for q in range(wstart[i], wstart[i + 1]):
            fx += wf[0, q]
            fy += wf[1, q]
            fz += wf[2, q]
            tx += wt[0, q]
            ty += wt[1, q]
            tz += wt[2, q]
        frc[0, i] = fx
        frc[1, i] = fy
        frc[2, i] = fz
        trq[0, i] = tx
        trq[1, i] = ty
        trq[2, i] = tz
        if half_kick > 0.0:
            im = half_kick * scal[INV_MASS, i]
            ii = half_kick * scal[INV_INERTIA, i]
            vel[0, i] += im * fx
            vel[1, i] += im * fy
            vel[2, i] += im * fz
            omg[0, i] += ii * tx
            omg[1, i] += ii * ty
            omg[2, i] += ii * tz


@kernel
def particle_forces(pos, vel, omg, frc, trq, scal, start, rstart, rpair, pf, pt, pdel,
                    wstart, wpart, wslot, wtype, wpar, wsp, wdel, wall_par, gravity, dt_spring, half_kick):
    """Total force and torque on every particle (particle_sums), its wall contacts evaluated
    first for the listed slots (wall_slot_forces, by the cap in wall_par[5]), then (if
    half_kick > 0) v += half_kick*F/m.

    wstart (N + 1): each particle's listed wall slots (CSR); wpart (Q,) the particle of each
    (``neighbours.slot_particles``).  wdel (Q,) receives the overlaps [m] of the listed slots,
    wsp (3, Q) their springs [m].
    """
    nslot = wslot.shape[0]
    wf = np.empty((3, nslot))
    wt = np.empty((3, nslot))
    if wall_par[5] != 0.0:
        wall_slot_forces_total(wpart, wslot, pos, vel, omg, scal[RADIUS], wtype, wpar, wsp, wdel, wf, wt,
                               wall_par, dt_spring)
    else:
        wall_slot_forces(wpart, wslot, pos, vel, omg, scal[RADIUS], wtype, wpar, wsp, wdel, wf, wt,
                         wall_par, dt_spring)
    particle_sums(vel, omg, frc, trq, scal, start, rstart, rpair, pf, pt, pdel, wstart, wf, wt, gravity,
                  half_kick)
