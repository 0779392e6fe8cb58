"""The state file format of fills and checkpoints: data only, nothing that runs code on load.

A state file is one ``.npz`` archive (numpy, read with ``allow_pickle=False``): every array of
the saved object tree under its attribute path (``state.sim._pos``), plus ``HEADER``, a JSON
document (UTF-8 bytes as a uint8 array) holding the format name and version, the file's kind,
its spec digest and the tree: Python scalars (int, float, bool, str, None), lists, tuples and
dicts with string keys, numpy arrays and scalars, numpy random Generators (their bit
generator's state), the protocol classes in ``CLASSES`` (their ``vars()``, recursively) and
the frozen dataclasses in ``DATACLASSES``.  Anything else, or one object reached twice (a
shared reference the format would split), fails at save time naming its attribute path and
type, so a new attribute of an unsupported type is caught by the tests, not dropped.

``VERSION`` is bumped whenever the saved layout of a class changes; a file of an older version
in ``READABLE`` is upgraded on load by its classes' ``_upgrade(version)``, called once their
vars are set.
"""
from __future__ import annotations

import importlib
import io
import json
import zipfile

import numpy as np

FORMAT = "silodem-state"
#: The layout this silodem writes.  1: a System's wall springs and overlaps per wall slot and
#: grain (``_whist`` (S, 3, N), ``_wdel`` (S, N)) in files written before they were kept per
#: listed slot; a Fill without ``insert_packing_fraction`` and a Discharge without
#: ``crossings_outside_orifice`` and ``fill_insert_packing_fraction`` in files written before
#: those were recorded.  2: every one of them as this silodem's classes hold it.
VERSION = 2
#: The versions this silodem reads (older ones upgraded on load).
READABLE = (1, 2)
HEADER = "HEADER"

#: Classes saved as their vars() and restored without calling __init__ (module, name).
CLASSES = {"System": "silodem.system", "Fill": "silodem.filling", "Discharge": "silodem.discharge",
           "Pour": "silodem.filling"}
#: Frozen dataclasses saved the same way (module, name).
DATACLASSES = {"ContactParams": "silodem.params", "Plane": "silodem.walls", "Cylinder": "silodem.walls",
               "OrificePlate": "silodem.walls", "RunSpec": "silodem.spec"}
BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


class StateFormatError(ValueError):
    """A state file that is not readable as this format (truncated, foreign, other version)."""


class UnsupportedStateError(TypeError):
    """An object tree holding a value the state format cannot store."""


def _class_of(obj):
    name = type(obj).__name__
    for table, kind in ((CLASSES, "object"), (DATACLASSES, "dataclass")):
        if name in table and type(obj).__module__ == table[name]:
            return kind, name
    return None, name


class _Encoder:
    def __init__(self):
        self.arrays = {}
        self.seen = {}

    def _once(self, obj, path):
        """Refuse a mutable object reached by two paths (restoring would make two copies)."""
        first = self.seen.setdefault(id(obj), (path, obj))[0]
        if first != path:
            raise UnsupportedStateError(f"{path} is the same {type(obj).__name__} object as {first}: "
                                        "the state format does not keep shared references")

    def encode(self, obj, path):
        if obj is None or type(obj) in (bool, int, float, str):
            return obj
        if isinstance(obj, (np.ndarray, np.generic)):
            a = np.asarray(obj)
            if a.dtype.hasobject or a.dtype.kind not in "biufcSUM?m":
                raise UnsupportedStateError(f"{path}: numpy array of dtype {a.dtype} cannot be stored "
                                            "(numeric, boolean, string and datetime dtypes only)")
            if isinstance(obj, np.ndarray):
                self._once(obj, path)
            if path in self.arrays:
                raise UnsupportedStateError(f"{path}: two arrays would be stored under this name "
                                            "(a dict key holding '.' or '[')")
            self.arrays[path] = a
            return {"array": path, "scalar": isinstance(obj, np.generic)}
        if type(obj) in (list, tuple):
            if type(obj) is list:
                self._once(obj, path)
            items = [self.encode(x, f"{path}[{k}]") for k, x in enumerate(obj)]
            return {type(obj).__name__: items}
        if type(obj) is dict:
            self._once(obj, path)
            bad = [k for k in obj if not isinstance(k, str)]
            if bad:
                raise UnsupportedStateError(f"{path}: dict key {bad[0]!r} of type {type(bad[0]).__name__} "
                                            "cannot be stored (string keys only)")
            return {"dict": {k: self.encode(v, f"{path}.{k}") for k, v in obj.items()}}
        if isinstance(obj, np.random.Generator):
            self._once(obj, path)
            bg = obj.bit_generator
            if type(bg).__name__ not in BIT_GENERATORS:
                raise UnsupportedStateError(f"{path}: bit generator {type(bg).__name__} cannot be stored; "
                                            f"allowed: {', '.join(BIT_GENERATORS)}")
            return {"generator": type(bg).__name__, "state": self.encode(bg.state, f"{path}.bit_generator.state")}
        kind, name = _class_of(obj)
        if kind is None:
            raise UnsupportedStateError(
                f"{path}: {type(obj).__module__}.{name} cannot be stored in a state file; allowed: None, "
                "bool, int, float, str, list, tuple, dict, numpy arrays and scalars, numpy Generator, "
                f"{', '.join(sorted({**CLASSES, **DATACLASSES}))}")
        if kind == "object":
            self._once(obj, path)
        return {kind: name, "vars": {k: self.encode(v, f"{path}.{k}") for k, v in vars(obj).items()}}


def _decode(node, arrays, version):
    if node is None or isinstance(node, (bool, int, float, str)):
        return node
    if "array" in node:
        a = arrays[node["array"]]
        return a[()] if node["scalar"] else a
    if "list" in node:
        return [_decode(x, arrays, version) for x in node["list"]]
    if "tuple" in node:
        return tuple(_decode(x, arrays, version) for x in node["tuple"])
    if "dict" in node:
        return {k: _decode(v, arrays, version) for k, v in node["dict"].items()}
    if "generator" in node:
        if node["generator"] not in BIT_GENERATORS:
            raise StateFormatError(f"unknown bit generator {node['generator']!r}")
        gen = np.random.Generator(getattr(np.random, node["generator"])())
        gen.bit_generator.state = _decode(node["state"], arrays, version)
        return gen
    for key, table in (("object", CLASSES), ("dataclass", DATACLASSES)):
        if key in node:
            name = node[key]
            if name not in table:
                raise StateFormatError(f"unknown class {name!r}")
            cls = getattr(importlib.import_module(table[name]), name)
            obj = object.__new__(cls)
            obj.__dict__.update({k: _decode(v, arrays, version) for k, v in node["vars"].items()})
            if version < VERSION and hasattr(cls, "_upgrade"):
                obj._upgrade(version)
            return obj
    raise StateFormatError(f"unknown node {sorted(node)}")


def dump(fileobj, kind: str, digest: str, obj, version: int = VERSION) -> None:
    """Write ``obj`` (the tree rooted at path ``state``) to the open binary file ``fileobj``;
    ``version``: the format version the header states (an older one only to test upgrades)."""
    enc = _Encoder()
    tree = enc.encode(obj, "state")
    header = json.dumps({"format": FORMAT, "version": version, "kind": kind, "digest": digest, "tree": tree})
    arrays = {HEADER: np.frombuffer(header.encode(), dtype=np.uint8), **enc.arrays}
    np.savez(fileobj, allow_pickle=False, **arrays)


def load(path) -> tuple[dict, object]:
    """(header without the tree, restored object) of the state file ``path``; raises
    StateFormatError for a file that is not a complete state file of this version."""
    if not zipfile.is_zipfile(path):
        raise StateFormatError("not a silodem state file (not an npz archive: truncated, or another kind of file)")
    try:
        with np.load(path, allow_pickle=False) as npz:
            if HEADER not in npz.files:
                raise StateFormatError("not a silodem state file (no header)")
            header = json.loads(bytes(npz[HEADER]).decode())
            if not isinstance(header, dict) or header.get("format") != FORMAT:
                raise StateFormatError("not a silodem state file (no header)")
            if header.get("version") not in READABLE:
                raise StateFormatError(f"state format version {header.get('version')!r}; this silodem "
                                       f"reads versions {READABLE[0]} to {READABLE[-1]}")
            arrays = {name: npz[name] for name in npz.files if name != HEADER}
    except StateFormatError:
        raise
    except Exception as exc:
        # any failure to read the archive is a damaged file: zipfile raises BadZipFile (a CRC
        # error), numpy's parser of a member's header SyntaxError, tokenize.TokenError or
        # ValueError, depending on the bytes that were overwritten
        raise StateFormatError(f"not a complete silodem state file ({type(exc).__name__}: {exc})") from None
    try:
        tree = header.pop("tree")
        return header, _decode(tree, arrays, header["version"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StateFormatError(f"not a complete silodem state file ({type(exc).__name__}: {exc})") from None


def to_bytes(kind: str, digest: str, obj) -> bytes:
    """The state file of ``obj`` as bytes (for tests and comparisons)."""
    buf = io.BytesIO()
    dump(buf, kind, digest, obj)
    return buf.getvalue()
