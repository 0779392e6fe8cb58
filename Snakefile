# Reproduction of Madrid, Asencio & Maza, PRE 96, 022904 (2017): silo discharge of binary
# granular mixtures.  Run: snakemake --cores 2   (see README.md)
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


if "dt_fraction" in config.get("engine", {}):
    raise WorkflowError("config key 'engine.dt_fraction' was renamed 'engine.impact_dt_fraction': it sets only the "
                        "time step of the contact-property impacts (results/engine/contact_properties.csv); the "
                        "simulations' time step is the run spec's 'dt_fraction' (under 'run:')")
validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/engine.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/paper_points.smk"


rule all:
    input:
        rules.contact_properties.output,
        rules.fit.output,
        rules.figures.input,
        rules.check_constants.output if "checks" in config else [],
        rules.paper_points_comparison.output if config.get("paper_points_reference") else [],
    default_target: True
