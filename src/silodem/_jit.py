"""Numba compilation settings shared by every kernel of the engine.

* ``cache=True``: kernels are compiled once per machine and reused by every later process
  (a Snakemake job does not recompile).
* ``error_model="numpy"``: float division follows IEEE (no Python zero-division check), which
  lets LLVM vectorise the pair loops.
* no ``fastmath``: without reassociation or FMA contraction the vectorised and the scalar paths
  of a loop round identically, so results do not depend on how ``prange`` splits a loop over
  threads (bitwise thread-count independence).
"""
import hashlib
import pathlib

from numba import njit

_KERNEL_MODULES = ("_jit.py", "contact.py", "walls.py", "forces.py", "neighbours.py", "integrator.py")


def _drop_stale_cache() -> None:
    """Numba keys a cached kernel on its own file only, so a kernel that calls a changed
    function from another module would load stale machine code.  Keep a digest of all kernel
    sources next to the cache and delete the package's cache files when it changes."""
    here = pathlib.Path(__file__).resolve().parent
    digest = hashlib.sha256(b"".join((here / m).read_bytes() for m in _KERNEL_MODULES)).hexdigest()
    cache = here / "__pycache__"
    stamp = cache / "silodem-kernels.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return
        cache.mkdir(exist_ok=True)
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink()
        stamp.write_text(digest)
    except OSError:        # read-only install: numba then caches in its user directory
        pass


_drop_stale_cache()

_OPTIONS = dict(cache=True, error_model="numpy", nogil=True)


def kernel(fn):
    """Compile ``fn`` as a serial numba kernel with the engine's settings."""
    return njit(**_OPTIONS)(fn)


def inline_kernel(fn):
    """Compile ``fn`` as a serial kernel that numba inlines into its callers (needed for
    LLVM to vectorise a loop that calls it)."""
    return njit(inline="always", **_OPTIONS)(fn)


def parallel_kernel(fn):
    """Compile ``fn`` as a numba kernel whose ``prange`` loops run on numba's thread pool."""
    return njit(parallel=True, **_OPTIONS)(fn)
