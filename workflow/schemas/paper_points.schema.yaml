$schema: "https://json-schema.org/draft/2020-12/schema"
description: the paper's own simulations at its scale (config/paper_points.yaml)
type: object
additionalProperties: false
definitions:
  chi_list:
    type: array
    items: {type: number, minimum: 0, maximum: 1}
    minItems: 1
    uniqueItems: true
properties:
  results_dir: {type: string, description: "folder of the outputs (default results/paper_points)"}
  seeds: {$ref: "common.schema.yaml#/definitions/seeds"}
  threads_per_simulation: {$ref: "common.schema.yaml#/definitions/threads_per_simulation"}
  run: {type: object, description: silodem run-spec keys shared by every run}
  points:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        label: {type: string}
        chi_f: {$ref: "#/definitions/chi_list"}
        spec: {type: object, description: "silodem run-spec keys of the point (checked by silodem.spec.load_spec)"}
      required: [label, chi_f, spec]
  extra:
    type: object
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        label: {type: string}
        point: {type: string, description: the point whose spec this run starts from}
        chi_f: {type: number, minimum: 0, maximum: 1}
        seeds: {$ref: "common.schema.yaml#/definitions/seeds", description: "the seeds this run has (default: the config's)"}
        spec: {type: object, description: run-spec keys merged over the point's}
      required: [label, point, chi_f, spec]
  analysis: {$ref: "common.schema.yaml#/definitions/analysis"}
  resources: {$ref: "common.schema.yaml#/definitions/resources"}
required: [seeds, threads_per_simulation, run, points, analysis, resources]
