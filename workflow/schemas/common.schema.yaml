$schema: "https://json-schema.org/draft/2020-12/schema"
description: blocks shared by the workflow's config files (config.schema.yaml, paper_points.schema.yaml, sensitivity.schema.yaml)
definitions:
  positive: {type: number, exclusiveMinimum: 0}
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
    uniqueItems: true
  threads_per_simulation: {type: integer, minimum: 1, description: numba threads of each fill and run job}
  analysis:
    type: object
    description: the crossing logs' reduction (siloflow.datasets)
    additionalProperties: false
    properties:
      annulus_width_over_r_fine: {$ref: "#/definitions/positive", description: "width of the orifice's annuli / r_fine"}
      blocks: {type: integer, minimum: 5, description: "blocks of the steady window for the standard errors"}
    required: [annulus_width_over_r_fine, blocks]
  resources:
    type: object
    description: what a fill or run job asks of a cluster (SLURM executor)
    additionalProperties: false
    properties:
      simulate_runtime_min: {type: integer, minimum: 1, description: "wall time limit [min]"}
      simulate_mem_mb: {type: integer, minimum: 100, description: "memory [MB]"}
    required: [simulate_runtime_min, simulate_mem_mb]
