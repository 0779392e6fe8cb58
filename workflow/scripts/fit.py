"""Snakemake adapter: case datasets -> fitted constants (JSON, CSV), per-run table, profile fits."""
import logging

from siloflow.jobs import logged
from silodem.provenance import write_netcdf_atomic
from siloflow.constants import fit_all
from siloflow.io import read_datasets, write_constants

with logged(snakemake.log[0]) as log:
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s")
    datasets = read_datasets(snakemake.input.datasets)
    constants, per_run, profile_fits = fit_all(datasets)
    for name, c in constants.items():
        logging.info("%s = %s +- %s (published %s)", name, c["value"], c["error"], c["published"])
    write_constants(constants, per_run, snakemake.output.constants, snakemake.output.table, snakemake.output.per_run,
                    datasets, config=dict(snakemake.params))
    for case, path in zip(snakemake.params.cases, snakemake.output.profile_fits):
        write_netcdf_atomic(profile_fits[case], path)
