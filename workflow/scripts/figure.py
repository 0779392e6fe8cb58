"""Snakemake adapter: draw one paper figure (the rule's name) from the analysis products."""
import pathlib

from silodem.checkpoint import load_state
from siloflow.jobs import logged
from silodem.presets import CASES
from siloflow import figures
from siloflow.io import read_constants, read_datasets, read_table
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
        constants = read_constants(snakemake.input.constants)
        per_run = read_table(snakemake.input.per_run)
        args = {"fig2": (datasets,), "fig3": (datasets, constants), "fig4": (per_run, constants),
                "fig5": (datasets, constants), "fig6": (datasets, constants),
                "fig7": (per_run, constants), "fig8": (per_run, constants)}[name]
        extra = {}
        if "pp_points" in snakemake.input.keys():
            extra["paper_points"] = read_reference(pathlib.Path(snakemake.input.pp_points).parent)
        getattr(figures, name)(out, *args, **extra)
