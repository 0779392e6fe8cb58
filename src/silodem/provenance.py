"""Atomic writes and provenance: the one place every output file is written from.

A file is written to a temporary name in its folder and renamed, so a job killed at any moment
(or a write that fails, a full disk) leaves either the previous complete file or the new one;
files get the permissions the umask allows (0666 & ~umask), like any created file.  Tables,
JSON and netCDF files carry the provenance of what produced them (``provenance``: config,
silodem and results versions, numba, numpy, python, git revision).
"""
from __future__ import annotations

import datetime
import json
import os
import pathlib
import platform
import subprocess
import tempfile

import numba
import numpy as np


def git_revision(path=None) -> str:
    """Git revision (with '-dirty' if modified) of the checkout that tracks ``path`` (default:
    this file), or 'unknown' outside git or when ``path`` is not tracked there (a package
    copied or installed inside some other repository)."""
    path = pathlib.Path(path or __file__).resolve()

    def git(*args):
        return subprocess.run(["git", *args], cwd=path.parent, capture_output=True, text=True, timeout=10)
    try:
        if git("ls-files", "--error-unmatch", "--", path.name).returncode != 0:
            return "unknown"
        rev = git("rev-parse", "HEAD")
        if rev.returncode != 0:
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
        return rev.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


#: The revision of the code this process imported, read once at import: a file that a long
#: run writes hours later names the code that ran, not the checkout of that moment.
REVISION_AT_IMPORT = git_revision()


def provenance(config=None) -> dict:
    """What produced a result: config, silodem and results versions, numba, numpy, git
    (REVISION_AT_IMPORT)."""
    from . import RESULTS_VERSION, __version__
    return {"silodem_version": __version__, "results_version": RESULTS_VERSION,
            "git_revision": REVISION_AT_IMPORT, "numba_version": numba.__version__,
            "numpy_version": np.__version__, "python_version": platform.python_version(),
            "config": json.dumps(config or {}, sort_keys=True, default=str)}


def machine_and_date() -> dict:
    """Where and when a result was made: the machine (host, architecture, CPU count) and the
    UTC creation time, for a reduction's provenance lines beside ``provenance``."""
    return {"machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} CPUs",
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_atomic(path, writer, suffix=".tmp") -> None:
    """Call writer(temporary_path), then rename it to ``path``; no partial file survives."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    try:
        writer(tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    def write(tmp):
        with open(tmp, "w") as f:
            f.write(text)
    write_atomic(path, write)


def write_csv_atomic(table, path, config=None, extra=None) -> None:
    """Write a pandas table as CSV with '# key: value' provenance lines on top (``provenance``
    of ``config``, then ``extra``), atomically; read it back with pandas.read_csv(path,
    comment='#')."""
    def write(tmp):
        with open(tmp, "w") as f:
            for key, value in {**provenance(config), **(extra or {})}.items():
                f.write(f"# {key}: {value}\n")
            table.to_csv(f, index=False)
    write_atomic(path, write)


def write_netcdf_atomic(ds, path) -> None:
    """Write an xarray Dataset to ``path`` (netCDF4) atomically."""
    write_atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"), suffix=".nc.tmp")
