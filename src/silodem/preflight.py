"""Checks made before any work: every output path can be written, the grains fit in memory."""
from __future__ import annotations

import os
import pathlib
import tempfile

#: Peak resident memory of a run: the interpreter, numba and its kernels [bytes] ...
BASE_BYTES = 300 * 2**20
#: ... plus this per grain [bytes] (engine state and lists about 670 B, Python-side copies,
#: statistics and the neighbour list's reallocation; 160,000 grains peaked at 542 MiB).
BYTES_PER_GRAIN = 3000


class PreflightError(ValueError):
    """An output path that cannot be written, or a run too large for the memory."""


def check_writable(path, what: str) -> None:
    """Refuse an output ``path`` (described as ``what``) that cannot be written: an existing
    directory, a folder that cannot be created, or a folder where no file can be created."""
    path = pathlib.Path(path)
    if path.is_dir():
        raise PreflightError(f"{what} {path} is an existing directory: give a file name")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".probe")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise PreflightError(f"cannot write the {what} {path}: {exc.strerror or exc} "
                             f"({exc.filename or path.parent}); choose a writable path") from None


def memory_estimate(n_particles: int) -> int:
    """Estimated peak memory [bytes] of a run or fill of ``n_particles`` grains."""
    return BASE_BYTES + BYTES_PER_GRAIN * int(n_particles)


def available_memory() -> int | None:
    """Memory [bytes] this process may still use: MemAvailable, or less under a cgroup limit
    (a SLURM job's --mem); None where neither can be read."""
    avail = None
    try:
        for line in pathlib.Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                avail = int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    free = _cgroup_free()
    return free if avail is None else avail if free is None else min(avail, free)


def _cgroup_free() -> int | None:
    """Bytes left under this process's cgroup memory limit (v2 or v1), None without one."""
    try:
        entries = [line.split(":", 2) for line in pathlib.Path("/proc/self/cgroup").read_text().splitlines()]
    except OSError:
        return None
    root = pathlib.Path("/sys/fs/cgroup")
    for _, controllers, rel in entries:
        if controllers == "":
            folder, limit_name, usage_name = root / rel.lstrip("/"), "memory.max", "memory.current"
        elif "memory" in controllers.split(","):
            folder, limit_name, usage_name = (root / "memory" / rel.lstrip("/"), "memory.limit_in_bytes",
                                              "memory.usage_in_bytes")
        else:
            continue
        try:
            limit = (folder / limit_name).read_text().strip()
            if limit != "max":
                return int(limit) - int((folder / usage_name).read_text())
        except (OSError, ValueError):
            continue
    return None


def check_memory(n_particles: int) -> None:
    """Refuse a run whose estimated memory exceeds what is available, naming both."""
    need, avail = memory_estimate(n_particles), available_memory()
    if avail is not None and need > avail:
        raise PreflightError(f"'n_particles' = {n_particles} needs about {need / 2**30:,.1f} GiB "
                             f"({BYTES_PER_GRAIN} bytes per grain + {BASE_BYTES / 2**20:.0f} MiB), more than "
                             f"the {avail / 2**30:,.1f} GiB of memory available; use fewer grains")
