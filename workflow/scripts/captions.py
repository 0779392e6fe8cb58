"""Snakemake adapter: the reproduction table and the figures' descriptions -> the report
captions with our numbers beside the paper's (siloflow.captions)."""
import pathlib

from siloflow.captions import figure_captions
from siloflow.jobs import logged
from siloflow.reproduction import read_frame
from silodem.provenance import provenance, write_text_atomic

with logged(snakemake.log[0]) as log:
    descriptions = {pathlib.Path(p).stem: pathlib.Path(p).read_text() for p in snakemake.input.descriptions}
    captions = figure_captions(read_frame(snakemake.input.table), descriptions)
    # provenance as reStructuredText comments, which the report does not show
    header = "".join(f".. {k}: {v}\n" for k, v in provenance(dict(snakemake.params)).items()) + "\n"
    for path in snakemake.output:
        name = pathlib.Path(path).stem
        write_text_atomic(path, header + captions[name])
        print(f"{path}: {captions[name].count(chr(10) + '- ')} rows", file=log)
