# The paper's own ten simulations at its scale (docs/results.md: "The paper's ten simulations"), from
# their own config file (config key paper_points_config, default config/paper_points.yaml).
# `snakemake --cores 2 paper_points` (every run and the tables), `snakemake --cores 2
# paper_points_ten` (the runs of `points:` alone, the paper's ten); not part of `all` (the
# figures overlay the shipped reduction in reference/paper_points/, config key
# paper_points_reference).
from siloflow.studies import paper_points_priorities, paper_points_table

PP_CONFIG_FILE = config.get("paper_points_config", "config/paper_points.yaml")
PP, PP_RUNS, PP_ERROR = load_study("paper points", PP_CONFIG_FILE, "../schemas/paper_points.schema.yaml",
                                   paper_points_table)

if PP_ERROR is None:
    PP_DIR = PP.get("results_dir", "results/paper_points")
    # the runs of `points:` (the paper's ten), without the extras beside them
    PP_POINT_RUNS = [name for name, r in PP_RUNS.items() if r["group"] in PP["points"]]
    # the longest chains (fill, then discharge) first: on two cores the campaign then ends with
    # the short case-B runs, not with a 40-minute discharge started last
    PP_PRIORITY = paper_points_priorities(list(PP_RUNS.values()))
    SIMULATIONS.append(named_simulations("paper_points", PP_DIR, PP_RUNS, f"{PP_DIR}/fills/{{name}}.fill", PP_RUNS,
                                         PP, priority=lambda w: PP_PRIORITY[w.name]))

    PP_GROUPS = list(dict.fromkeys(r["group"] for r in PP_RUNS.values()))

    rule paper_points_table:
        input:
            runs=[f"{PP_DIR}/runs/{name}.nc" for name in PP_RUNS],
            fills=[f"{PP_DIR}/fills/{name}.fill" for name in PP_RUNS],
            fill_benchmarks=[f"{PP_DIR}/benchmarks/fill/{name}.tsv" for name in PP_RUNS],
            run_benchmarks=[f"{PP_DIR}/benchmarks/run/{name}.tsv" for name in PP_RUNS],
        output:
            points=report(f"{PP_DIR}/points.csv", caption="../report/paper_points.rst", category="Paper's points"),
            comparison=f"{PP_DIR}/comparison.csv",
            datasets=[f"{PP_DIR}/points_{g}.nc" for g in PP_GROUPS],
        params:
            runs=[{k: r[k] for k in ("name", "group", "point", "chi_f", "seed")} for r in PP_RUNS.values()],
            groups=PP_GROUPS,
            analysis=PP["analysis"],
            # the whole config, for the script and the tables' provenance lines: not recorded
            # (siloflow.tracking), so that thread counts, resources and checkpoint intervals
            # rerun nothing; what the tables depend on is recorded above
            config=Untracked(PP),
            analysis_version=ANALYSIS_VERSION,
        log:
            f"{PP_DIR}/logs/paper_points_table.log",
        resources:
            runtime=10,
            mem_mb=4000,
        script:
            "../scripts/paper_points_table.py"

    rule paper_points:
        input:
            rules.paper_points_table.output,

    rule paper_points_ten:
        input:
            [f"{PP_DIR}/runs/{name}.nc" for name in PP_POINT_RUNS],

else:

    rule paper_points:
        input:
            PP_ERROR,

    rule paper_points_ten:
        input:
            PP_ERROR,
