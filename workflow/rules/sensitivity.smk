# Sensitivity study (docs/results.md: Sensitivity): one factor at a time around a base point, from
# its own config file (config key sensitivity_config, default config/sensitivity.yaml).
# `snakemake --cores 2 sensitivity`; not part of `all`.
import yaml
from snakemake.utils import validate as _validate
from siloflow.studies import sensitivity_table

SENS_CONFIG_FILE = config.get("sensitivity_config", "config/sensitivity.yaml")
try:
    with open(SENS_CONFIG_FILE) as _f:
        SENS = yaml.safe_load(_f)
    _validate(SENS, "../schemas/sensitivity.schema.yaml")
    SENS_RUNS = {r["name"]: r for r in sensitivity_table(SENS)}
    SENS_ERROR = None
except (OSError, yaml.YAMLError, WorkflowError, ValueError) as _exc:
    SENS_ERROR = study_config_error("sensitivity study", SENS_CONFIG_FILE, _exc)

if SENS_ERROR is None:
    SENS_DIR = SENS.get("results_dir", "results/sensitivity")
    SIMULATIONS.append(Simulations(
        fill_rule="sensitivity_fill", run_rule="sensitivity_run",
        fill_file=f"{SENS_DIR}/fills/{{name}}.fill", run_file=f"{SENS_DIR}/runs/{{name}}.nc",
        fill_log=f"{SENS_DIR}/logs/fill/{{name}}.log", run_log=f"{SENS_DIR}/logs/run/{{name}}.log",
        fill_benchmark=f"{SENS_DIR}/benchmarks/fill/{{name}}.tsv",
        run_benchmark=f"{SENS_DIR}/benchmarks/run/{{name}}.tsv",
        fill_spec=lambda w: SENS_RUNS[w.name]["spec"], run_spec=lambda w: SENS_RUNS[w.name]["spec"],
        fill_of_run=lambda w: f"{SENS_DIR}/fills/{SENS_RUNS[w.name]['fill']}.fill",
        threads=SENS["threads_per_simulation"], resources=SENS["resources"],
        # runs that differ only in discharge rules share the fill of the first of them
        fill_constraints=dict(name="|".join(sorted({r["fill"] for r in SENS_RUNS.values()}))),
        run_constraints=dict(name="|".join(sorted(SENS_RUNS)))))

    rule sensitivity_table:
        input:
            runs=[f"{SENS_DIR}/runs/{name}.nc" for name in SENS_RUNS],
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
