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


rule check_constants:
    input:
        constants=rules.fit.output.constants,
        per_run=rules.fit.output.per_run,
        datasets=expand("results/datasets/case_{case}.nc", case=CASES),
    output:
        report="results/constants/check.txt",
    params:
        bands=config.get("checks", {}).get("bands", {}),
        claims=config.get("checks", {}).get("claims", {}),
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/check_constants.log",
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/check_constants.py"
