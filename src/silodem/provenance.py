"""Provenance of every output file (config, versions, git revision) and CSV tables carrying it."""
from __future__ import annotations

import json
import pathlib
import platform
import subprocess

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


def provenance(config=None) -> dict:
    """What produced a result: config, silodem and results versions, numba, numpy, git."""
    from . import RESULTS_VERSION, __version__
    return {"silodem_version": __version__, "results_version": RESULTS_VERSION,
            "git_revision": git_revision(), "numba_version": numba.__version__,
            "numpy_version": np.__version__, "python_version": platform.python_version(),
            "config": json.dumps(config or {}, sort_keys=True, default=str)}


def write_csv_atomic(table, path, config=None) -> None:
    """Write a pandas table as CSV with '# key: value' provenance lines on top, atomically
    (silodem.checkpoint.write_atomic): a killed job leaves no half file."""
    from .checkpoint import write_atomic

    def write(tmp):
        with open(tmp, "w") as f:
            for key, value in provenance(config).items():
                f.write(f"# {key}: {value}\n")
            table.to_csv(f, index=False)
    write_atomic(path, write)
