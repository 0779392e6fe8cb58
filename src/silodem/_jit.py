"""Numba compilation settings shared by every kernel of the engine.

* ``cache=True``: kernels are compiled once per machine and reused by every later process
  (a Snakemake job does not recompile).
* ``error_model="numpy"``: float division follows IEEE (no Python zero-division check), which
  lets LLVM vectorise the pair loops.
* no ``fastmath``: without reassociation or FMA contraction the vectorised and the scalar paths
  of a loop round identically, so results do not depend on how ``prange`` splits a loop over
  threads (bitwise thread-count independence).
"""
from numba import njit

_OPTIONS = dict(cache=True, error_model="numpy", nogil=True)


def kernel(fn):
    """Compile ``fn`` as a serial numba kernel with the engine's settings."""
    return njit(**_OPTIONS)(fn)


def parallel_kernel(fn):
    """Compile ``fn`` as a numba kernel whose ``prange`` loops run on numba's thread pool."""
    return njit(parallel=True, **_OPTIONS)(fn)
