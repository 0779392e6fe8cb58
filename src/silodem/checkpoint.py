"""Fills and checkpoints (format: silodem.state), written atomically (silodem.provenance).

Fills and checkpoints hold data only (no pickles): loading one shared by somebody else runs
no code.
"""
from __future__ import annotations

import pathlib

from . import state
from .provenance import write_atomic


class StateFileError(ValueError):
    """A fill or checkpoint file that cannot be used here (unreadable, other kind, other spec)."""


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
    advice = ("delete it or start afresh with --fresh" if kind.endswith("checkpoint")
              else "make one for this spec with 'silodem fill'")
    try:
        header, obj = state.load(path)
    except state.StateFormatError as exc:
        raise StateFileError(f"{path} is not a usable silodem {kind} file: {exc}; {advice}") from None
    if header.get("kind") != kind:
        raise StateFileError(f"{path} is a silodem {header.get('kind')} file, not a {kind} file; "
                             f"expected one written by 'silodem {'fill' if kind.startswith('fill') else 'run'}'")
    if digest is not None and header["digest"] != digest:
        raise StateFileError(f"{path} was made from a different run spec; {advice}")
    return obj
