# Natural beds: grains rained into a periodic box and settled, one bed per shape and seed, their statistics
# (porosity, surface, roughness, datums, pivot angles, protrusion, exposed area), and surface grains of every
# bed tested in place against the flume and field data.
#
#   snakemake --configfile config/natural_bed.yaml                                      # on this machine (all)
#   snakemake natural --configfile config/natural_bed.yaml                              # the same, by name
#   snakemake natural --workflow-profile profiles/slurm --configfile config/natural_bed.yaml   # on a Slurm cluster
#
# 3 shapes x 10 seeds = 30 beds (each deposited once: its name carries the hash of its inputs); on each, the
# first 20 grains of its pick order (surface grains spread over the surface and over the exposure), each with
# 4 option sets on the same grains, at Re* = 1 and 1000 (on D50): 4800 DEM cases in 120 batches of 20 grains.
# 10 beds of 20 grains rather than 8 of 40: the beds are the unit a flume experiment compares with (one
# threshold per bed), and 4800 cases fit about two hours on two cores; more grains (n_grains) or seeds
# extend the study, finished beds and cases reused.
# An overlay of config/config.yaml that names the natural section only: the default study does not run.
output_dir: results/natural_bed

natural_bed:                # yade_scripts/natural/spec.py: BedSpec (every field, its range and why)
  size_distribution: lognormal
  d50: 0.002                # median by mass of d_eq [m]; the bed's geometry is scale-free
  sigma_g: 1.25             # very well sorted (Folk's sigma_phi = 0.32): near the flume thresholds' sediment
  trunc_sigmas: 2
  plan_x: 20                # [D50], periodic along the flow
  plan_z: 20                # [D50], periodic across it
  depth: 5                  # [D50] above the floor: at least two of the longest grains
  friction_deg: 15          # the paper's friction between particles (Sec. 4)

natural_bed_stats: {}       # yade_scripts/natural/stats.py: StatsOptions (grid, contact_tol, visible_min, ...)

natural_beds:               # the beds of the study: every shape on every seed
  shapes:
    - {shape: sphere}
    - {shape: spheroid, f: 0.7}
    - {shape: spheroid, f: 0.5}
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]   # 30 beds: 10 per shape; their deposits are a third of the study's cost

natural:                    # surface grains tested in place (yade_scripts/natural/inplace.py: NaturalOptions)
  re_star: [1, 1000]        # the bed's Re*, u* D50 / nu
  n_grains: 20              # per bed and option set: the first 20 of the bed's pick order (200 per shape)
  options:                  # each option set on the same grains; a field left out takes its default
    - {name: default}       # datum displacement (Jackson 1981), ks = 2 D84 (Kamphuis 1974), the exposed part
                            # sheltered (Kirchner et al. 1990) with the drag of the mean of u^2 over it (Wiberg &
                            # Smith 1987), the bed's own clump members, reach 3 D50
    - {name: no-shelter, shelter: none}     # the whole outline in the flow: the shelter's effect
    - {name: datum-mean, datum: mean}       # the mean surface elevation as the zero plane: the datum's effect
    - {name: sublayer, sublayer: linear}    # below the crest the interfacial sublayer of Nikora et al. (2001):
                                            # the velocity linear from the crest's to zero at the trough (the
                                            # log law is the mean above the roughness layer, not in it)
  batch_size: 20            # grains per batch (x 2 Re*: 40 cases, one YADE process)
  bootstrap: 2000
  seed: 20261213
  reference: results/ensemble/ensemble/quantiles.csv   # the monolayer ensemble, drawn for reference
  dem:
    # The ensembles' numerics (config/ensemble.yaml: 41 members, 1 % bisection tolerance, far below the
    # scatter); the cap higher than theirs: a sheltered, half-buried grain needs many times the load of the
    # row's, and a grain trapped on its way needs several times its first analytic guess, so the cap is 20
    # times the larger of the pocket's balances and the sphere's threshold (a grain above it is counted so).
    n_spheres: 41
    rel_tol: 1.0e-2
    tau_cap_factor: 20
    # The load rises at the rate of the row's ramp up to the first guess, then by the same fraction per
    # sqrt(a/g): the cap of 20 guesses is reached in 1 + ln 20 = 4 ramp times instead of 20, still
    # quasi-static, every trial on one shared history (docs/dem.md).
    ramp_shape: geometric
