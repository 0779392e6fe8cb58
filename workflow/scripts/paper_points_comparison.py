"""Snakemake adapter: the paper's claims beside the paper points' measured values (CSV)."""
import pandas as pd

from siloflow.jobs import logged
from silodem.provenance import write_csv_atomic
from siloflow.paper_points import comparison_frame

with logged(snakemake.log[0]) as log:
    points = pd.read_csv(snakemake.input.pp_points, comment="#")
    table = comparison_frame(points)
    print(table.to_string(), file=log)
    write_csv_atomic(table, snakemake.output[0], {"paper_points": snakemake.input.pp_points})
