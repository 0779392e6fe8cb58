"""Snakemake adapter: fit outputs, the effective-size table, the studies beside the campaign
and the ten points -> the reproduction table (CSV and Markdown)."""
from siloflow.jobs import logged
from silodem.provenance import provenance, write_csv_atomic, write_text_atomic
from siloflow.io import read_constants, read_datasets, read_netcdf, read_table
from siloflow.paper_points import read_reference
from siloflow.reference import seed_scatter
from siloflow.reproduction import (CAMPAIGN, POINTS, column_from_datasets, column_from_fits, markdown_table,
                                   reproduction_frame, seed_columns)

with logged(snakemake.log[0]) as log:
    inp = snakemake.input
    scatter = seed_scatter(*map(read_table, inp.seed_reference)).get("W") if inp.seed_reference else None
    studies = dict(effective=read_table(inp.effective), sensitivity=read_table(inp.sensitivity),
                   peers=read_table(inp.peers))
    fits = {case: read_netcdf(path) for case, path in zip(snakemake.params.cases, inp.profile_fits)}
    campaign = column_from_fits(CAMPAIGN, read_constants(inp.constants), read_table(inp.per_run), fits,
                                read_datasets(inp.datasets), inp.per_run, scatter or float("nan"), **studies)
    points, seeds = None, None
    if "pp_points" in inp.keys():
        pp = read_reference(inp.pp_points.rsplit("/", 1)[0])
        points = column_from_datasets(POINTS, pp.datasets, inp.pp_points.rsplit("/", 1)[0] + "/points_{A,B}.nc")
        seeds = seed_columns(points, pp.datasets)
    table = reproduction_frame(campaign, points, seeds)
    print(table.to_string(), file=log)
    config = dict(snakemake.params)
    write_csv_atomic(table, snakemake.output.table, config)
    header = "".join(f"<!-- {k}: {v} -->\n" for k, v in provenance(config).items())
    write_text_atomic(snakemake.output.markdown, header + markdown_table(table))
