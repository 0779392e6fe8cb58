"""Numba compilation settings shared by every kernel of the engine.

* ``cache=True``: kernels are compiled once per machine and reused by every later process
  (a Snakemake job does not recompile).
* ``error_model="numpy"``: float division follows IEEE (no Python zero-division check), which
  lets LLVM vectorise the pair loops.
* no ``fastmath``: without reassociation or FMA contraction the vectorised and the scalar paths
  of a loop round identically, so results do not depend on how ``prange`` splits a loop over
  threads (bitwise thread-count independence).

Numba keys a cached kernel on its own source file only, so a kernel that calls (or inlines) a
changed function from another module would load stale machine code.  The cache therefore lives
in a folder named after a digest of all kernel sources: code that differs in any kernel module
never shares a cache, even between processes running at the same time (a Snakemake run going
on while the code is edited or upgraded).  Folders of other digests are removed once unused
for an hour.  ``SILODEM_KERNEL_CACHE`` names another parent folder for it.

Processes that compile kernels at the same time share one cache safely: numba numbers a
kernel's cached specialisations in the order they are saved (it reads the kernel's index,
picks the next free number, rewrites the index), so two processes saving different
specialisations at once could leave one's index beside the other's machine code, and a later
process would run the wrong code.  Every save therefore holds an exclusive lock on the cache
folder (``fcntl.flock``; where the platform has none, as on Windows, saves are not locked).
"""
import hashlib
import os
import pathlib
import shutil
import time

import numba
from numba import njit
from numba.core.caching import IndexDataCacheFile

try:
    import fcntl
except ImportError:            # Windows
    fcntl = None

_KERNEL_MODULES = ("_jit.py", "contact.py", "walls.py", "forces.py", "neighbours.py", "integrator.py")
_STALE_AFTER_S = 3600.0


def _writable_dir(path: pathlib.Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return True
    except OSError:
        return False


def _cache_dir() -> str:
    """The kernel cache folder for this exact set of kernel sources (created if needed)."""
    here = pathlib.Path(__file__).resolve().parent
    digest = hashlib.sha256(b"".join((here / m).read_bytes() for m in _KERNEL_MODULES)).hexdigest()
    name = f"silodem-kernels-{digest[:16]}"
    chosen = os.environ.get("SILODEM_KERNEL_CACHE")
    parents = (pathlib.Path(chosen),) if chosen else (here / "__pycache__", pathlib.Path.home() / ".cache" / "silodem")
    for parent in parents:
        if _writable_dir(parent / name):        # (this also marks the folder as in use)
            now = time.time()
            for old in parent.glob("silodem-kernels-*"):
                try:
                    if old.name != name and now - old.stat().st_mtime > _STALE_AFTER_S:
                        shutil.rmtree(old, ignore_errors=True)
                except OSError:
                    pass
            return str(parent / name)
    return ""          # nowhere writable: numba's default locations


_CACHE_DIR = _cache_dir()
_OPTIONS = dict(cache=True, error_model="numpy", nogil=True)


class _LockedCacheFile(IndexDataCacheFile):
    """numba's index-and-data file of one kernel's cache, whose save (read the index, choose
    the data file's number, rewrite the index, write the data) runs under an exclusive lock on
    the cache folder, so that processes saving at the same time do not number two
    specialisations alike."""

    def save(self, key, data):
        if fcntl is None:
            return super().save(key, data)
        with open(os.path.join(self._cache_path, ".save.lock"), "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            try:
                return super().save(key, data)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)


def _compile(fn, **options):
    """njit ``fn`` with its cache in this source digest's folder (numba reads CACHE_DIR when a
    cached function is decorated; the global setting is restored afterwards), saved under the
    cache folder's lock."""
    saved = numba.config.CACHE_DIR
    numba.config.CACHE_DIR = _CACHE_DIR
    try:
        dispatcher = njit(**_OPTIONS, **options)(fn)
    finally:
        numba.config.CACHE_DIR = saved
    dispatcher._cache._cache_file.__class__ = _LockedCacheFile
    return dispatcher


def kernel(fn):
    """Compile ``fn`` as a serial numba kernel with the engine's settings."""
    return _compile(fn)


def inline_kernel(fn):
    """Compile ``fn`` as a serial kernel that numba inlines into its callers (needed for
    LLVM to vectorise a loop that calls it)."""
    return _compile(fn, inline="always")


def parallel_kernel(fn):
    """Compile ``fn`` as a numba kernel whose ``prange`` loops run on numba's thread pool."""
    return _compile(fn, parallel=True)
