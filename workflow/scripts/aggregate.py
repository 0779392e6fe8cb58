"""Snakemake adapter: all runs of one case -> the case dataset (netCDF)."""
import logging

from silodem.provenance import write_netcdf_atomic
from siloflow.jobs import logged
from siloflow.datasets import case_dataset

with logged(snakemake.log[0]) as log:
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s")
    ds = case_dataset(snakemake.input.runs, snakemake.wildcards.case, snakemake.params.annulus_width,
                      snakemake.params.blocks)
    logging.info("%s", ds)
    write_netcdf_atomic(ds, snakemake.output.dataset)
