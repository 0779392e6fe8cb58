# Shared helpers of the workflow.
import silodem

# Snakemake does not track imported code: every result that depends on the engine's physics
# is a function of this constant, which the engine bumps whenever its results change.
RESULTS_VERSION = silodem.RESULTS_VERSION


wildcard_constraints:
    case="|".join(config["cases"]),
