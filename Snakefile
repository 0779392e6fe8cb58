# Reproduction of Madrid, Asencio & Maza, PRE 96, 022904 (2017): silo discharge of binary
# granular mixtures.  Run: snakemake --cores 2   (see README.md)
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


# Snakemake merges a --configfile into config/config.yaml key by key, so a campaign given there
# would keep the default's other cases; here each top-level block a --configfile names
# replaces the default's whole (siloflow.configs).  Snakemake offers no public API for the
# --configfile list: it is read from workflow.config_settings.configfiles (the command line's
# files, in order, without the configfile: above), which tests/test_workflow.py checks on the
# pinned Snakemake (environment-pip.txt).
if not hasattr(getattr(workflow, "config_settings", None), "configfiles"):
    raise WorkflowError("this Snakemake has no workflow.config_settings.configfiles, where the config layering reads "
                        "the --configfile list: install the pinned version (environment-pip.txt)")
if workflow.config_settings.configfiles:
    import yaml as _yaml
    from siloflow.configs import layered_config

    with open("config/config.yaml") as _f:
        _default = _yaml.safe_load(_f)
    _given = []
    for _path in workflow.config_settings.configfiles:
        with open(_path) as _f:
            _given.append(_yaml.safe_load(_f))
    _layered = layered_config(_default, _given, workflow.config_settings.config)
    config.clear()
    config.update(_layered)


if "dt_fraction" in config.get("engine", {}):
    raise WorkflowError("config key 'engine.dt_fraction' was renamed 'engine.impact_dt_fraction': it sets only the "
                        "time step of the contact-property impacts (results/engine/contact_properties.csv); the "
                        "simulations' time step is the run spec's 'dt_fraction' (under 'run:')")
validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/engine.smk"
# the studies first: each adds its set of runs to SIMULATIONS, whose rules simulate.smk writes
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/paper_points.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        rules.contact_properties.output,
        rules.fit.output,
        rules.figures.input,
        rules.check_constants.output if "checks" in config else [],
        rules.paper_points_comparison.output if config.get("paper_points_reference") else [],
        rules.reproduction.output,
        rules.captions.output,
    default_target: True
