"""Snakemake adapter: the sensitivity figure from the per-level dataset."""
import xarray as xr

from silodem.cli import logged
from siloflow import figures

with logged(snakemake.log[0]):
    with xr.open_dataset(snakemake.input.dataset) as ds:
        figures.sensitivity(snakemake.output.pdf, ds.load())
