"""Snakemake adapter: per-run table -> the effective-size comparison (table, constants, figure)."""
import json
import logging

from siloflow.jobs import logged
from silodem.provenance import provenance, write_csv_atomic, write_text_atomic
from siloflow import effective_size
from siloflow.datasets import grain_radii
from siloflow.io import read_datasets, read_table

with logged(snakemake.log[0]) as log:
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s")
    radii = {case: grain_radii(ds) for case, ds in read_datasets(snakemake.input.datasets).items()}
    table = effective_size.compare(read_table(snakemake.input.per_run), radii, n_boot=snakemake.params.n_boot)
    logging.info("\n%s", table.to_string())
    config = dict(snakemake.params)
    write_csv_atomic(table, snakemake.output.table, config)
    doc = {"constants": effective_size.to_constants(table), "provenance": provenance(config)}
    write_text_atomic(snakemake.output.constants, json.dumps(doc, indent=1, default=float))
    effective_size.figure(snakemake.output.pdf, table)
