"""Snakemake adapter: check the constants against the config's bands and claims; the job
fails (and names each failing constant, its value and band) if any check fails."""
import json

import pandas as pd

from silodem.cli import logged
from siloflow.checks import check_constants
from siloflow.io import read_datasets

with logged(snakemake.log[0]) as log:
    with open(snakemake.input.constants) as f:
        constants = json.load(f)["constants"]
    datasets = read_datasets(snakemake.input.datasets)
    lines = check_constants(constants, pd.read_csv(snakemake.input.per_run), datasets,
                            snakemake.params.bands, snakemake.params.claims)
    text = "\n".join(lines) + "\n"
    log.write(text)
    failed = [ln for ln in lines if ln.startswith("FAIL")]
    if failed:
        raise SystemExit("constants check failed:\n" + "\n".join(failed))
    with open(snakemake.output.report, "w") as f:
        f.write(text)
