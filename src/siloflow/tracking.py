"""What Snakemake records of a job as its parameters, its rerun trigger, and what reaches the
job beside them unrecorded.

Snakemake reruns a job whose recorded parameters changed, and it records only parameters of
plain data (strings, numbers, lists, dicts, ...): one of another type reaches the job's script
but is neither recorded nor compared.  A fill or run rule therefore passes the job's whole spec
as ``Untracked`` and records ``fill_result_spec`` or ``run_result_spec``: the values its result
depends on (``RunSpec.fill_values``, ``RunSpec.result_values``; validated, defaults filled in,
keys sorted).  A setting that moves no result (``silodem.spec.NON_RESULT_SECTIONS``: the
checkpoint interval) then reruns nothing, and a fill reruns only when its own values change,
not for a new orifice or new discharge rules."""
from __future__ import annotations

import json
from collections.abc import Mapping

from silodem.spec import load_spec


class Untracked(Mapping):
    """A read-only mapping passed to a job as a rule parameter, which Snakemake does not record
    among the job's parameters; ``dict(untracked)`` gives back the mapping (a copy of its top
    level)."""

    def __init__(self, data: Mapping):
        self._data = dict(data)

    def __getitem__(self, key):
        return self._data[key]

    def __iter__(self):
        return iter(self._data)

    def __len__(self):
        return len(self._data)

    def __repr__(self):
        return f"Untracked({self._data!r})"


def _sorted(values: dict) -> dict:
    """``values`` with every mapping's keys in sorted order (tuples as lists), so that equal
    values always have one text."""
    return json.loads(json.dumps(values, sort_keys=True))


def fill_result_spec(spec: Mapping) -> dict:
    """The values of the run spec ``spec`` its settled fill depends on (RunSpec.fill_values)."""
    return _sorted(load_spec(spec).fill_values())


def run_result_spec(spec: Mapping) -> dict:
    """The values of the run spec ``spec`` its run's results depend on (RunSpec.result_values)."""
    return _sorted(load_spec(spec).result_values())
