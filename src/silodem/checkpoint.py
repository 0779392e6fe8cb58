"""Atomic files: checkpoints (pickled protocol state) and settled fills.

Checkpoints and fills are this program's own binary state (pickle); load only files you made.
A file is written to a temporary name in the same folder and renamed, so a run killed at any
moment leaves either the previous complete file or the new one.
"""
from __future__ import annotations

import os
import pathlib
import pickle
import tempfile

MAGIC = "silodem-state-v1"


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
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise


def save_state(path, kind: str, digest: str, obj) -> None:
    """Pickle ``obj`` with a header (kind, spec digest) atomically to ``path``."""
    def write(tmp):
        with open(tmp, "wb") as f:
            pickle.dump({"magic": MAGIC, "kind": kind, "digest": digest, "state": obj}, f,
                        protocol=pickle.HIGHEST_PROTOCOL)
    write_atomic(path, write)


def load_state(path, kind: str, digest: str | None = None):
    """The object saved by save_state; raises ValueError if it is not a ``kind`` file or was
    made from another spec (digest)."""
    with open(path, "rb") as f:
        data = pickle.load(f)
    if not isinstance(data, dict) or data.get("magic") != MAGIC or data.get("kind") != kind:
        raise ValueError(f"{path} is not a silodem {kind} file")
    if digest is not None and data["digest"] != digest:
        raise ValueError(f"{path} was made from a different run spec; delete it or start afresh (--fresh)")
    return data["state"]
