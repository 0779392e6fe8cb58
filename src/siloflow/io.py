"""Reading and writing the analysis products: atomic, each with the provenance of its inputs
(silodem.provenance)."""
from __future__ import annotations

import json

import pandas as pd

from silodem.provenance import provenance, write_csv_atomic, write_text_atomic

#: Columns of constants.csv, in order (siloflow.constants module doc).
CONSTANT_COLUMNS = ("name", "quantity", "case", "chi_f", "R", "value", "error", "n_runs", "published", "units",
                    "description")


def read_datasets(paths) -> dict:
    """{case: Dataset} of case dataset files (loaded into memory, files closed)."""
    import xarray as xr
    out = {}
    for path in paths:
        with xr.open_dataset(path) as ds:
            out[ds.attrs["case"]] = ds.load()
    return out


def read_netcdf(path):
    """One netCDF file as an xarray Dataset (loaded into memory, file closed)."""
    import xarray as xr
    with xr.open_dataset(path) as ds:
        return ds.load()


def provenance_lines(path) -> dict:
    """The '# key: value' provenance lines on top of a CSV table written by write_csv_atomic."""
    head = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("# "):
                break
            key, _, value = line[2:].partition(": ")
            head[key] = value.strip()
    return head


def read_table(path) -> pd.DataFrame:
    """A CSV table written by write_csv_atomic (provenance lines '# ...' skipped)."""
    return pd.read_csv(path, comment="#")


def read_constants(path) -> dict:
    """The constants of a constants.json file ({name: constant})."""
    with open(path) as f:
        return json.load(f)["constants"]


def _runs(datasets) -> list:
    return [run for ds in datasets.values() for run in json.loads(ds.attrs["runs"])]


def write_constants(constants: dict, per_run: pd.DataFrame, json_path, csv_path, per_run_path, datasets,
                    config=None) -> None:
    """constants.json (constants + provenance of the analysis, ``config``, and of every run), a
    CSV table for people (CONSTANT_COLUMNS) and the per-run CSV, both with provenance lines."""
    runs = [{k: v for k, v in r.items() if k != "spec_yaml"} for r in _runs(datasets)]
    doc = {"constants": constants, "provenance": provenance(config), "runs": runs}
    write_text_atomic(json_path, json.dumps(doc, indent=1, default=float))
    table = pd.DataFrame([{"name": k, **v} for k, v in constants.items()], columns=list(CONSTANT_COLUMNS))
    write_csv_atomic(table, csv_path, config)
    write_csv_atomic(per_run, per_run_path, config)

