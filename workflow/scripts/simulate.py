"""Snakemake adapter: one discharge run (the fill comes from the fill rule); errors land in
the log."""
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
    runner.run(spec, snakemake.output.run, fill_path=snakemake.input.fill, progress=Progress(stream=log))
