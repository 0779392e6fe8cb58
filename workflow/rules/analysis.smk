# Analysis: datasets per case, the fitted constants, and their check against tolerances.


rule aggregate:
    input:
        runs=lambda w: [RUN_FILE.format(**r) for r in runs_of(w.case)],
    output:
        dataset="results/datasets/case_{case}.nc",
    params:
        annulus_width=config["analysis"]["annulus_width_over_r_fine"],
        analysis_version=ANALYSIS_VERSION,
        blocks=config["analysis"]["blocks"],
    log:
        "results/logs/aggregate/case_{case}.log",
    benchmark:
        "results/benchmarks/aggregate/case_{case}.tsv"
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../scripts/aggregate.py"


rule fit:
    input:
        datasets=expand("results/datasets/case_{case}.nc", case=CASES),
    output:
        constants="results/constants/constants.json",
        table=report("results/constants/constants.csv", caption="../report/constants.rst", category="Constants"),
        per_run="results/constants/per_run.csv",
        profile_fits=expand("results/constants/profile_fits_{case}.nc", case=CASES),
    params:
        cases=CASES,
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/fit.log",
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../scripts/fit.py"


rule datasets:
    input:
        expand("results/datasets/case_{case}.nc", case=CASES),


rule constants:
    input:
        rules.fit.output,


REFERENCE = config.get("checks", {}).get("reference")
REFERENCE_TABLES = ("constants", "flow_rates", "mean_ratio")
# the relative seed scatter of one run, for the claim checks and the reproduction table
SEED_SCATTER = config.get("seed_scatter_reference")
SEED_SCATTER_INPUT = [f"{SEED_SCATTER}/{t}.csv" for t in ("constants", "flow_rates")] if SEED_SCATTER else []


rule check_constants:
    input:
        constants=rules.fit.output.constants,
        per_run=rules.fit.output.per_run,
        datasets=expand("results/datasets/case_{case}.nc", case=CASES),
        reference=[f"{REFERENCE['dir']}/{t}.csv" for t in REFERENCE_TABLES] if REFERENCE else [],
        seed_scatter=SEED_SCATTER_INPUT,
    output:
        report="results/constants/check.txt",
    params:
        bands=config.get("checks", {}).get("bands", {}),
        claims=config.get("checks", {}).get("claims", {}),
        band_sd=REFERENCE["band_sd"] if REFERENCE else None,
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/check_constants.log",
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/check_constants.py"


# The regression reference of a campaign run over several seeds (docs/workflow.md: Regression
# reference of the CI campaign): `snakemake --cores 2 reference --configfile config/ci.yaml
# config/ci_reference_seeds.yaml`, then review and copy results/reference/*.csv to the
# checks.reference.dir of the campaign's file.
rule reference:
    input:
        datasets=expand("results/datasets/case_{case}.nc", case=CASES),
    output:
        constants="results/reference/constants.csv",
        flow_rates="results/reference/flow_rates.csv",
        mean_ratio="results/reference/mean_ratio.csv",
        leave_one_out="results/reference/leave_one_out.csv",
    params:
        constants=REFERENCE["constants"] if REFERENCE else [],
        band_sd=REFERENCE["band_sd"] if REFERENCE else None,
        seeds=config["seeds"],
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/reference.log",
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../scripts/reference.py"


# Effective-size definitions side by side (docs/workflow.md: Effective size): `snakemake --cores 2
# effective_size`; built by `all` for the reproduction table.
rule effective_size:
    input:
        per_run=rules.fit.output.per_run,
        datasets=expand("results/datasets/case_{case}.nc", case=CASES),
    output:
        table="results/effective_size/effective_size.csv",
        constants="results/effective_size/constants.json",
        pdf=report("results/figures/effective_size.pdf", caption=caption_of("effective_size"), category="Figures"),
        png="results/figures/effective_size.png",
    params:
        n_boot=200,
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/effective_size.log",
    resources:
        runtime=10,
        mem_mb=2000,
    script:
        "../scripts/effective_size.py"
