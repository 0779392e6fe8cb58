"""Random placement of spheres without overlap (filling and reinsertion), numba kernels fed
with candidate positions drawn by the caller's numpy Generator (so results follow the seed)."""
import numpy as np

from ._jit import kernel


@kernel
def insert_sequential(radii, candidates, lo, cell, dims, placed, n_done, head, nxt, next_cand):
    """Place spheres n_done, n_done+1, ... at the first candidates that overlap nothing placed.

    radii (N,) [m]; candidates (K, 3) [m], tried from next_cand on; placed (N, 3) receives the
    centres; head/nxt: linked lists of a cell grid (origin lo, cell size ``cell`` >= the largest
    diameter, dims cells).  Returns (n_done, next_cand) when the spheres or candidates run out.
    """
    n = radii.shape[0]
    nx, ny, nz = dims[0], dims[1], dims[2]
    while n_done < n and next_cand < candidates.shape[0]:
        x, y, z = candidates[next_cand, 0], candidates[next_cand, 1], candidates[next_cand, 2]
        next_cand += 1
        r = radii[n_done]
        cx = min(max(int((x - lo[0]) / cell), 0), nx - 1)
        cy = min(max(int((y - lo[1]) / cell), 0), ny - 1)
        cz = min(max(int((z - lo[2]) / cell), 0), nz - 1)
        free = True
        for dz in range(-1, 2):
            for dy in range(-1, 2):
                for dx in range(-1, 2):
                    ax, ay, az = cx + dx, cy + dy, cz + dz
                    if ax < 0 or ay < 0 or az < 0 or ax >= nx or ay >= ny or az >= nz:
                        continue
                    j = head[ax + nx * (ay + ny * az)]
                    while j >= 0:
                        ddx = placed[j, 0] - x
                        ddy = placed[j, 1] - y
                        ddz = placed[j, 2] - z
                        s = r + radii[j]
                        if ddx * ddx + ddy * ddy + ddz * ddz < s * s:
                            free = False
                            break
                        j = nxt[j]
                    if not free:
                        break
                if not free:
                    break
            if not free:
                break
        if free:
            placed[n_done, 0] = x
            placed[n_done, 1] = y
            placed[n_done, 2] = z
            c = cx + nx * (cy + ny * cz)
            nxt[n_done] = head[c]
            head[c] = n_done
            n_done += 1
    return n_done, next_cand


def random_fill(radii, silo_radius, z_top, rng, z_bottom=0.0, batch=20000):
    """Centres (N, 3) [m] of spheres placed one by one at uniformly random, non-overlapping
    positions inside the cylinder of radius ``silo_radius`` between z_bottom and z_top [m]."""
    radii = np.asarray(radii, dtype=np.float64)
    rmax = float(radii.max())
    rin = silo_radius - rmax
    lo = np.array([-silo_radius, -silo_radius, z_bottom])
    cell = 2.0 * rmax
    dims = np.maximum(1, np.ceil((np.array([silo_radius, silo_radius, z_top]) - lo) / cell).astype(np.int64))
    head = np.full(int(np.prod(dims)), -1, dtype=np.int64)
    nxt = np.full(radii.size, -1, dtype=np.int64)
    placed = np.zeros((radii.size, 3))
    n_done, tries = 0, 0
    while n_done < radii.size:
        rho = rin * np.sqrt(rng.random(batch))
        phi = 2 * np.pi * rng.random(batch)
        z = rng.uniform(z_bottom + rmax, z_top - rmax, batch)
        cand = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])
        n_done, _ = insert_sequential(radii, cand, lo, cell, dims, placed, n_done, head, nxt, 0)
        tries += batch
        if tries > 500 * radii.size + 10 * batch:
            raise RuntimeError(f"could place only {n_done} of {radii.size} spheres without overlap "
                               f"below z = {z_top} m; the insertion volume is too small")
    return placed


@kernel
def first_free_candidate(pos, rad, candidates, r_new):
    """Index of the first candidate centre (K, 3) where a sphere of radius r_new overlaps none
    of the spheres (pos (3, N), rad (N,)), or -1."""
    for k in range(candidates.shape[0]):
        x, y, z = candidates[k, 0], candidates[k, 1], candidates[k, 2]
        ok = True
        for j in range(pos.shape[1]):
            dx = pos[0, j] - x
            dy = pos[1, j] - y
            dz = pos[2, j] - z
            s = r_new + rad[j]
            if dx * dx + dy * dy + dz * dz < s * s:
                ok = False
                break
        if ok:
            return k
    return -1
