# The resolved config of a study run (python -m scripts.plan): defaults, overlays and
# --config overrides merged and checked. Every step of the run reads this file.
comparison:
  shapes:
  - alpha_deg: 0
    f: 1.0
  - alpha_deg: 0
    f: 0.5
  - alpha_deg: 25
    f: 0.5
  - alpha_deg: 0
    f: 0.25
  - alpha_deg: 25
    f: 0.25
convergence:
  cases:
  - alpha_deg: 0
    f: 1.0
  - alpha_deg: 0
    f: 0.9
  - alpha_deg: 0
    f: 0.5
    reference: clump
  - alpha_deg: 35
    f: 0.5
    reference: clump
  - alpha_deg: 0
    f: 0.25
    reference: clump
  - alpha_deg: 35
    f: 0.25
    reference: clump
  knobs:
  - n_spheres:
    - 11
    - 21
    - 41
    - 81
    - 161
  - dt_safety:
    - 0.05
    - 0.1
    - 0.25
    - 0.5
    - 1.0
  - kn_factor:
    - 100.0
    - 1000.0
    - 10000.0
    - 100000.0
    - 1000000.0
  - rel_tol:
    - 0.03
    - 0.01
    - 0.003
    - 0.001
    - 0.0003
    - 0.0001
  - trial_time:
    - 10
    - 30
    - 100
    - 300
  - staircase_rel_step:
    - 0.04
    - 0.02
    - 0.01
  - damping:
    - 0
    - 0.05
    - 0.2
  re_star: 1
  reference:
    dem:
      rel_tol: 0.0001
    n_spheres:
    - 81
    - 161
    - 321
dem:
  a: 0.001
  bed: spheres
  body: clump
  bracket_growth: 0.005
  bracket_rel: 0.0005
  check_every: 50
  chunk_path: 0.01
  chunk_time: 1.0
  damping: 0.2
  dt: null
  dt_safety: 0.5
  engine: yade
  flow_refresh: 0.001
  friction_deg: null
  kn_factor: 10000.0
  ks_over_kn: 1.0
  ls_bed_cells: 50
  ls_grain_cells: 100
  ls_nodes: 400
  max_overlap_ratio: 0.25
  mode_window: 0.1
  motion: auto
  n_spheres: 81
  passage: crest
  progress_every: 10.0
  protocol: bisection
  ramp_time: 5.0
  rel_tol: 0.001
  rest_speed: 0.0001
  rest_window: 2.0
  rotation_tolerance_deg: 1.0
  settle_cycles: 2
  settle_time: 1.0
  staircase_hold: 50.0
  staircase_rel_step: null
  tau_cap_factor: 3.0
  tau_start_factor: 0.5
  trap_distance: 0.01
  trial_time: 300.0
diagrams:
  alpha_deg:
  - 0
  - 15
  - 25
  - 35
  dem_re_star:
  - 0.01
  - 0.1
  - 0.5
  - 1
  - 3
  - 10
  - 30
  - 100
  - 500
  - 1000
  - 1500
  - 10000.0
  points: 300
  re_star_max: 10000.0
  re_star_min: 0.01
  shapes:
  - f: 1.0
  - f: 0.75
  - f: 0.5
  - f: 0.25
  versus_f_re_star:
  - 0.1
  - 0.5
  - 1
  - 500
  - 1000
  - 1500
  yaw_deg:
  - 0
ensemble: null
fluids:
  damping:
  - 0
  - 0.05
  - 0.2
  damping_re_star:
  - 1
  - 1000
  damping_shapes:
  - alpha_deg: 0
    f: 1.0
  - alpha_deg: 15
    f: 0.9
  - alpha_deg: 0
    f: 0.7
  - alpha_deg: 0
    f: 0.5
  - alpha_deg: 25
    f: 0.5
  - alpha_deg: 15
    f: 0.3
  - alpha_deg: 0
    f: 0.25
  fluids:
  - air
  - water
  re_star:
  - 1
  - 1000
  shapes:
  - alpha_deg: 0
    f: 1.0
  - alpha_deg: 0
    f: 0.9
  - alpha_deg: 15
    f: 0.9
  - alpha_deg: 25
    f: 0.9
  - alpha_deg: 35
    f: 0.9
  - alpha_deg: 0
    f: 0.8
  - alpha_deg: 15
    f: 0.8
  - alpha_deg: 25
    f: 0.8
  - alpha_deg: 35
    f: 0.8
  - alpha_deg: 0
    f: 0.7
  - alpha_deg: 15
    f: 0.7
  - alpha_deg: 25
    f: 0.7
  - alpha_deg: 35
    f: 0.7
  - alpha_deg: 0
    f: 0.6
  - alpha_deg: 15
    f: 0.6
  - alpha_deg: 25
    f: 0.6
  - alpha_deg: 35
    f: 0.6
  - alpha_deg: 0
    f: 0.5
  - alpha_deg: 15
    f: 0.5
  - alpha_deg: 25
    f: 0.5
  - alpha_deg: 35
    f: 0.5
  - alpha_deg: 0
    f: 0.4
  - alpha_deg: 15
    f: 0.4
  - alpha_deg: 25
    f: 0.4
  - alpha_deg: 35
    f: 0.4
  - alpha_deg: 0
    f: 0.3
  - alpha_deg: 15
    f: 0.3
  - alpha_deg: 25
    f: 0.3
  - alpha_deg: 35
    f: 0.3
  - alpha_deg: 0
    f: 0.25
  - alpha_deg: 15
    f: 0.25
  - alpha_deg: 25
    f: 0.25
  - alpha_deg: 35
    f: 0.25
lsdem:
  re_star: 1
  runs:
  - bed_cells: 50
    grain_cells: 100
    nodes:
    - 400
    - 800
    - 1600
    - 3200
  - bed_cells: 50
    cases:
    - f1_a0
    grain_cells: 100
    nodes:
    - 600
    - 1000
    - 1200
  - bed_cells: 100
    grain_cells: 200
    nodes:
    - 800
  - bed_cells: 100
    cases:
    - f0.5_a0
    grain_cells: 200
    nodes:
    - 1600
  - bed_cells: 100
    cases:
    - f0.5_a0
    - f0.5_a35
    - f0.25_a0
    - f0.25_a35
    grain_cells: 200
    nodes:
    - 3200
  - bed_cells: 50
    cases:
    - f0.5_a0
    grain_cells: 200
    nodes:
    - 3200
model:
  added_mass: auto
  blend_exponent: 3.0
  drag_correction: none
  fluid: air
  g: 9.81
  kappa: 0.41
  laminar_lift: false
  lift: auto
  log_datum: virtual
  nu: null
  profile: continuous
  psi_deg: 15.0
  quadrature_nodes: 16
  r_bed_over_a: 1.0
  regime: auto
  relative_velocity: true
  rho_f: null
  rho_s: null
  sphericity_axes: per-direction
  velocity_average: area
  xi: 0.25
  y0_over_2r: 0.04
natural:
  batch_size: 20
  bootstrap: 2000
  dem:
    n_spheres: 41
    ramp_shape: geometric
    rel_tol: 0.01
    tau_cap_factor: 20
  n_grains: 20
  options:
  - name: default
  - name: no-shelter
    shelter: none
  - datum: mean
    name: datum-mean
  - name: sublayer
    sublayer: linear
  re_star:
  - 1
  - 1000
  reference: results/ensemble/ensemble/quantiles.csv
  seed: 20261213
natural_bed:
  d50: 0.002
  depth: 5
  friction_deg: 15
  plan_x: 20
  plan_z: 20
  sigma_g: 1.25
  size_distribution: lognormal
  trunc_sigmas: 2
natural_bed_stats: {}
natural_beds:
  seeds:
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
  - 7
  - 8
  - 9
  - 10
  shapes:
  - shape: sphere
  - f: 0.7
    shape: spheroid
  - f: 0.5
    shape: spheroid
  small: false
output_dir: results/natural_bed
replicas:
  angle_deg: 0.01
  k: 5
  near_sphere_f: 0.8
  position: 0.0001
sections:
- natural
stability:
  extreme_shapes:
  - alpha_deg: 35
    f: 0.25
  - alpha_deg: 60
    f: 0.25
  - alpha_deg: 35
    f: 0.15
  - alpha_deg: 60
    f: 0.15
  re_star: 1
  re_star_extremes:
    re_star:
    - 0.05
    - 1500
    - 5000
    shapes:
    - alpha_deg: 0
      f: 1.0
    - alpha_deg: 15
      f: 0.5
  rest:
    hold_time: 3000
    shapes:
    - alpha_deg: 25
      f: 0.5
    - alpha_deg: 0
      f: 0.25
  small_grain:
    a: 0.0005
    shapes:
    - alpha_deg: 0
      f: 1.0
    - alpha_deg: 15
      f: 0.5
  stiffness:
    dem:
      rel_tol: 0.003
    kn_multipliers:
    - 0.01
    - 0.1
    - 1
    - 10
    - 100
    - 1000
    shapes:
    - alpha_deg: 15
      f: 0.9
    - alpha_deg: 0
      f: 0.5
tables:
  alpha_deg:
  - 0
  - 15
  - 25
  - 35
  dem: true
  re_star:
  - 1
  - 1000
  shapes:
  - f: 1.0
  - f: 0.9
  - f: 0.8
  - f: 0.7
  - f: 0.6
  - f: 0.5
  - f: 0.4
  - f: 0.3
  - f: 0.25
  yaw_deg:
  - 0
