# Properties of the contact law for the paper's materials (restitution, contact times).


rule contact_properties:
    output:
        table="results/engine/contact_properties.csv",
    params:
        cases=CASES,
        impact_speed=config["engine"]["impact_speed"],
        impact_dt_fraction=config["engine"]["impact_dt_fraction"],
        results_version=RESULTS_VERSION,
    log:
        "results/logs/contact_properties.log",
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/contact_properties.py"
