$schema: "https://json-schema.org/draft/2020-12/schema"
description: configuration of the silo-discharge reproduction workflow
type: object
additionalProperties: false
properties:
  cases:
    type: array
    items: {type: string, enum: [A, B]}
    minItems: 1
    uniqueItems: true
  engine:
    type: object
    additionalProperties: false
    properties:
      impact_speed: {type: number, exclusiveMinimum: 0}
      dt_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.1}
    required: [impact_speed, dt_fraction]
required: [cases, engine]
