"""silodem: a numba discrete-element engine for silo discharge of binary granular mixtures.

Reproduces the simulations of M. Madrid, K. Asencio, D. Maza, Phys. Rev. E 96, 022904 (2017).
SI units throughout.  Public API: System, ContactParams, PAPER_CONTACT, Plane, Cylinder,
OrificePlate, contact_time, set_threads.
"""
from .params import MAX_DT_FRACTION, PAPER_CONTACT, ContactParams, contact_time
from .system import EVENT_FIELDS, System, set_threads
from .walls import Cylinder, OrificePlate, Plane

__version__ = "0.1.0"

#: Bumped by every change that alters simulation results; the workflow reruns simulations
#: whose recorded results version differs (Snakemake does not track imported code).
RESULTS_VERSION = 1

__all__ = ["System", "ContactParams", "PAPER_CONTACT", "Plane", "Cylinder", "OrificePlate",
           "contact_time", "set_threads", "MAX_DT_FRACTION", "EVENT_FIELDS", "RESULTS_VERSION",
           "__version__"]
