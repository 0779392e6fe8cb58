"""The kernel cache shared by processes that compile at the same time (silodem._jit)."""
import multiprocessing
import subprocess
import sys

from silodem import _jit

PROCESSES = 6
KEYS_EACH = 15


def _save_keys(cache_path, writer):
    cache_file = _jit._LockedCacheFile(cache_path=cache_path, filename_base="kernel", source_stamp="stamp")
    for k in range(KEYS_EACH):
        cache_file.save(("sig", writer, k), f"code of {writer}/{k}")


def test_processes_saving_at_once_keep_every_specialisation_with_its_own_code(tmp_path):
    """Six processes save fifteen specialisations each into one kernel's cache at the same
    time; afterwards every one of the 90 loads back, each with its own data (without the lock
    two savers pick the same data file number and one's index points at the other's code)."""
    ctx = multiprocessing.get_context("fork")
    start = ctx.Barrier(PROCESSES)

    def writer(w):
        start.wait()
        _save_keys(str(tmp_path), w)

    procs = [ctx.Process(target=writer, args=(w,)) for w in range(PROCESSES)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
        assert p.exitcode == 0
    cache_file = _jit._LockedCacheFile(cache_path=str(tmp_path), filename_base="kernel", source_stamp="stamp")
    loaded = {(w, k): cache_file.load(("sig", w, k)) for w in range(PROCESSES) for k in range(KEYS_EACH)}
    wrong = {key: got for key, got in loaded.items() if got != f"code of {key[0]}/{key[1]}"}
    assert not wrong, f"{len(wrong)} of {len(loaded)} specialisations lost or load another's code"


def test_engine_kernels_save_under_the_lock():
    """Every kernel the engine compiles saves through the locked cache file."""
    from silodem import contact, forces, integrator, neighbours, walls
    import numba
    dispatchers = [obj for mod in (contact, forces, integrator, neighbours, walls) for obj in vars(mod).values()
                   if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.__module__.startswith("silodem")]
    assert len(dispatchers) > 10
    assert all(type(d._cache._cache_file) is _jit._LockedCacheFile for d in dispatchers)



def test_importing_silodem_starts_the_thread_pool():
    """A fresh process has numba's thread pool running (its OpenMP layer) once silodem is
    imported, before any kernel runs: a cached serial kernel that calls a parallel one (the
    neighbour rebuild) does not start it when loaded from the cache, and the process would
    crash at its first parallel region unless something else had (numba bug
    github.com/numba/numba/issues/9938; the end-to-end tier's fixtures run such kernels, from
    the fast tier's cache, without setting a thread count)."""
    code = "import silodem, numba; print(numba.threading_layer())"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["omp"]
