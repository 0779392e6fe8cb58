"""Snakemake adapter: the sensitivity runs -> per-level dataset (netCDF) and tables (CSV)."""
import logging

from siloflow.jobs import logged
from silodem.provenance import provenance, write_csv_atomic, write_netcdf_atomic
from siloflow import sensitivity

with logged(snakemake.log[0]) as log:
    logging.basicConfig(stream=log, level=logging.INFO, format="%(asctime)s %(message)s")
    runs = [dict(r, path=p, fill=f) for r, p, f in zip(snakemake.params.runs, snakemake.input.runs, snakemake.input.fills)]
    a = snakemake.params.analysis
    ds = sensitivity.level_table(runs, snakemake.params.factors, a["annulus_width_over_r_fine"], a["blocks"])
    study = {"factors": snakemake.params.factors, "analysis": a}
    ds.attrs.update({f"analysis_{k}": str(v) for k, v in provenance(study).items()})
    logging.info("%s", ds)
    write_netcdf_atomic(ds, snakemake.output.dataset)
    write_csv_atomic(sensitivity.level_frame(ds), snakemake.output.table, study)
    write_csv_atomic(sensitivity.run_frame(ds), snakemake.output.per_run, study)
