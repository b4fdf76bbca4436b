# Step budgets of the DEM (tests/test_budgets.py). A cell's steps are deterministic on one machine: the
# same code and settings take the same steps. On another CPU they are not to the step: the maths libraries
# (libm, numpy's SIMD loops, Eigen in YADE) take other code paths whose results differ in the last bit, a
# grain's trajectory drifts from them, and the bisection ends a trial or two apart. The budgets were set on
# the machine that committed the results; on an AMD EPYC with AVX2 (no AVX-512) the cells took up to 3.9 %
# more steps (rolling +1.9 %, row-3d +3.9 %, the others within their budgets), every threshold within its rel_tol of
# the committed record. So a cell must take at most its budget times (1 + cross_machine_margin): a change
# that adds more steps than that fails the test unless the budget is raised here, in the same commit, with
# the reason appended to the cell's `history`. Each cell below is a case of the committed results and must
# also give its committed record (its threshold within rel_tol, its status and mode).
cross_machine_margin: 0.05
cells:
  - name: rolling
    case: {f: 0.9, alpha_deg: 15.0, re_star: 1.0, replica: 0}   # rolls straight out (the default study)
    committed: results/tables/thresholds.csv
    steps: 11476
    history:
      - "NUMERICS_VERSION 2: the path-independent trial protocol, chunks, dt_safety 0.5"
  - name: sliding
    case: {f: 0.6, alpha_deg: 15.0, re_star: 1.0, replica: 0}   # slides on its downstream contact (SC)
    committed: results/tables/thresholds.csv
    steps: 17761
    history:
      - "NUMERICS_VERSION 2: the path-independent trial protocol, chunks, dt_safety 0.5"
  - name: trapped
    case: {f: 0.4, alpha_deg: 0.0, re_star: 1.0, replica: 0}    # trapped on its way, then passes sliding
    committed: results/tables/thresholds.csv
    steps: 57827
    history:
      - "NUMERICS_VERSION 2: the path-independent trial protocol, chunks, dt_safety 0.5"
  - name: row-3d
    # an ensemble realisation on the row, free in 3D (start yaw 105 deg): rotated, rolls after one trapped move
    case: {f: 0.7, re_star: 1.0, index: 177, ensemble: row}
    configfiles: [config/ensemble.yaml]
    committed: results/ensemble/ensemble/realisations.csv
    steps: 50641
    history:
      - "NUMERICS_VERSION 2: the shipped ensemble's numerics (41 members, 1 % bisection tolerance)"
  - name: random-bed
    # an ensemble realisation on a random bed: a spheroid dropped into its own pocket (start yaw 111 deg)
    case: {f: 0.7, re_star: 1.0, index: 33, ensemble: random}
    configfiles: [config/ensemble.yaml]
    committed: results/ensemble/ensemble/realisations.csv
    steps: 10212
    history:
      - "NUMERICS_VERSION 2: the shipped ensemble's numerics (41 members, 1 % bisection tolerance)"
