"""The silo that the fill and the discharge share: the species labels, the free surface of
the settled fill, the bulk probe slab and the blow-up check.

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

import numpy as np

from .system import System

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
