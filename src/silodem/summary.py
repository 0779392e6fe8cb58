"""Flow rate from a crossing log: the slope of crossed mass against time, with block errors."""
from __future__ import annotations

import math

import numpy as np


def flow_rate(t, mass, t_start, t_end, blocks=5):
    """Mass flow rate W [kg/s] over [t_start, t_end] and its standard error.

    t, mass: crossing times [s] and masses [kg] (downward crossings).  W = crossed mass / T;
    the error is the standard error of the mean of ``blocks`` equal sub-windows (>= 2), each
    W_b = mass in block / block length.  Returns (W, error, W_blocks).
    """
    t = np.asarray(t, dtype=float)
    mass = np.asarray(mass, dtype=float)
    if not (t_end > t_start):
        raise ValueError(f"empty steady window [{t_start}, {t_end}] s")
    if blocks < 2:
        raise ValueError(f"blocks={blocks}: need at least 2 for an error")
    edges = np.linspace(t_start, t_end, blocks + 1)
    sel = (t >= t_start) & (t < t_end)
    per_block = np.histogram(t[sel], bins=edges, weights=mass[sel])[0] / np.diff(edges)
    w = float(mass[sel].sum() / (t_end - t_start))
    err = float(per_block.std(ddof=1) / math.sqrt(blocks))
    return w, err, per_block
