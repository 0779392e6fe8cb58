"""Snakemake adapter: one discharge run (the fill comes from the fill rule)."""
import silodem
from silodem import runner
from silodem.progress import Progress
from silodem.spec import load_spec

silodem.set_threads(snakemake.threads)
with open(snakemake.log[0], "w") as log:
    spec = load_spec(snakemake.params.spec)
    for w in spec.warnings:
        print(f"warning: {w}", file=log)
    runner.run(spec, snakemake.output.run, fill_path=snakemake.input.fill, progress=Progress(stream=log))
