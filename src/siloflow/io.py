"""Writing the analysis products atomically, each with the provenance of its inputs."""
from __future__ import annotations

import json

import pandas as pd

from silodem.checkpoint import write_atomic
from silodem.provenance import provenance


def read_datasets(paths) -> dict:
    """{case: Dataset} of case dataset files (loaded into memory, files closed)."""
    import xarray as xr
    out = {}
    for path in paths:
        with xr.open_dataset(path) as ds:
            out[ds.attrs["case"]] = ds.load()
    return out


def write_netcdf(ds, path) -> None:
    write_atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"), suffix=".nc.tmp")


def _write_text(path, text: str) -> None:
    with open(path, "w") as f:
        f.write(text)


def _runs(datasets) -> list:
    return [run for ds in datasets.values() for run in json.loads(ds.attrs["runs"])]


def write_constants(constants: dict, per_run: pd.DataFrame, json_path, csv_path, per_run_path, datasets) -> None:
    """constants.json (constants + provenance of the analysis and of every run), a CSV table
    for people (name, value, error, n_runs, published, units, description), per-run CSV."""
    runs = [{k: v for k, v in r.items() if k != "spec_yaml"} for r in _runs(datasets)]
    doc = {"constants": constants, "provenance": provenance(), "runs": runs}
    write_atomic(json_path, lambda tmp: _write_text(tmp, json.dumps(doc, indent=1, default=float)))
    table = pd.DataFrame([{"name": k, **v} for k, v in constants.items()])
    write_atomic(csv_path, lambda tmp: table.to_csv(tmp, index=False))
    write_atomic(per_run_path, lambda tmp: per_run.to_csv(tmp, index=False))
