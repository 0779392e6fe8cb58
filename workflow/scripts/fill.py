"""Snakemake adapter: the settled fill of one (case, chi_f, seed); errors land in the log."""
import silodem
from silodem import runner
from siloflow.jobs import logged
from silodem.progress import Progress
from silodem.spec import load_spec

with logged(snakemake.log[0]) as log:
    silodem.set_threads(snakemake.threads)
    spec = load_spec(snakemake.params.spec)
    for w in spec.warnings:
        print(f"warning: {w}", file=log)
    runner.fill(spec, snakemake.output[0], Progress(stream=log))
