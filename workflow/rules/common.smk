# Shared helpers: the run table (derived once from config), paths, wildcard constraints, and
# the record of a set of simulations (rules in simulate.smk).
from dataclasses import dataclass, field
from typing import Callable

import silodem
import siloflow
from siloflow.campaign import check_specs, fill_spec, path_number, run_spec, run_table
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
