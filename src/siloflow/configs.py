"""How the workflow's config files layer: config/config.yaml, then the files given with
--configfile, then --config KEY=VALUE.

A --configfile replaces every top-level block it names, whole: a campaign given there has
exactly its own cases and keys, and a ``run:`` or ``checks:`` block there is the whole block.
Top-level keys it does not name keep config/config.yaml's.  Several --configfile files merge
key by key among themselves, in order, before they replace; --config values merge key by key
into the result, last."""
from __future__ import annotations

import copy

from .campaign import merged


def layered_config(default: dict, configfiles: list[dict], command_line: dict) -> dict:
    """The workflow's config: ``default`` (config/config.yaml) with each top-level block of
    the merged ``configfiles`` (mappings, in order) replacing the default's, then
    ``command_line`` (the --config mapping) merged in."""
    given = {}
    for c in configfiles:
        given = merged(given, c or {})
    out = copy.deepcopy(default)
    out.update(copy.deepcopy(given))
    return merged(out, dict(command_line))
