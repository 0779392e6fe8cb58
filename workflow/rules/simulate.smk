# Simulations: one settled fill per (case, chi_f, seed), one discharge per (case, chi_f, R, seed).


rule fill:
    output:
        FILL_FILE,
    params:
        spec=fill_spec_of,
        results_version=RESULTS_VERSION,
    log:
        "results/logs/fill/{case}_chi{chi}_s{seed}.log",
    benchmark:
        "results/benchmarks/fill/{case}_chi{chi}_s{seed}.tsv"
    threads: config["threads_per_simulation"]
    resources:
        runtime=config["resources"]["simulate_runtime_min"],
        mem_mb=config["resources"]["simulate_mem_mb"],
    script:
        "../scripts/fill.py"


rule simulate:
    input:
        fill=FILL_FILE,
    output:
        run=RUN_FILE,
    params:
        spec=spec_of,
        results_version=RESULTS_VERSION,
    log:
        "results/logs/simulate/{case}_chi{chi}_R{R}_s{seed}.log",
    benchmark:
        "results/benchmarks/simulate/{case}_chi{chi}_R{R}_s{seed}.tsv"
    threads: config["threads_per_simulation"]
    resources:
        runtime=config["resources"]["simulate_runtime_min"],
        mem_mb=config["resources"]["simulate_mem_mb"],
    script:
        "../scripts/simulate.py"


rule simulations:
    input:
        [RUN_FILE.format(**r) for r in RUNS],
