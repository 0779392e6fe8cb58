"""Snakemake adapter: draw one paper figure (the rule's name) from the analysis products."""
import json
import pathlib

import pandas as pd
import xarray as xr

from silodem.checkpoint import load_state
from silodem.cli import logged
from silodem.presets import CASES
from siloflow import figures
from siloflow.io import read_datasets
from siloflow.paper_points import read_reference

with logged(snakemake.log[0]) as log:
    name = snakemake.rule
    out = snakemake.output.pdf
    if name == "fig1b":
        radii = snakemake.params.campaign["A"]["orifice_radius"] if "A" in snakemake.params.campaign else []
        figures.fig1b(out, CASES, radii)
    elif name == "fig1c":
        fill = load_state(snakemake.input.fill, "fill")
        figures.fig1c(out, fill.system.positions, fill.system.radii, fill.species,
                      float(fill.system.walls[0].radius))
    else:
        datasets = read_datasets(snakemake.input.datasets)
        with open(snakemake.input.constants) as f:
            constants = json.load(f)["constants"]
        per_run = pd.read_csv(snakemake.input.per_run)
        profile_fits = {c: xr.open_dataset(p).load() for c, p in zip(datasets, snakemake.input.profile_fits)}
        args = {"fig2": (datasets,), "fig3": (datasets, constants), "fig4": (per_run, constants),
                "fig5": (datasets, profile_fits), "fig6": (datasets, profile_fits),
                "fig7": (per_run, constants), "fig8": (per_run, constants)}[name]
        extra = {}
        if "pp_points" in snakemake.input.keys():
            extra["paper_points"] = read_reference(pathlib.Path(snakemake.input.pp_points).parent)
        getattr(figures, name)(out, *args, **extra)
