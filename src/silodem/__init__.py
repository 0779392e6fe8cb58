"""silodem: a numba discrete-element engine for silo discharge of binary granular mixtures.

Reproduces the simulations of M. Madrid, K. Asencio, D. Maza, Phys. Rev. E 96, 022904 (2017).
SI units throughout.  Public API: System, ContactParams, PAPER_CONTACT, Plane, Cylinder,
OrificePlate, contact_time, set_threads.
"""
import os as _os

import numba as _numba

if "NUMBA_THREADING_LAYER" not in _os.environ and "NUMBA_THREADING_LAYER_PRIORITY" not in _os.environ:
    # OpenMP launches a parallel region in microseconds; numba's TBB and workqueue layers take
    # hundreds of microseconds per region here, which dominates small and medium systems.
    _numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]
# Start numba's thread pool now: a cached serial kernel that calls a parallel one (the neighbour
# rebuild, the time loop) does not start it when loaded from the cache (numba bug
# github.com/numba/numba/issues/9938), and its first parallel region would crash the process.
_numba.get_num_threads()

from .params import MAX_DT_FRACTION, PAPER_CONTACT, ContactParams, contact_time
from .system import EVENT_FIELDS, System, set_threads
from .walls import Cylinder, OrificePlate, Plane

__version__ = "0.1.0"

#: Bumped by every change that alters simulation results or the run file's content (7: run
#: files carry case, chi_f, R, seed, radii, density as plain attributes); the workflow reruns simulations
#: whose recorded results version differs (Snakemake does not track imported code).
RESULTS_VERSION = 7

__all__ = ["System", "ContactParams", "PAPER_CONTACT", "Plane", "Cylinder", "OrificePlate",
           "contact_time", "set_threads", "MAX_DT_FRACTION", "EVENT_FIELDS", "RESULTS_VERSION",
           "__version__"]
