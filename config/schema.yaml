# JSON schema of a study config: the one place for its keys, types and ranges.
# scripts/plan.py resolve() checks a config against it (and fills the defaults) before any
# job starts, with one line per error naming the key, the value and what is allowed.
# The `model` and `dem` properties mirror the declared fields of analytic.options.ModelOptions
# and yade_scripts.engine.settings.DemSettings: tests/test_config.py checks that every key,
# type, range and allowed value here equals the code's (analytic.validation.json_schema).
$schema: "https://json-schema.org/draft/2020-12/schema"
description: shields-ellipsoid study config
type: object
additionalProperties: false
properties:
  output_dir:
    type: string
    minLength: 1
    default: results
    description: folder of every output of the study (tables, figures, DEM cases, logs)
  case_store:
    type: [string, "null"]
    default: null
    description: folder of the finished DEM case records, found again by name (null - output_dir/dem/cases); studies that share it share their finished cases
  sections:
    type: [array, "null"]
    default: null
    uniqueItems: true
    items: {enum: [tables, diagrams, comparison, ensemble, natural, levers]}
    description: "the study sections that run (null - those the overlays name; all of them when no overlay names one)"
  worker:
    type: object
    additionalProperties: false
    default: {}
    description: how a DEM batch runs its YADE worker (scripts/dem_batch.py); changes no result
    properties:
      retries: {type: integer, minimum: 0, maximum: 10, default: 2, description: "a worker that dies without a record is started again this many times before the case is recorded failed"}
      case_timeout_s: {type: number, exclusiveMinimum: 0, maximum: 1.0e+6, default: 600, description: "a worker that writes no record for this long [s] is stopped (a hang) and counts as died"}
      retry_failed: {type: boolean, default: true, description: "a batch that runs again reruns its cases recorded failed or unstable (false - keeps their records)"}
  model:
    type: object
    additionalProperties: false
    properties:
      fluid: {enum: [air, water]}
      rho_f: {type: [number, "null"], exclusiveMinimum: 0}
      rho_s: {type: [number, "null"], exclusiveMinimum: 0}
      nu: {type: [number, "null"], exclusiveMinimum: 0}
      g: {type: number, exclusiveMinimum: 0}
      r_bed_over_a: {type: number, minimum: 0.05, maximum: 20}
      profile: {enum: [continuous, paper]}
      regime: {enum: [auto, laminar, turbulent]}
      xi: {type: number, minimum: 0, maximum: 0.5}
      y0_over_2r: {type: number, exclusiveMinimum: 0, maximum: 1}
      kappa: {type: number, exclusiveMinimum: 0, maximum: 1}
      log_datum: {enum: [virtual, tops]}
      velocity_average: {enum: [area, square]}
      drag_correction: {enum: [none, standard-sphere]}
      psi_deg: {type: number, minimum: 0, maximum: 89}
      blend_exponent: {type: number, minimum: 0.5, maximum: 10}
      lift: {enum: [auto, inertial, full, none]}
      laminar_lift: {type: boolean}
      sphericity_axes: {enum: [per-direction, paper-literal]}
      added_mass: {enum: [auto, always, never]}
      relative_velocity: {type: boolean}
      quadrature_nodes: {type: integer, minimum: 4, maximum: 512}
  dem:
    $ref: "#/$defs/dem"
  tables:
    type: object
    additionalProperties: false
    required: [shapes, alpha_deg, re_star]
    properties:
      shapes: {$ref: "#/$defs/shapes"}
      alpha_deg: {$ref: "#/$defs/alphas"}
      yaw_deg: {$ref: "#/$defs/yaws", default: [0]}
      re_star: {$ref: "#/$defs/re_stars"}
      dem: {type: boolean, default: true}
      add_shapes: {$ref: "#/$defs/shapes", description: appended to shapes (add one shape without copying the list)}
      add_alpha_deg: {$ref: "#/$defs/alphas", description: appended to alpha_deg}
      add_yaw_deg: {$ref: "#/$defs/yaws", description: appended to yaw_deg}
      add_re_star: {$ref: "#/$defs/re_stars", description: appended to re_star}
  diagrams:
    type: object
    additionalProperties: false
    required: [shapes, alpha_deg]
    properties:
      shapes: {$ref: "#/$defs/shapes"}
      alpha_deg: {$ref: "#/$defs/alphas"}
      yaw_deg: {$ref: "#/$defs/yaws", default: [0]}
      add_shapes: {$ref: "#/$defs/shapes", description: appended to shapes}
      add_alpha_deg: {$ref: "#/$defs/alphas", description: appended to alpha_deg}
      add_yaw_deg: {$ref: "#/$defs/yaws", description: appended to yaw_deg}
      add_dem_re_star: {$ref: "#/$defs/re_stars", description: appended to dem_re_star}
      add_versus_f_re_star: {$ref: "#/$defs/re_stars", description: appended to versus_f_re_star}
      re_star_min: {type: number, exclusiveMinimum: 0, default: 0.1}
      re_star_max: {type: number, exclusiveMinimum: 0, default: 1500}
      points: {type: integer, minimum: 2, maximum: 100000, default: 300}
      dem_re_star: {$ref: "#/$defs/re_stars_or_empty", default: []}
      versus_f_re_star: {$ref: "#/$defs/re_stars_or_empty", default: []}
  comparison:
    type: object
    additionalProperties: false
    description: the comparison tables (tables/shields_comparison.{csv,md}), at every diagrams.dem_re_star
    properties:
      shapes: {$ref: "#/$defs/inclined_shapes", default: []}
  replicas:
    type: object
    additionalProperties: false
    description: replicas of every table cell with a perturbed start (yade_scripts/engine/realisation.py Perturbation)
    properties:
      k: {type: integer, minimum: 1, maximum: 100, default: 5, description: replicas of a cell (the cell itself is the first)}
      near_sphere_f: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.8, description: "shapes with f >= this run one replica: their spread is below the bisection tolerance"}
      position: {type: number, minimum: 0, maximum: 0.01, default: 1.0e-4, description: "largest offset of the start centre [a]"}
      angle_deg: {type: number, minimum: 0, maximum: 1, default: 0.01, description: "largest offset of the start angles [deg]"}
  reproduce:
    type: object
    additionalProperties: false
    description: the check of a rerun against committed results (snakemake reproduce; scripts/reproduce.py)
    properties:
      reference: {type: [string, "null"], default: null, description: "thresholds.csv of the committed results to compare with (null - the check is not planned)"}
  ensemble:
    type: [object, "null"]
    default: null
    additionalProperties: false
    description: realisations of orientation and pocket (rules/ensemble.smk, scripts/ensemble.py); null - none
    required: [shapes, re_star, beds, n, seed, sampler]
    properties:
      shapes: {$ref: "#/$defs/shapes"}
      re_star: {$ref: "#/$defs/re_stars"}
      beds: {type: array, minItems: 1, uniqueItems: true, items: {enum: [row, random]}}
      n: {type: integer, minimum: 1, maximum: 1000000, description: realisations per shape and bed (each at every re_star)}
      run_n: {type: [integer, "null"], minimum: 1, default: null, description: "run only the first run_n of the n realisations (a prefix of the same sequence); null - all"}
      seed: {type: integer, minimum: 0, maximum: 4294967295, description: seed of the sampler and of every random bed}
      sampler: {enum: [halton, sobol, random], description: "scrambled Halton or Sobol (scipy.stats.qmc), or numpy's pseudo-random generator"}
      alpha_max_deg: {type: number, minimum: 0, exclusiveMaximum: 90, default: 35}
      batch_size: {type: integer, minimum: 1, maximum: 100000, default: 20, description: realisations per DEM batch (one Slurm job)}
      bootstrap: {type: integer, minimum: 100, maximum: 100000, default: 2000, description: bootstrap resamples of the confidence intervals}
      random_bed:
        type: object
        additionalProperties: false
        properties:
          size_ratio: {type: number, minimum: 0.25, maximum: 4}
          jitter: {type: number, minimum: 0, maximum: 0.5}
          jitter_y: {type: number, minimum: 0, maximum: 0.5}
          half_width: {type: number, minimum: 2, maximum: 20}
          x_min: {type: number, minimum: -40, maximum: -2}
          x_max: {type: number, minimum: 3, maximum: 40}
      dem: {$ref: "#/$defs/dem"}
  natural_bed:
    type: object
    additionalProperties: false
    description: "the deposited beds' grains, box and numerics (yade_scripts/natural/spec.py BedSpec, which checks the production minima plan_x, plan_z >= 20 and depth >= 4 D50 unless natural_beds.small)"
    properties:
      shape: {enum: [sphere, spheroid]}
      f: {type: number, minimum: 0.25, maximum: 1}
      f_sd: {type: number, minimum: 0, maximum: 0.5}
      f_min: {type: number, minimum: 0.25, maximum: 1}
      d50: {type: number, exclusiveMinimum: 0, maximum: 1}
      size_distribution: {enum: [lognormal, uniform]}
      sigma_g: {type: number, minimum: 1, maximum: 4}
      trunc_sigmas: {type: number, minimum: 0.5, maximum: 5}
      size_spread: {type: number, minimum: 0, exclusiveMaximum: 1}
      rho_s: {type: number, exclusiveMinimum: 0}
      plan_x: {type: number, exclusiveMinimum: 0, maximum: 400}
      plan_z: {type: number, exclusiveMinimum: 0, maximum: 400}
      depth: {type: number, exclusiveMinimum: 0, maximum: 100}
      floor_diameter: {type: number, minimum: 0.5, maximum: 2}
      floor_jitter: {type: number, minimum: 0, maximum: 0.5}
      seed: {type: integer, minimum: 0, maximum: 9223372036854775807}
      friction_deg: {type: number, minimum: 0, maximum: 89}
      kn_factor: {type: number, minimum: 100, maximum: 1.0e+08}
      member_spacing: {type: number, minimum: 0.05, maximum: 2}
      dt_safety: {type: number, exclusiveMinimum: 0, maximum: 1}
      damping: {type: number, minimum: 0, exclusiveMaximum: 1}
      rain_fraction: {type: number, minimum: 0.01, maximum: 0.3}
      settle_ratio: {type: number, exclusiveMinimum: 0, maximum: 0.01}
      max_time: {type: number, minimum: 1, maximum: 1.0e+06}
  natural_bed_stats:
    type: object
    additionalProperties: false
    description: how a bed is measured (yade_scripts/natural/stats.py StatsOptions)
    properties:
      grid: {type: number, minimum: 0.005, maximum: 0.5}
      contact_tol: {type: number, minimum: 0, maximum: 0.1}
      floor_margin: {type: number, minimum: 0, maximum: 10}
      surface_margin: {type: number, minimum: 0, maximum: 10}
      visible_min: {type: number, exclusiveMinimum: 0, maximum: 1}
      shelter_length: {type: number, minimum: 0, maximum: 20}
      area_cells: {type: integer, minimum: 8, maximum: 400}
  natural_beds:
    type: object
    additionalProperties: false
    description: "the deposited beds of the study: every shape (natural_bed fields it replaces) on every seed (rules/natural_bed.smk)"
    properties:
      shapes: {type: array, default: [], items: {type: object, minProperties: 1}, description: "natural_bed fields per bed kind, e.g. {shape: spheroid, f: 0.7}"}
      seeds: {type: array, default: [], uniqueItems: true, items: {type: integer, minimum: 0, maximum: 9223372036854775807}}
      small: {type: boolean, default: false, description: "beds below the production minima (tests: a few hundred grains)"}
  natural:
    type: [object, "null"]
    additionalProperties: false
    description: "surface grains of the deposited beds tested in place (rules/natural_bed.smk, scripts/natural.py); null - none"
    required: [re_star, n_grains]
    properties:
      re_star: {$ref: "#/$defs/re_stars", description: "Re* of the bed, u* D50 / nu"}
      n_grains: {type: integer, minimum: 1, maximum: 1000000, description: "test grains per bed and option set: the first n of the bed's pick order"}
      options:
        type: array
        minItems: 1
        default: [{name: default}]
        description: "the option sets compared, each on the same grains (a name and natural option fields; the others take their defaults)"
        items: {$ref: "#/$defs/natural_options"}
      batch_size: {type: integer, minimum: 1, maximum: 100000, default: 20, description: test grains per DEM batch (one YADE process, one Slurm job)}
      bootstrap: {type: integer, minimum: 100, maximum: 100000, default: 2000, description: bootstrap resamples of the confidence intervals}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1, description: seed of the bootstrap}
      reference: {type: [string, "null"], default: results/ensemble/ensemble/quantiles.csv, description: "the monolayer ensemble's quantiles.csv drawn for reference in the figure (null - none; a missing file is left out)"}
      dem: {$ref: "#/$defs/dem"}
  convergence:
    type: object
    description: DEM error against run time (rules/convergence.smk, yade_scripts/studies/convergence.py)
    additionalProperties: false
    required: [re_star, cases, knobs, reference]
    properties:
      re_star: {type: number, exclusiveMinimum: 0}
      cases:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [f]
          properties:
            f: {type: number, exclusiveMinimum: 0, maximum: 1}
            alpha_deg: {type: number, minimum: 0, exclusiveMaximum: 90}
            reference: {enum: [auto, analytic, clump]}
      knobs:
        description: a list of one-key mappings, so an overlay that lists knobs replaces all of them
        type: array
        items:
          type: object
          minProperties: 1
          maxProperties: 1
          additionalProperties: false
          properties:
            n_spheres: {type: array, minItems: 1, items: {type: integer, minimum: 3, maximum: 401}}
            dt_safety: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0, maximum: 1}}
            kn_factor: {type: array, minItems: 1, items: {type: number, minimum: 100, maximum: 1.0e+8}}
            rel_tol: {type: array, minItems: 1, items: {type: number, minimum: 1.0e-5, maximum: 0.1}}
            trial_time: {type: array, minItems: 1, items: {type: number, minimum: 1, maximum: 1.0e+5}}
            staircase_rel_step: {type: array, minItems: 1, items: {type: number, minimum: 1.0e-5, maximum: 0.5}}
            damping: {type: array, minItems: 1, items: {type: number, minimum: 0, exclusiveMaximum: 1}}
      reference:
        type: object
        additionalProperties: false
        required: [n_spheres]
        properties:
          n_spheres: {type: array, minItems: 1, items: {type: integer, minimum: 3, maximum: 401}}
          dem: {$ref: "#/$defs/dem"}
  lsdem:
    type: object
    description: "the level-set grain against the clump references (rules/lsdem.smk, yade_scripts/studies/lsdem_reference.py)"
    additionalProperties: false
    required: [runs]
    properties:
      re_star: {type: number, exclusiveMinimum: 0, default: 1}
      runs:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [nodes]
          properties:
            nodes: {type: array, minItems: 1, items: {type: integer, minimum: 16, maximum: 20000}}
            grain_cells: {type: integer, minimum: 10, maximum: 2000, default: 100}
            bed_cells: {type: integer, minimum: 5, maximum: 2000, default: 50}
            cases: {type: array, minItems: 1, items: {enum: [f1_a0, f0.5_a0, f0.5_a35, f0.25_a0, f0.25_a35]}}
  crosscheck:
    type: object
    description: "the same cells through YADE and LIGGGHTS (rules/crosscheck.smk, yade_scripts/studies/crosscheck.py)"
    additionalProperties: false
    required: [engines, re_star, shapes]
    properties:
      engines: {type: array, minItems: 1, uniqueItems: true, items: {enum: [yade, liggghts]}}
      re_star: {$ref: "#/$defs/re_stars"}
      shapes: {$ref: "#/$defs/inclined_shapes"}
  levers:
    type: object
    description: "each lever of the DEM's step count undone on its own, in steps and in threshold change (rules/levers.smk, yade_scripts/studies/levers.py)"
    additionalProperties: false
    required: [shapes, variants]
    properties:
      re_star: {type: number, exclusiveMinimum: 0, default: 1}
      reference: {type: string, minLength: 1, default: default, description: "the variant every change is measured against (it changes no dem setting)"}
      shapes: {type: array, minItems: 1, items: {$ref: "#/$defs/inclined_shape"}}
      variants:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [name, lever, dem]
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9_-]+$", description: "names the variant's rows and jobs"}
            lever: {type: string, minLength: 1, description: "the lever this variant stands for, undone or changed"}
            dem: {$ref: "#/$defs/dem"}
  fluids:
    type: object
    description: air against water, and the DEM's damping (rules/fluids.smk, yade_scripts/studies/fluids.py)
    additionalProperties: false
    required: [re_star, fluids, shapes, damping, damping_shapes, damping_re_star]
    properties:
      re_star: {$ref: "#/$defs/re_stars_or_empty"}
      fluids: {type: array, items: {enum: [air, water]}, uniqueItems: true}
      shapes: {$ref: "#/$defs/inclined_shapes"}
      damping: {type: array, items: {type: number, minimum: 0, exclusiveMaximum: 1}}
      damping_shapes: {$ref: "#/$defs/inclined_shapes"}
      damping_re_star: {$ref: "#/$defs/re_stars_or_empty"}
  stability:
    type: object
    description: stiff and extreme cases (rules/stability.smk, yade_scripts/studies/stability.py)
    additionalProperties: false
    required: [re_star, stiffness, extreme_shapes, small_grain, re_star_extremes, rest]
    properties:
      re_star: {type: number, exclusiveMinimum: 0}
      stiffness:
        type: object
        additionalProperties: false
        required: [shapes, kn_multipliers]
        properties:
          shapes: {$ref: "#/$defs/inclined_shapes"}
          kn_multipliers: {type: array, items: {type: number, exclusiveMinimum: 0}}
          dem: {$ref: "#/$defs/dem"}
      extreme_shapes: {$ref: "#/$defs/inclined_shapes"}
      small_grain:
        type: object
        additionalProperties: false
        required: [a, shapes]
        properties:
          a: {type: number, minimum: 5.0e-4, maximum: 1}
          shapes: {$ref: "#/$defs/inclined_shapes"}
      re_star_extremes:
        type: object
        additionalProperties: false
        required: [re_star, shapes]
        properties:
          re_star: {$ref: "#/$defs/re_stars_or_empty"}
          shapes: {$ref: "#/$defs/inclined_shapes"}
      rest:
        type: object
        additionalProperties: false
        required: [shapes, hold_time]
        properties:
          shapes: {$ref: "#/$defs/inclined_shapes"}
          hold_time: {type: number, exclusiveMinimum: 0}
required: [tables, diagrams]
$defs:
  dem:
    type: object
    additionalProperties: false
    properties:
      engine: {enum: [yade, liggghts]}
      a: {type: number, minimum: 5.0e-4, maximum: 1}
      n_spheres: {type: integer, minimum: 3, maximum: 401}
      bed: {enum: [spheres, cylinders]}
      body: {enum: [clump, levelset]}
      motion: {enum: [auto, planar, 3d]}
      ls_nodes: {type: integer, minimum: 16, maximum: 20000}
      ls_grain_cells: {type: integer, minimum: 10, maximum: 2000}
      ls_bed_cells: {type: integer, minimum: 5, maximum: 2000}
      kn_factor: {type: number, minimum: 100, maximum: 1.0e+08}
      ks_over_kn: {type: number, exclusiveMinimum: 0, maximum: 10}
      friction_deg: {type: [number, "null"], minimum: 0, maximum: 89}
      dt_safety: {type: number, exclusiveMinimum: 0, maximum: 1}
      dt: {type: [number, "null"], exclusiveMinimum: 0}
      damping: {type: number, minimum: 0, exclusiveMaximum: 1}
      settle_time: {type: number, exclusiveMinimum: 0, maximum: 1.0e+04}
      settle_cycles: {type: integer, minimum: 1, maximum: 20}
      protocol: {enum: [bisection, staircase]}
      ramp_time: {type: number, minimum: 0, maximum: 1000}
      ramp_shape: {enum: [linear, geometric]}
      rel_tol: {type: number, minimum: 1.0e-5, maximum: 0.1}
      tau_start_factor: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      tau_cap_factor: {type: number, exclusiveMinimum: 1, maximum: 100}
      bracket_rel: {type: number, minimum: 1.0e-4, maximum: 0.5}
      bracket_growth: {type: number, minimum: 0.001, maximum: 1}
      passage: {enum: [crest, next-pocket]}
      trial_time: {type: number, minimum: 1, maximum: 1.0e+05}
      rest_speed: {type: number, exclusiveMinimum: 0, maximum: 0.1}
      rest_window: {type: number, exclusiveMinimum: 0, maximum: 1000}
      trap_distance: {type: number, exclusiveMinimum: 0, maximum: 1}
      staircase_rel_step: {type: [number, "null"], minimum: 1.0e-5, maximum: 0.5}
      staircase_hold: {type: number, minimum: 0.1, maximum: 1.0e+05}
      rotation_tolerance_deg: {type: number, exclusiveMinimum: 0, maximum: 90}
      mode_window: {type: number, exclusiveMinimum: 0, maximum: 10}
      flow_refresh: {type: number, minimum: 0, maximum: 0.1}
      chunk_time: {type: number, minimum: 0, maximum: 10}
      chunk_path: {type: number, minimum: 1.0e-5, maximum: 0.1}
      check_every: {type: integer, minimum: 1, maximum: 10000}
      max_overlap_ratio: {type: number, exclusiveMinimum: 0, maximum: 1}
      progress_every: {type: number, minimum: 0, maximum: 1.0e+06}
  natural_options:
    type: object
    additionalProperties: false
    required: [name]
    properties:
      name: {type: string, pattern: "^[a-z0-9][a-z0-9-]*$", description: "the option set's name in case names and tables"}
      datum: {enum: [displacement, mean, crest]}
      ks_basis: {enum: [d84, roughness]}
      ks_factor: {type: number, exclusiveMinimum: 0, maximum: 100}
      shelter: {enum: [exposed, none]}
      exposed_average: {enum: [square, area]}
      members: {enum: [bed, engine]}
      reach: {type: number, minimum: 2, maximum: 10}
      sublayer: {enum: [none, linear]}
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
  inclined_shape:
    type: object
    additionalProperties: false
    required: [f]
    properties:
      f: {type: number, exclusiveMinimum: 0, maximum: 1}
      alpha_deg: {type: number, minimum: 0, exclusiveMaximum: 90}
  inclined_shapes:
    type: array
    items: {$ref: "#/$defs/inclined_shape"}
  alphas:
    type: array
    minItems: 1
    items: {type: number, minimum: 0, exclusiveMaximum: 90}
  yaws:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, minimum: 0, exclusiveMaximum: 180}
    description: "yaw of the grain's axis out of the flow plane [deg]; 0 - in the plane (planar motion), > 0 - the grain is free in 3D"
  re_stars:
    type: array
    minItems: 1
    items: {type: number, exclusiveMinimum: 0}
  re_stars_or_empty:
    type: array
    items: {type: number, exclusiveMinimum: 0}
