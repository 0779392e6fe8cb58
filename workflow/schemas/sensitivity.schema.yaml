$schema: "https://json-schema.org/draft/2020-12/schema"
description: one-factor-at-a-time sensitivity study around a base run spec (config/sensitivity.yaml)
type: object
additionalProperties: false
properties:
  results_dir: {type: string, description: "folder of the study's outputs (default results/sensitivity)"}
  base:
    type: object
    description: silodem run-spec keys of the base point (checked by silodem.spec.load_spec)
  seeds:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 2
    uniqueItems: true
  factors:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        label: {type: string}
        base: {type: string, description: the base point's level of this factor, as shown}
        levels:
          type: object
          minProperties: 1
          propertyNames: {pattern: "^[A-Za-z0-9._]+$"}
          additionalProperties: {type: object, description: run-spec keys merged over the base}
      required: [label, base, levels]
  analysis: {$ref: "common.schema.yaml#/definitions/analysis"}
  threads_per_simulation: {$ref: "common.schema.yaml#/definitions/threads_per_simulation"}
  resources: {$ref: "common.schema.yaml#/definitions/resources"}
required: [base, seeds, factors, analysis, threads_per_simulation, resources]
