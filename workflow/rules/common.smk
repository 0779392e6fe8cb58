# Shared helpers: the run table (derived once from config), paths, wildcard constraints.
import silodem
import siloflow
from silodem.campaign import check_specs, fill_spec, fmt, run_spec, run_table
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
    return FILL_FILE.format(case=case, chi=fmt(chis[len(chis) // 2]), seed=config["seeds"][0])
