# Simulations: one settled fill and one discharge per run, for every set of runs in
# SIMULATIONS (the default campaign, and the studies whose configs are usable): one rule pair,
# written once.  Each job's script gets its whole spec (params.spec, not recorded); Snakemake
# records and compares result_spec, the values its result depends on (siloflow.tracking): the
# checkpoint interval reruns nothing, and a fill reruns only when its own values change.


for sims in SIMULATIONS:

    rule:
        name:
            sims.fill_rule
        output:
            sims.fill_file,
        wildcard_constraints:
            **sims.fill_constraints,
        params:
            spec=untracked_spec(sims.fill_spec),
            result_spec=recorded_spec(sims.fill_spec, fill_result_spec),
            results_version=RESULTS_VERSION,
        log:
            sims.fill_log,
        benchmark:
            sims.fill_benchmark
        threads: sims.threads
        priority: sims.priority
        resources:
            runtime=sims.resources["simulate_runtime_min"],
            mem_mb=sims.resources["simulate_mem_mb"],
        script:
            "../scripts/fill.py"

    rule:
        name:
            sims.run_rule
        input:
            fill=sims.fill_of_run,
        output:
            run=sims.run_file,
        wildcard_constraints:
            **sims.run_constraints,
        params:
            spec=untracked_spec(sims.run_spec),
            result_spec=recorded_spec(sims.run_spec, run_result_spec),
            results_version=RESULTS_VERSION,
        log:
            sims.run_log,
        benchmark:
            sims.run_benchmark
        threads: sims.threads
        priority: sims.priority
        resources:
            runtime=sims.resources["simulate_runtime_min"],
            mem_mb=sims.resources["simulate_mem_mb"],
        script:
            "../scripts/simulate.py"


rule simulations:
    input:
        [RUN_FILE.format(**r) for r in RUNS],
