"""Neighbour search: particles sorted by cell, a half Verlet list of flat pair arrays, and the
wall slots each particle can reach.

A rebuild (``rebuild``) sorts the particles by the linear index of their cell (counting sort,
so the order is deterministic and spatially local), builds the pairs (i < j) whose gap is below
the skin, the reverse index used to gather forces per particle in a fixed order, the wall
slots within reach, and carries the tangential contact history of every old pair and wall slot
over to the new lists.  Every size is counted before it is allocated, so nothing can overflow;
a contact whose history would not survive a rebuild is counted and reported by the caller
(``lost``), never silently dropped.
"""
import numpy as np
from numba import prange

from ._jit import inline_kernel, kernel, parallel_kernel
from .walls import ORIFICE_PLATE, RIM_FAR_POINT, wall_contact


@kernel
def sort_by_cell(pos, cell_size):
    """Cell grid over the particles' bounding box, cells at least ``cell_size`` [m] wide.

    Returns (order, cell_start, cell_of, nx, ny): ``order[k]`` is the current index of the
    particle that goes to place k; ``cell_start`` (ncell + 1) the CSR offsets of the cells in
    the sorted order; ``cell_of[k]`` the cell of sorted particle k.
    """
    n = pos.shape[1]
    lo = np.empty(3)
    ext = np.empty(3)
    for d in range(3):
        a = pos[d, 0]
        b = pos[d, 0]
        for i in range(1, n):
            v = pos[d, i]
            if v < a:
                a = v
            if v > b:
                b = v
        lo[d] = a
        ext[d] = b - a
    h = cell_size
    max_cells = max(8 * n, 64)
    while True:
        nxyz = np.empty(3, dtype=np.int64)
        for d in range(3):
            nxyz[d] = max(1, int(ext[d] / h))
        if nxyz[0] * nxyz[1] * nxyz[2] <= max_cells:
            break
        h *= 1.25
    nx, ny, nz = nxyz[0], nxyz[1], nxyz[2]
    inv = np.empty(3)
    for d in range(3):
        # cells are ext/n >= h wide; a zero extent gives one cell
        inv[d] = nxyz[d] / ext[d] if ext[d] > 0.0 else 0.0
    ncell = nx * ny * nz
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = min(int((pos[0, i] - lo[0]) * inv[0]), nx - 1)
        cy = min(int((pos[1, i] - lo[1]) * inv[1]), ny - 1)
        cz = min(int((pos[2, i] - lo[2]) * inv[2]), nz - 1)
        cell[i] = cx + nx * (cy + ny * cz)
    cell_start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        cell_start[cell[i] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    cell_of = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        cell_of[fill[c]] = c
        fill[c] += 1
    return order, cell_start, cell_of, nx, ny, nz


#: Slots per particle of the rebuild's scratch list: a particle with more pairs than this is
#: scanned a second time (its count known) instead.
SCRATCH_SLOTS = 16


@inline_kernel
def _scan_row(j0, j1, xi, yi, zi, ri, pos, rad, out, offset, limit, count):
    """Append the j in [j0, j1) within reach of (xi, yi, zi) (reach ri + r_j) to out[offset:],
    branch-free: every candidate is written at the next free slot (the last of ``limit`` slots
    once they are full) and counted only when within reach.  Returns the new count."""
    for j in range(j0, j1):
        ddx = pos[0, j] - xi
        ddy = pos[1, j] - yi
        ddz = pos[2, j] - zi
        cut = ri + rad[j]
        out[offset + (count if count < limit else limit - 1)] = j
        count += 1 if ddx * ddx + ddy * ddy + ddz * ddz < cut * cut else 0
    return count


@kernel
def _scan_neighbours(i, pos, rad, skin, cell_start, cell_of, nx, ny, nz, out, offset, limit):
    """Count the j > i within the skin of particle i, writing them to out[offset:offset + limit]:
    the list there is whole when the count is below ``limit`` (the slots after it hold rejected
    candidates).  The cells of a row of the half stencil are consecutive in the sorted order,
    so each row is one range of j, in the order of a cell-by-cell scan."""
    c = cell_of[i]
    cx = c % nx
    cy = (c // nx) % ny
    cz = c // (nx * ny)
    xi = pos[0, i]
    yi = pos[1, i]
    zi = pos[2, i]
    ri = rad[i] + skin
    x_lo = max(cx - 1, 0)
    x_hi = min(cx + 1, nx - 1)
    count = _scan_row(i + 1, cell_start[c - cx + x_hi + 1], xi, yi, zi, ri, pos, rad, out, offset, limit, 0)
    for dz in range(0, 2):
        z2 = cz + dz
        if z2 >= nz:
            continue
        for dy in range(-1, 2):
            if dz == 0 and dy < 1:
                continue
            y2 = cy + dy
            if y2 < 0 or y2 >= ny:
                continue
            row = nx * (y2 + ny * z2)
            count = _scan_row(cell_start[row + x_lo], cell_start[row + x_hi + 1], xi, yi, zi, ri, pos, rad,
                              out, offset, limit, count)
    return count


@parallel_kernel
def build_pairs(pos, rad, skin, cell_start, cell_of, nx, ny, nz):
    """Half Verlet list of sorted particles: pairs i < j closer than r_i + r_j + skin.

    One scan per particle into a scratch list of SCRATCH_SLOTS slots (a particle with more
    pairs is scanned again once its count is known).  Returns (start, pi, pj): pairs of
    particle i are start[i]:start[i+1], in a fixed order.
    """
    n = pos.shape[1]
    scratch = np.empty(n * SCRATCH_SLOTS, dtype=np.int32)
    counts = np.empty(n, dtype=np.int64)
    for i in prange(n):
        counts[i] = _scan_neighbours(i, pos, rad, skin, cell_start, cell_of, nx, ny, nz, scratch,
                                     i * SCRATCH_SLOTS, SCRATCH_SLOTS)
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        start[i + 1] = start[i] + counts[i]
    npair = start[n]
    pi = np.empty(npair, dtype=np.int32)
    pj = np.empty(npair, dtype=np.int32)
    for i in prange(n):
        k = counts[i]
        if k < SCRATCH_SLOTS:
            row = scratch[i * SCRATCH_SLOTS:i * SCRATCH_SLOTS + k]
        else:
            row = np.empty(k + 1, dtype=np.int32)
            _scan_neighbours(i, pos, rad, skin, cell_start, cell_of, nx, ny, nz, row, 0, k + 1)
        for m in range(k):
            pi[start[i] + m] = i
            pj[start[i] + m] = row[m]
    return start, pi, pj


@kernel
def reverse_index(n, pj):
    """For each particle j, the pairs p with pj[p] == j in increasing p (CSR: rstart, rpair)."""
    rstart = np.zeros(n + 1, dtype=np.int64)
    for p in range(pj.shape[0]):
        rstart[pj[p] + 1] += 1
    for j in range(n):
        rstart[j + 1] += rstart[j]
    fill = rstart[:-1].copy()
    rpair = np.empty(pj.shape[0], dtype=np.int64)
    for p in range(pj.shape[0]):
        j = pj[p]
        rpair[fill[j]] = p
        fill[j] += 1
    return rstart, rpair


@parallel_kernel
def transfer_history(order, start, pj, old_start, old_pj, old_hist):
    """Tangential springs of the new pairs, copied from the old list (zero for new pairs).

    ``order`` maps new particle indices to old ones.  A pair whose index order flipped gets
    the spring with its sign flipped (the spring is the first body's displacement).
    Returns (hist, lost): lost counts old pairs with a non-zero spring not found in the new list.
    """
    n = order.shape[0]
    npair = pj.shape[0]
    hist = np.zeros((3, npair))
    found = np.zeros(old_pj.shape[0], dtype=np.uint8)
    for a in prange(n):
        oa = order[a]
        for p in range(start[a], start[a + 1]):
            ob = order[pj[p]]
            i, j, sign = oa, ob, 1.0
            if ob < oa:
                i, j, sign = ob, oa, -1.0
            for q in range(old_start[i], old_start[i + 1]):
                if old_pj[q] == j:
                    hist[0, p] = sign * old_hist[0, q]
                    hist[1, p] = sign * old_hist[1, q]
                    hist[2, p] = sign * old_hist[2, q]
                    found[q] = 1
                    break
    lost = 0
    for q in range(old_pj.shape[0]):
        if found[q] == 0 and (old_hist[0, q] != 0.0 or old_hist[1, q] != 0.0 or old_hist[2, q] != 0.0):
            lost += 1
    return hist, lost


@kernel
def permute_columns(a, order):
    """Reorder the columns (particles) of a 2-D array in place: a[:, k] <- a[:, order[k]]."""
    tmp = a.copy()
    for d in range(a.shape[0]):
        for k in range(order.shape[0]):
            a[d, k] = tmp[d, order[k]]


@parallel_kernel
def wall_neighbours(pos, rad, skin, wtype, wpar, order, old_wstart, old_wslot, old_wsp):
    """Wall slots each particle can touch before the next rebuild (CSR, slots increasing),
    with the wall springs of the old list carried over.

    A slot is listed when the sphere's overlap with it exceeds -skin/2 (with a margin of 1e-6
    of that).  The opposite rim point is judged by the orifice plate's own gap (a distance to
    the plate, which the rim point belongs to).  ``order[k]`` is the old index of the particle
    now at k; old_wstart/old_wslot/old_wsp (3, Q_old) its old list and springs [m].  Returns
    (wstart, wslot, wsp, wdel, lost): the springs (3, Q) and zeroed overlaps (Q,) [m] of the
    listed slots, and the count of old slots with a non-zero spring that are not listed again.
    """
    n = pos.shape[1]
    nslot = wtype.shape[0]
    reach = 0.5 * skin * (1.0 + 1e-6)
    near = np.zeros((nslot, n), dtype=np.uint8)
    counts = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        c = 0
        for w in range(nslot):
            t = wtype[w]
            if t == RIM_FAR_POINT:
                t = ORIFICE_PLATE
            delta = wall_contact(t, wpar[w], pos[0, i], pos[1, i], pos[2, i], rad[i])[0]
            if delta > -reach:
                near[w, i] = 1
                c += 1
        counts[i] = c
    wstart = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        wstart[i + 1] = wstart[i] + counts[i]
    wslot = np.empty(wstart[n], dtype=np.int64)
    wsp = np.zeros((3, wstart[n]))
    wdel = np.zeros(wstart[n])
    lost_of = np.zeros(n, dtype=np.int64)
    for i in prange(n):
        q = wstart[i]
        for w in range(nslot):
            if near[w, i]:
                wslot[q] = w
                q += 1
        o = order[i]
        for q_old in range(old_wstart[o], old_wstart[o + 1]):
            sx = old_wsp[0, q_old]
            sy = old_wsp[1, q_old]
            sz = old_wsp[2, q_old]
            if sx == 0.0 and sy == 0.0 and sz == 0.0:
                continue
            w = old_wslot[q_old]
            if near[w, i] == 0:
                lost_of[i] += 1
                continue
            for q in range(wstart[i], wstart[i + 1]):
                if wslot[q] == w:
                    wsp[0, q] = sx
                    wsp[1, q] = sy
                    wsp[2, q] = sz
    return wstart, wslot, wsp, wdel, lost_of.sum()


@kernel
def slot_particles(wstart):
    """The particle of each listed wall slot (Q,), from the wall list's CSR offsets (N + 1)."""
    wpart = np.empty(wstart[-1], dtype=np.int64)
    for i in range(wstart.shape[0] - 1):
        for q in range(wstart[i], wstart[i + 1]):
            wpart[q] = i
    return wpart


@kernel
def rebuild(order_cell_size, skin, pos, vel, omg, frc, trq, scal, ids, wtype, wpar,
            xref, old_start, old_pj, old_hist, old_wstart, old_wslot, old_wsp):
    """Sort the particles by cell, reorder every per-particle array in place, build the lists.

    scal: (K, N) per-particle scalars; old_*: the pair and wall lists and springs of the
    previous build (in the old order); xref receives the positions at this build.
    Returns (start, pi, pj, rstart, rpair, hist, wstart, wslot, wsp, wdel, lost).
    """
    order, cell_start, cell_of, nx, ny, nz = sort_by_cell(pos, order_cell_size)
    for a in (pos, vel, omg, frc, trq, scal):
        permute_columns(a, order)
    tmp = ids.copy()
    for k in range(order.shape[0]):
        ids[k] = tmp[order[k]]
    xref[:, :] = pos
    start, pi, pj = build_pairs(pos, scal[0], skin, cell_start, cell_of, nx, ny, nz)
    rstart, rpair = reverse_index(pos.shape[1], pj)
    hist, lost = transfer_history(order, start, pj, old_start, old_pj, old_hist)
    wstart, wslot, wsp, wdel, wall_lost = wall_neighbours(pos, scal[0], skin, wtype, wpar, order,
                                                          old_wstart, old_wslot, old_wsp)
    return start, pi, pj, rstart, rpair, hist, wstart, wslot, wsp, wdel, lost + wall_lost
