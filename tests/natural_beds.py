"""Test helpers: hand-made natural beds saved in the bed format, with their statistics, without YADE.

:func:`pocket_bed`: a sphere resting on three touching spheres of its size (the regular pocket of
Kirchner et al. 1990: over the pair of downstream spheres its pivot angle is atan(1 / (2 sqrt 2)) =
19.47 deg), in a large periodic cell with nothing else, saved and measured as a deposited bed is.
"""

import math

import numpy as np

from yade_scripts.natural.spec import BedSpec
from yade_scripts.natural.stats import bed_statistics, write_outputs
from yade_scripts.natural.store import load_bed, save_bed

#: The bed's D50 [m] and the cell [D50].
D50 = 2e-3
CELL = 8.0


def pocket_bed(folder, two_downstream=True, drop=0.0, side=None):
    """Save a sphere (grain 3) on three touching spheres (grains 0-2) in ``folder`` (bed.npz, stats.json,
    surface_grains.csv); the pair of base spheres downstream (or one downstream, ``two_downstream=False``).
    ``drop`` [r]: the top sphere placed that much lower (into its neighbours: an overlap). ``side`` [r]: a fifth
    sphere (grain 4) beside the top one across the flow, at its height, overlapping it by that much. Returns the
    folder's bed path and the geometry (centres, radius)."""
    r = 0.5 * D50
    rho = 2.0 * r / math.sqrt(3.0)  # base centres from the pocket's axis
    h = 2.0 * r * math.sqrt(2.0 / 3.0)  # the top centre above the base centres
    sign = 1.0 if two_downstream else -1.0
    x0 = z0 = 0.5 * CELL * D50
    y0 = 3.0 * r
    base = [(x0 - sign * rho, y0, z0), (x0 + sign * 0.5 * rho, y0, z0 - r), (x0 + sign * 0.5 * rho, y0, z0 + r)]
    top = (x0, y0 + h - drop * r, z0)
    extra = [] if side is None else [(x0, top[1], z0 + (2.0 - side) * r)]
    pos = np.array(base + [top] + extra)
    n = len(pos)
    arrays = {"cell": np.array([CELL * D50, CELL * D50]), "d_eq": np.full(n, D50), "f": np.ones(n),
              "a": np.full(n, r), "pos": pos, "quat": np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
              "member_s": np.zeros(n), "member_r": np.full(n, r), "member_start": np.arange(n + 1),
              "floor_pos": np.zeros((0, 3)), "contact_i": np.zeros(0, int), "contact_j": np.zeros(0, int),
              "contact_point": np.zeros((0, 3)), "contact_fn": np.zeros(0)}
    spec = BedSpec.small(plan_x=CELL, plan_z=CELL, depth=2.0, size_distribution="uniform", size_spread=0.0,
                         d50=D50, seed=7)
    meta = {"status": "settled", "spec": spec.as_dict(), "floor_r": r, "y_floor_top": 0.0, "deposit": {}}
    path = folder / "bed.npz"
    save_bed(path, arrays, meta)
    bed = load_bed(path)
    summary, rows = bed_statistics(bed)
    write_outputs(str(folder), summary, rows, bed.meta)
    return str(path), {"centres": pos, "r": r}
