"""Snakemake adapter: the sensitivity figure from the per-level dataset."""
import xarray as xr

from siloflow.jobs import logged
from siloflow import sensitivity_figure

with logged(snakemake.log[0]):
    with xr.open_dataset(snakemake.input.dataset) as ds:
        sensitivity_figure.sensitivity(snakemake.output.pdf, ds.load())
