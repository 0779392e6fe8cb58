# Shared helpers: the run table (derived once from config), paths, wildcard constraints, and
# the record of a set of simulations (rules in simulate.smk).
import os
from dataclasses import dataclass, field
from typing import Callable

import silodem
import siloflow
from siloflow.captions import FIGURE_ROWS as CAPTIONED
from siloflow.campaign import check_specs, fill_spec, path_number, run_spec, run_table
from siloflow.tracking import Untracked, fill_result_spec, run_result_spec
from silodem.spec import SpecError

# Snakemake does not track imported code: every result that depends on the engine's physics
# gets this constant as a parameter, and the engine bumps it whenever its results change.
RESULTS_VERSION = silodem.RESULTS_VERSION
ANALYSIS_VERSION = siloflow.ANALYSIS_VERSION
CASES = list(config["campaign"])


RUNS = run_table(config)
# Every run's spec is checked now, when the workflow is planned (snakemake -n too), not when
# its job starts: the error names the run and the key.
try:
    check_specs(config)
except SpecError as exc:
    raise WorkflowError(str(exc)) from None


wildcard_constraints:
    case="|".join(CASES),
    chi=r"[0-9]+(\.[0-9]+)?(e-?[0-9]+)?",
    R=r"[0-9]+(\.[0-9]+)?(e-?[0-9]+)?",
    seed=r"[0-9]+",


def runs_of(case):
    return [r for r in RUNS if r["case"] == case]


def spec_of(w):
    return run_spec(w.case, config["campaign"][w.case], config["run"], float(w.chi), float(w.R), int(w.seed))


def fill_spec_of(w):
    return fill_spec(w.case, config["campaign"][w.case], config["run"], float(w.chi), int(w.seed))


def untracked_spec(spec_of):
    """A params function: the job's whole spec (``spec_of(wildcards)``), passed to its script
    and not recorded by Snakemake (siloflow.tracking)."""
    return lambda w: Untracked(spec_of(w))


def recorded_spec(spec_of, part):
    """A params function: ``part`` (fill_result_spec or run_result_spec) of the job's spec,
    what Snakemake records and compares (siloflow.tracking)."""
    return lambda w: part(spec_of(w))


RUN_FILE = "results/runs/{case}/chi{chi}_R{R}_s{seed}.nc"
FILL_FILE = "results/fills/{case}/chi{chi}_s{seed}.fill"


def snapshot_fill(w):
    """Fig. 1(c): the settled fill of case B (else the last case) at its middle chi_f."""
    case = "B" if "B" in CASES else CASES[-1]
    chis = config["campaign"][case]["chi_f"]
    return FILL_FILE.format(case=case, chi=path_number(chis[len(chis) // 2]), seed=config["seeds"][0])


@dataclass
class Simulations:
    """One set of runs, each a settled fill and a discharge from it, made by the rule pair of
    simulate.smk (fill_rule, run_rule).  Path patterns carry the set's wildcards; fill_spec
    and run_spec map a job's wildcards to its silodem spec; fill_of_run gives the fill a run
    starts from (a pattern or a function of the wildcards); resources: the config block."""
    fill_rule: str
    run_rule: str
    fill_file: str
    run_file: str
    fill_log: str
    run_log: str
    fill_benchmark: str
    run_benchmark: str
    fill_spec: Callable
    run_spec: Callable
    fill_of_run: object
    threads: int
    resources: dict
    priority: object = 0
    fill_constraints: dict = field(default_factory=dict)
    run_constraints: dict = field(default_factory=dict)


def named_simulations(prefix, folder, runs, fill_of_run, fill_names, study_config, priority=0):
    """The Simulations of a study whose runs are named (``runs``: {name: row with 'spec'}),
    under ``folder``: rules PREFIX_fill and PREFIX_run, files fills/NAME.fill and
    runs/NAME.nc, logs and benchmarks per rule; ``fill_names``: the names of the fills made."""
    def spec(w):
        return runs[w.name]["spec"]
    return Simulations(
        fill_rule=f"{prefix}_fill", run_rule=f"{prefix}_run",
        fill_file=f"{folder}/fills/{{name}}.fill", run_file=f"{folder}/runs/{{name}}.nc",
        fill_log=f"{folder}/logs/fill/{{name}}.log", run_log=f"{folder}/logs/run/{{name}}.log",
        fill_benchmark=f"{folder}/benchmarks/fill/{{name}}.tsv",
        run_benchmark=f"{folder}/benchmarks/run/{{name}}.tsv",
        fill_spec=spec, run_spec=spec, fill_of_run=fill_of_run,
        threads=study_config["threads_per_simulation"], resources=study_config["resources"],
        priority=priority, fill_constraints=dict(name="|".join(sorted(fill_names))),
        run_constraints=dict(name="|".join(sorted(runs))))


def load_study(name, config_file, schema, table):
    """(study config, {run name: row of ``table(config)``}, None) of a study's config file,
    validated against ``schema``; or (None, None, the failing input function of
    study_config_error) when the file cannot be used."""
    import yaml
    from snakemake.utils import validate as validate_study

    try:
        with open(config_file) as f:
            study = yaml.safe_load(f)
        validate_study(study, schema)
        return study, {r["name"]: r for r in table(study)}, None
    except (OSError, yaml.YAMLError, WorkflowError, ValueError) as exc:
        return None, None, study_config_error(name, config_file, exc)


def study_config_error(name, config_file, exc):
    """The one-line error of a study whose config cannot be used: raised by the study's
    target rule when it is asked for, so that it never blocks another target."""
    message = f"the {name} config {config_file} cannot be used: {exc}"

    def fail(wildcards):
        raise WorkflowError(message)
    return fail


#: Every set of simulations the workflow can make; each study appends its own.
SIMULATIONS = [
    Simulations(
        fill_rule="fill", run_rule="simulate", fill_file=FILL_FILE, run_file=RUN_FILE,
        fill_log="results/logs/fill/{case}_chi{chi}_s{seed}.log",
        run_log="results/logs/simulate/{case}_chi{chi}_R{R}_s{seed}.log",
        fill_benchmark="results/benchmarks/fill/{case}_chi{chi}_s{seed}.tsv",
        run_benchmark="results/benchmarks/simulate/{case}_chi{chi}_R{R}_s{seed}.tsv",
        fill_spec=fill_spec_of, run_spec=spec_of, fill_of_run=FILL_FILE,
        threads=config["threads_per_simulation"], resources=config["resources"]),
]


def caption_of(name):
    """A figure's report caption: the one generated with our numbers beside the paper's
    (rule captions, in the working directory) where the reproduction table has rows for the
    figure, else its description in workflow/report/."""
    return os.path.abspath(f"results/report/{name}.rst") if name in CAPTIONED else f"../report/{name}.rst"
