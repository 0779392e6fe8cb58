"""Snakemake adapter: the settled fill of one (case, chi_f, seed)."""
import silodem
from silodem import runner
from silodem.progress import Progress
from silodem.spec import load_spec

silodem.set_threads(snakemake.threads)
with open(snakemake.log[0], "w") as log:
    spec = load_spec(snakemake.params.spec)
    for w in spec.warnings:
        print(f"warning: {w}", file=log)
    runner.fill(spec, snakemake.output[0], Progress(stream=log))
