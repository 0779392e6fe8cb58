"""Snakemake adapter: restitution and contact times of the paper's materials -> CSV."""
import logging

import pandas as pd

from siloflow.jobs import logged
from silodem.impact import contact_properties
from silodem.provenance import write_csv_atomic

with logged(snakemake.log[0]) as log:
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s")
    rows = [row for case in snakemake.params.cases
            for row in contact_properties(case, speed=snakemake.params.impact_speed,
                                          dt_fraction=snakemake.params.impact_dt_fraction)]
    table = pd.DataFrame(rows)
    logging.info("\n%s", table.to_string())
    write_csv_atomic(table, snakemake.output.table, config=dict(snakemake.params))
