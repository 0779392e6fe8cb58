# One rule per paper figure: results/figures/figN.pdf (and .png beside it).

FIGURES = ["fig1b", "fig1c", "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8"]
ANALYSIS = dict(
    datasets=expand("results/datasets/case_{case}.nc", case=CASES),
    constants=rules.fit.output.constants,
    per_run=rules.fit.output.per_run,
)
# The paper's ten simulations, overlaid on Figs. 2, 5-8: the shipped reduction
# (reference/paper_points/) or a rebuilt one (results/paper_points); null: no overlay.
PP_REFERENCE = config.get("paper_points_reference")
PP_FIGURES = ("fig2", "fig5", "fig6", "fig7", "fig8")
PP_INPUT = (
    dict(pp_points=f"{PP_REFERENCE}/points.csv", pp_datasets=[f"{PP_REFERENCE}/points_{g}.nc" for g in ("A", "B")])
    if PP_REFERENCE
    else {}
)


rule fig1b:
    output:
        pdf=report("results/figures/fig1b.pdf", caption="../report/fig1b.rst", category="Figures"),
        png="results/figures/fig1b.png",
    params:
        campaign=config["campaign"],
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/figures/fig1b.log",
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/figure.py"


rule fig1c:
    input:
        fill=snapshot_fill,
    params:
        analysis_version=ANALYSIS_VERSION,
    output:
        pdf=report("results/figures/fig1c.pdf", caption="../report/fig1c.rst", category="Figures"),
        png="results/figures/fig1c.png",
    log:
        "results/logs/figures/fig1c.log",
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/figure.py"


for _name in FIGURES[2:]:

    rule:
        name:
            _name
        input:
            **ANALYSIS,
            **(PP_INPUT if _name in PP_FIGURES else {}),
        params:
            analysis_version=ANALYSIS_VERSION,
        output:
            pdf=report(f"results/figures/{_name}.pdf", caption=caption_of(_name), category="Figures"),
            png=f"results/figures/{_name}.png",
        log:
            f"results/logs/figures/{_name}.log",
        resources:
            runtime=5,
            mem_mb=2000,
        script:
            "../scripts/figure.py"


rule figures:
    input:
        expand("results/figures/{name}.pdf", name=FIGURES),


# The point-by-point comparison of the paper's ten simulations with the paper, from the
# paper-points folder (the shipped reference/paper_points/ by default).
rule paper_points_comparison:
    input:
        pp_points=f"{PP_REFERENCE}/points.csv" if PP_REFERENCE else [],
    output:
        report("results/constants/paper_points.csv", caption="../report/paper_points_comparison.rst",
               category="Constants"),
    params:
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/paper_points_comparison.log",
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/paper_points_comparison.py"


# Does it reproduce the paper?  One row per claim (siloflow.claims): the default campaign's
# and the ten points' values beside the paper's, each judged by the claim's rule; the relative
# seed scatter of one run comes from a seed reference (config key seed_scatter_reference); the
# rows beyond the paper read the shipped sensitivity study and the three codes' flow rate.
rule reproduction:
    input:
        **ANALYSIS,
        profile_fits=rules.fit.output.profile_fits,
        effective=rules.effective_size.output.table,
        seed_reference=SEED_SCATTER_INPUT,
        sensitivity="reference/sensitivity/sensitivity.csv",
        peers="reference/peer_flow_rate/flow_rate.csv",
        **PP_INPUT,
    output:
        table=report("results/reproduction.csv", caption="../report/reproduction.rst", category="Constants"),
        markdown="results/reproduction.md",
    params:
        cases=CASES,
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/reproduction.log",
    resources:
        runtime=5,
        mem_mb=2000,
    script:
        "../scripts/reproduction.py"


# The report captions of the figures with rows in the reproduction table: each description
# (workflow/report/) followed by our numbers beside the paper's (siloflow.captions).
rule captions:
    input:
        table=rules.reproduction.output.table,
        descriptions=[f"workflow/report/{name}.rst" for name in CAPTIONED],
    output:
        [f"results/report/{name}.rst" for name in CAPTIONED],
    params:
        analysis_version=ANALYSIS_VERSION,
    log:
        "results/logs/captions.log",
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/captions.py"
