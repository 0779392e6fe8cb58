$schema: "https://json-schema.org/draft/2020-12/schema"
description: configuration of the silo-discharge reproduction workflow
type: object
additionalProperties: false
definitions:
  positive: {$ref: "common.schema.yaml#/definitions/positive"}
  case:
    type: object
    additionalProperties: false
    properties:
      silo_radius: {$ref: "#/definitions/positive"}
      fill_height: {$ref: "#/definitions/positive"}
      n_particles: {type: integer, minimum: 1}
      density: {$ref: "#/definitions/positive"}
      r_fine: {$ref: "#/definitions/positive"}
      r_coarse: {$ref: "#/definitions/positive"}
      chi_f:
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        minItems: 1
        uniqueItems: true
      orifice_radius:
        type: array
        items: {$ref: "#/definitions/positive"}
        minItems: 1
        uniqueItems: true
      run:
        type: object
        description: run-spec keys for this case only, merged over the shared run keys
    required: [silo_radius, chi_f, orifice_radius]
    oneOf:
      - required: [fill_height]
      - required: [n_particles]
properties:
  campaign:
    type: object
    description: the sweep per case (A, B)
    additionalProperties: false
    properties:
      A: {$ref: "#/definitions/case"}
      B: {$ref: "#/definitions/case"}
    minProperties: 1
  seeds: {$ref: "common.schema.yaml#/definitions/seeds"}
  threads_per_simulation: {$ref: "common.schema.yaml#/definitions/threads_per_simulation"}
  run:
    type: object
    description: silodem run-spec keys shared by every run (validated by silodem.spec)
  analysis: {$ref: "common.schema.yaml#/definitions/analysis"}
  engine:
    type: object
    additionalProperties: false
    properties:
      impact_speed: {$ref: "#/definitions/positive"}
      impact_dt_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        description: time step of the contact-property impacts (results/engine/contact_properties.csv) as a fraction of the contact time; the simulations' time step is the run spec's dt_fraction
    required: [impact_speed, impact_dt_fraction]
  checks:
    type: object
    description: CI bands for the fitted constants and the paper's qualitative claims
    additionalProperties: false
    properties:
      bands:
        type: object
        additionalProperties:
          type: array
          items: {type: number}
          minItems: 2
          maxItems: 2
      reference:
        type: object
        description: regression reference of this campaign over several seeds (rule reference; siloflow.reference)
        additionalProperties: false
        properties:
          dir: {type: string, description: "folder of constants.csv, flow_rates.csv, mean_ratio.csv"}
          band_sd: {type: number, minimum: 3, maximum: 5, description: "band half-width in seed SDs (x sqrt(1 + 1/n))"}
          constants:
            type: array
            items: {type: string}
            minItems: 1
            uniqueItems: true
        required: [dir, band_sd, constants]
      claims:
        type: object
        additionalProperties: false
        properties:
          w_increases_with_chi_f: {type: boolean}
          max_velocity_spread:
            description: "largest spread of V_c / sqrt(2 g R) across chi_f: one number, or one per case"
            oneOf:
              - {type: number, minimum: 0}
              - type: object
                additionalProperties: false
                minProperties: 1
                properties:
                  A: {type: number, minimum: 0}
                  B: {type: number, minimum: 0}
          fine_fraction_max_pull: {type: number, minimum: 0}
          fine_fraction_cases:
            type: array
            items: {enum: [A, B]}
            minItems: 1
            uniqueItems: true
  resources: {$ref: "common.schema.yaml#/definitions/resources"}
  sensitivity_config:
    type: string
    description: the sensitivity study's own config file (default config/sensitivity.yaml)
  paper_points_config:
    type: string
    description: the paper-points campaign's own config file (default config/paper_points.yaml)
  paper_points_reference:
    type: [string, "null"]
    description: folder of the paper points overlaid on Figs. 2, 5-8 (points.csv, points_A.nc, points_B.nc); null for none
  seed_scatter_reference:
    type: [string, "null"]
    description: "seed reference (constants.csv, flow_rates.csv) whose relative seed scatter the claim checks and the reproduction table add to one seed's errors; null for block errors only"
required: [campaign, seeds, threads_per_simulation, run, analysis, engine, resources]
