"""Atomic files, and the fills and checkpoints stored in them (format: silodem.state).

A file is written to a temporary name in the same folder and renamed, so a run killed at any
moment (or a write that fails, a full disk) leaves either the previous complete file or the
new one.  Files get the permissions the umask allows (0666 & ~umask), like any created file.
Fills and checkpoints hold data only (no pickles): loading one shared by somebody else runs
no code.
"""
from __future__ import annotations

import os
import pathlib
import tempfile

from . import state


class StateFileError(ValueError):
    """A fill or checkpoint file that cannot be used here (unreadable, other kind, other spec)."""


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


def save_state(path, kind: str, digest: str, obj) -> None:
    """Store ``obj`` with its kind and spec digest atomically in ``path`` (silodem.state)."""
    def write(tmp):
        with open(tmp, "wb") as f:
            state.dump(f, kind, digest, obj)
    write_atomic(path, write)


def load_state(path, kind: str, digest: str | None = None):
    """The object saved by save_state; raises StateFileError if ``path`` is not a complete
    ``kind`` file of this format or was made from another spec (digest)."""
    path = pathlib.Path(path)
    if path.is_dir():
        raise StateFileError(f"{kind} file {path} is a directory")
    if not path.is_file():
        raise FileNotFoundError(f"{kind} file {path} not found")
    advice = ("delete it or start afresh with --fresh" if kind == "checkpoint"
              else "make one for this spec with 'silodem fill'")
    try:
        header, obj = state.load(path)
    except state.StateFormatError as exc:
        raise StateFileError(f"{path} is not a usable silodem {kind} file: {exc}; {advice}") from None
    if header.get("kind") != kind:
        raise StateFileError(f"{path} is a silodem {header.get('kind')} file, not a {kind} file; "
                             f"expected one written by 'silodem {'fill' if kind == 'fill' else 'run'}'")
    if digest is not None and header["digest"] != digest:
        raise StateFileError(f"{path} was made from a different run spec; {advice}")
    return obj
