# JSON schema of a study config (checked by snakemake.utils.validate before any job starts).
# tests/test_pipeline.py checks that the `model` and `dem` properties list exactly the
# fields of analytic.options.ModelOptions and yade_scripts.settings.DemSettings.
$schema: "https://json-schema.org/draft/2020-12/schema"
description: shields-ellipsoid study config
type: object
additionalProperties: false
properties:
  output_dir:
    type: string
    default: results
    description: folder of the tables, figures and analytic curves
  model:
    type: object
    additionalProperties: false
    properties:
      rho_f: {type: number, exclusiveMinimum: 0}
      rho_s: {type: number, exclusiveMinimum: 0}
      nu: {type: number, exclusiveMinimum: 0}
      g: {type: number, exclusiveMinimum: 0}
      r_bed_over_a: {type: number, minimum: 0.05, maximum: 20}
      xi: {type: number, minimum: 0, maximum: 0.5}
      y0_over_2r: {type: number, exclusiveMinimum: 0, maximum: 1}
      kappa: {type: number, exclusiveMinimum: 0, maximum: 1}
      psi_deg: {type: number, minimum: 0, maximum: 89}
      blend_exponent: {type: number, minimum: 0.5, maximum: 10}
      laminar_lift: {type: boolean}
      sphericity_axes: {enum: [per-direction, paper-literal]}
      quadrature_nodes: {type: integer, minimum: 4, maximum: 512}
  dem:
    type: object
    additionalProperties: false
    properties:
      a: {type: number, minimum: 5.0e-4, maximum: 1}
      n_spheres: {type: integer, minimum: 3, maximum: 401}
      bed: {enum: [spheres, cylinders]}
      kn_factor: {type: number, minimum: 100, maximum: 1.0e+8}
      ks_over_kn: {type: number, exclusiveMinimum: 0, maximum: 10}
      friction_deg: {type: [number, "null"], minimum: 0, maximum: 89}
      dt_safety: {type: number, exclusiveMinimum: 0, maximum: 1}
      dt: {type: [number, "null"], exclusiveMinimum: 0}
      damping: {type: number, minimum: 0, exclusiveMaximum: 1}
      settle_time: {type: number, exclusiveMinimum: 0}
      settle_cycles: {type: integer, minimum: 1, maximum: 20}
      protocol: {enum: [bisection, staircase]}
      rel_tol: {type: number, minimum: 1.0e-5, maximum: 0.1}
      tau_start_factor: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      tau_cap_factor: {type: number, exclusiveMinimum: 1, maximum: 100}
      bracket_rel: {type: number, minimum: 1.0e-4, maximum: 0.5}
      trial_time: {type: number, minimum: 1}
      rest_speed: {type: number, exclusiveMinimum: 0, maximum: 0.1}
      rest_window: {type: number, exclusiveMinimum: 0}
      trap_distance: {type: number, exclusiveMinimum: 0, maximum: 1}
      staircase_rel_step: {type: [number, "null"], minimum: 1.0e-5, maximum: 0.5}
      staircase_hold: {type: number, minimum: 0.1}
      check_every: {type: integer, minimum: 1, maximum: 10000}
      max_overlap_ratio: {type: number, exclusiveMinimum: 0, maximum: 1}
      progress_every: {type: number, minimum: 0}
      mode_window: {type: number, exclusiveMinimum: 0, maximum: 10}
  tables:
    type: object
    additionalProperties: false
    required: [shapes, alpha_deg, re_star]
    properties:
      shapes: {$ref: "#/$defs/shapes"}
      alpha_deg: {$ref: "#/$defs/alphas"}
      re_star: {$ref: "#/$defs/re_stars"}
      dem: {type: boolean, default: true}
  diagrams:
    type: object
    additionalProperties: false
    required: [shapes, alpha_deg]
    properties:
      shapes: {$ref: "#/$defs/shapes"}
      alpha_deg: {$ref: "#/$defs/alphas"}
      re_star_min: {type: number, exclusiveMinimum: 0, default: 0.1}
      re_star_max: {type: number, exclusiveMinimum: 0, default: 1500}
      points: {type: integer, minimum: 2, maximum: 100000, default: 300}
      dem_re_star: {$ref: "#/$defs/re_stars_or_empty", default: []}
  convergence:
    type: object
    description: DEM error against run time (rules/convergence.smk)
  stability:
    type: object
    description: stiff and extreme cases (rules/stability.smk)
required: [tables, diagrams]
$defs:
  shape:
    type: object
    additionalProperties: false
    minProperties: 1
    maxProperties: 1
    properties:
      f: {type: number, exclusiveMinimum: 0, maximum: 1}
      sphericity: {type: number, exclusiveMinimum: 0.35, maximum: 1}
  shapes:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/shape"}
  alphas:
    type: array
    minItems: 1
    items: {type: number, minimum: 0, exclusiveMaximum: 90}
  re_stars:
    type: array
    minItems: 1
    items: {type: number, exclusiveMinimum: 0}
  re_stars_or_empty:
    type: array
    items: {type: number, exclusiveMinimum: 0}
