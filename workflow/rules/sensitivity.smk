# Sensitivity study (docs/results.md: Sensitivity): one factor at a time around a base point, from
# its own config file (config key sensitivity_config, default config/sensitivity.yaml).
# `snakemake --cores 2 sensitivity`; not part of `all`.
from siloflow.studies import sensitivity_table

SENS_CONFIG_FILE = config.get("sensitivity_config", "config/sensitivity.yaml")
SENS, SENS_RUNS, SENS_ERROR = load_study("sensitivity study", SENS_CONFIG_FILE, "../schemas/sensitivity.schema.yaml",
                                         sensitivity_table)

if SENS_ERROR is None:
    SENS_DIR = SENS.get("results_dir", "results/sensitivity")
    # runs that differ only in discharge rules share the fill of the first of them
    SIMULATIONS.append(named_simulations(
        "sensitivity", SENS_DIR, SENS_RUNS, lambda w: f"{SENS_DIR}/fills/{SENS_RUNS[w.name]['fill']}.fill",
        {r["fill"] for r in SENS_RUNS.values()}, SENS))

    rule sensitivity_table:
        input:
            runs=[f"{SENS_DIR}/runs/{name}.nc" for name in SENS_RUNS],
            fills=[f"{SENS_DIR}/fills/{r['fill']}.fill" for r in SENS_RUNS.values()],
        output:
            dataset=f"{SENS_DIR}/sensitivity.nc",
            table=report(f"{SENS_DIR}/sensitivity.csv", caption="../report/sensitivity_table.rst", category="Sensitivity"),
            per_run=f"{SENS_DIR}/per_run.csv",
        params:
            runs=[{k: r[k] for k in ("factor", "level", "seed")} for r in SENS_RUNS.values()],
            factors=SENS["factors"],
            analysis=SENS["analysis"],
            analysis_version=ANALYSIS_VERSION,
        log:
            f"{SENS_DIR}/logs/sensitivity_table.log",
        resources:
            runtime=10,
            mem_mb=2000,
        script:
            "../scripts/sensitivity_table.py"

    rule sensitivity_figure:
        input:
            dataset=rules.sensitivity_table.output.dataset,
        output:
            pdf=report(f"{SENS_DIR}/sensitivity.pdf", caption="../report/sensitivity.rst", category="Sensitivity"),
            png=f"{SENS_DIR}/sensitivity.png",
        params:
            analysis_version=ANALYSIS_VERSION,
        log:
            f"{SENS_DIR}/logs/sensitivity_figure.log",
        resources:
            runtime=5,
            mem_mb=2000,
        script:
            "../scripts/sensitivity_figure.py"

    rule sensitivity:
        input:
            rules.sensitivity_table.output,
            rules.sensitivity_figure.output,

else:

    rule sensitivity:
        input:
            SENS_ERROR,
