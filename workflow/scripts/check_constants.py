"""Snakemake adapter: check the constants against the config's bands and claims; the job
fails (and names each failing constant, its value and band) if any check fails."""
from siloflow.jobs import logged
from silodem.provenance import provenance, write_text_atomic
from siloflow.checks import check_constants, check_reference
from siloflow.io import read_constants, read_datasets, read_table
from siloflow.reference import seed_scatter

with logged(snakemake.log[0]) as log:
    constants = read_constants(snakemake.input.constants)
    datasets = read_datasets(snakemake.input.datasets)
    per_run = read_table(snakemake.input.per_run)
    scatter = seed_scatter(*map(read_table, snakemake.input.seed_scatter)) if snakemake.input.seed_scatter else {}
    checks = check_constants(constants, per_run, datasets, snakemake.params.bands, snakemake.params.claims,
                             scatter.get("W", 0.0))
    if snakemake.input.reference:
        tables = dict(zip(("constants", "flow_rates", "mean_ratio"), map(read_table, snakemake.input.reference)))
        checks += check_reference(constants, per_run, tables, snakemake.params.band_sd)
    text = "".join(c.line() + "\n" for c in checks)
    log.write(text)
    failed = [c.line() for c in checks if not c.passed]
    if failed:
        raise SystemExit("constants check failed:\n" + "\n".join(failed))
    header = "".join(f"# {k}: {v}\n" for k, v in provenance(dict(snakemake.params)).items())
    write_text_atomic(snakemake.output.report, header + text)
