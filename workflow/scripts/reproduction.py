"""Snakemake adapter: fit outputs, the effective-size table and the ten points -> the
reproduction table (CSV and Markdown)."""
from siloflow.jobs import logged
from silodem.provenance import provenance, write_csv_atomic, write_text_atomic
from siloflow.io import read_constants, read_datasets, read_table
from siloflow.paper_points import read_reference
from siloflow.reference import seed_scatter
from siloflow.reproduction import markdown_table, reproduction_frame

with logged(snakemake.log[0]) as log:
    inp = snakemake.input
    points = read_reference(inp.pp_points.rsplit("/", 1)[0]) if "pp_points" in inp.keys() else None
    scatter = seed_scatter(*map(read_table, inp.seed_reference)) if inp.seed_reference else None
    table = reproduction_frame(read_constants(inp.constants), read_table(inp.per_run), read_datasets(inp.datasets),
                               read_table(inp.effective), None if points is None else points.table,
                               None if points is None else points.datasets, scatter,
                               snakemake.params.max_fine_pull)
    print(table.to_string(), file=log)
    config = dict(snakemake.params)
    write_csv_atomic(table, snakemake.output.table, config)
    header = "".join(f"<!-- {k}: {v} -->\n" for k, v in provenance(config).items())
    write_text_atomic(snakemake.output.markdown, header + markdown_table(table))
