# Sensitivity study (README: Sensitivity): one factor at a time around a base point, from
# its own config file (config key sensitivity_config, default config/sensitivity.yaml).
# `snakemake --cores 2 sensitivity`; not part of `all`.
import yaml
from snakemake.utils import validate as _validate
from silodem.campaign import sensitivity_table

SENS_CONFIG_FILE = config.get("sensitivity_config", "config/sensitivity.yaml")
with open(SENS_CONFIG_FILE) as _f:
    SENS = yaml.safe_load(_f)
_validate(SENS, "../schemas/sensitivity.schema.yaml")
SENS_RUNS = {r["name"]: r for r in sensitivity_table(SENS)}
SENS_DIR = SENS.get("results_dir", "results/sensitivity")


rule sensitivity_fill:
    output:
        f"{SENS_DIR}/fills/{{name}}.fill",
    wildcard_constraints:
        name="|".join(sorted({r["fill"] for r in SENS_RUNS.values()})),
    params:
        spec=lambda w: SENS_RUNS[w.name]["spec"],
        results_version=RESULTS_VERSION,
    log:
        f"{SENS_DIR}/logs/fill/{{name}}.log",
    benchmark:
        f"{SENS_DIR}/benchmarks/fill/{{name}}.tsv"
    threads: SENS["threads_per_simulation"]
    resources:
        runtime=SENS["resources"]["simulate_runtime_min"],
        mem_mb=SENS["resources"]["simulate_mem_mb"],
    script:
        "../scripts/fill.py"


rule sensitivity_run:
    input:
        fill=lambda w: f"{SENS_DIR}/fills/{SENS_RUNS[w.name]['fill']}.fill",
    output:
        run=f"{SENS_DIR}/runs/{{name}}.nc",
    wildcard_constraints:
        name="|".join(sorted(SENS_RUNS)),
    params:
        spec=lambda w: SENS_RUNS[w.name]["spec"],
        results_version=RESULTS_VERSION,
    log:
        f"{SENS_DIR}/logs/run/{{name}}.log",
    benchmark:
        f"{SENS_DIR}/benchmarks/run/{{name}}.tsv"
    threads: SENS["threads_per_simulation"]
    resources:
        runtime=SENS["resources"]["simulate_runtime_min"],
        mem_mb=SENS["resources"]["simulate_mem_mb"],
    script:
        "../scripts/simulate.py"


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
