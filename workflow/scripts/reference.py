"""Snakemake adapter: case datasets over several seeds -> the campaign's regression reference
(constants, per-run flow rates, per-case mean ratio; siloflow.reference), CSV with provenance."""
import datetime
import logging
import os
import platform

from silodem.cli import logged
from silodem.provenance import write_csv_atomic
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
    flows = reference.flow_rate_reference(per_run)
    tables = {"constants": reference.constant_reference(per_seed, snakemake.params.constants),
              "flow_rates": flows, "mean_ratio": reference.mean_ratio_reference(per_run, flows)}
    extra = {"machine": f"{platform.node()} {platform.machine()} {os.cpu_count()} CPUs",
             "seeds": list(snakemake.params.seeds),
             "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    for path, name in zip(snakemake.output.tables, ("constants", "flow_rates", "mean_ratio")):
        logging.info("%s\n%s", name, tables[name].to_string())
        write_csv_atomic(tables[name], path, dict(snakemake.params), extra)
