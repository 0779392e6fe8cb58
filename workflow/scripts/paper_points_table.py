"""Snakemake adapter: the paper-points runs -> per-run table, comparison with the paper (CSV)
and one outlet-profile dataset per group (netCDF), with provenance (machine and date too)."""
from siloflow.jobs import logged
from silodem.provenance import machine_and_date, provenance, write_csv_atomic, write_netcdf_atomic
from siloflow import paper_points
from siloflow.datasets import case_dataset

with logged(snakemake.log[0]) as log:
    cfg = dict(snakemake.params.config)
    a = cfg["analysis"]
    runs = [dict(r, path=p, fill=f, fill_benchmark=fb, run_benchmark=rb) for r, p, f, fb, rb in
            zip(snakemake.params.runs, snakemake.input.runs, snakemake.input.fills,
                snakemake.input.fill_benchmarks, snakemake.input.run_benchmarks)]
    points = paper_points.point_frame(runs, a["annulus_width_over_r_fine"], a["blocks"])
    print(points.to_string(), file=log)
    extra = machine_and_date()
    write_csv_atomic(points, snakemake.output.points, cfg, extra)
    write_csv_atomic(paper_points.comparison_frame(points), snakemake.output.comparison, cfg, extra)
    for group, out in zip(snakemake.params.groups, snakemake.output.datasets):
        ds = case_dataset([r["path"] for r in runs if r["group"] == group], group,
                          a["annulus_width_over_r_fine"], a["blocks"])
        ds.attrs.update({f"analysis_{k}": str(v) for k, v in {**provenance(cfg), **extra}.items()})
        write_netcdf_atomic(ds, out)
