"""Snakemake adapter: case datasets over several seeds -> the campaign's regression reference
(constants, per-run flow rates, per-case mean ratio; siloflow.reference) and the bands'
leave-one-out false alarms, CSV with provenance."""
import logging

from siloflow.jobs import logged
from silodem.provenance import machine_and_date, write_csv_atomic
from siloflow import reference
from siloflow.constants import derive_columns, run_fits
from siloflow.io import read_datasets

with logged(snakemake.log[0]) as log:
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s")
    if not snakemake.params.constants:
        raise ValueError("config: checks.reference (dir, band_sd, constants) is not set: it names the constants "
                         "the reference holds")
    datasets = read_datasets(snakemake.input.datasets)
    per_seed = reference.seed_constants(datasets)
    per_run = derive_columns(run_fits(datasets)[0])
    tables = reference.reference_tables(per_seed, per_run, snakemake.params.constants)
    tables["leave_one_out"] = reference.leave_one_out(per_seed, per_run, snakemake.params.constants,
                                                      snakemake.params.band_sd)
    extra = {**machine_and_date(), "seeds": list(snakemake.params.seeds)}
    for name, table in tables.items():
        logging.info("%s\n%s", name, table.to_string())
        write_csv_atomic(table, getattr(snakemake.output, name), dict(snakemake.params), extra)
