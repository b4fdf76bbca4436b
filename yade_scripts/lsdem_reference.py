"""LS-DEM (level-set) grain as an independent reference for the DEM convergence study.

The clump DEM (``dem.ThresholdCase``) approximates the spheroid by overlapping spheres. Here
the grain is one YADE ``LevelSet`` body instead, with the same flow loading, mass, inertia,
friction, stiffness scale, settling and bisection (``ThresholdCase`` is subclassed and only
``build()`` is replaced, so the loading, hold, rest and passage criteria are the clump's).

Why a two-dimensional level set
-------------------------------
Motion is planar (flow plane z = 0), so only the grain's section through z = 0 (the ellipse
a x b) touches the bed, exactly as for the bed cylinders of the paper. YADE's LS-DEM contact
(``Ig2_LevelSet_LevelSet_ScGeom``) tests the surface nodes of the smaller body against the
distance field of the bigger one. A 3D superellipsoid puts its nodes on (theta, phi) rays:
only ~2 sqrt(N) of N nodes lie in the flow plane (34 of 258), so a few hundred nodes give a
coarse polygon in the only plane that matters. With ``LevelSet.twoD`` all N nodes lie in the
(x, y) plane. The grain is therefore a twoD level set whose distance field is the exact signed
distance to the ellipse (computed here), the bed bodies are YADE's twoD 'disk' level sets of
radius R = a (analytic distance field): this is the paper's planar cylinder geometry. The
grain's grid spacing is set below the bed's so that the grain's volume (area x spacing for a
twoD level set) is the smaller one: the grain's nodes are then the contact nodes.

Stiffness: ``Ig2_LevelSet_LevelSet_ScGeom`` passes the centre-to-contact distances as radii
to ``Ip2_FrictMat_FrictMat_FrictPhys`` (k_n = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2)). The grain's
Young modulus is made 1e6 times larger than needed, so k_n = 2 E_bed R_contact,bed, and
E_bed = k_n / (2 R) gives k_n to within the overlap / R (checked at every settled contact).

Usage (Debian's python, library mode, one core)::

    /usr/bin/python3 yade_scripts/lsdem_reference.py rest  --nodes 400
    /usr/bin/python3 yade_scripts/lsdem_reference.py run   --nodes 400 800 --grain-cells 100 --bed-cells 50
    /usr/bin/python3 yade_scripts/lsdem_reference.py csv /tmp/lsdem_runs.jsonl results/convergence/lsdem_reference.csv

``rest`` settles each case and prints the rest error against the exact tangency and k_n at the
contacts; ``run`` runs ThresholdCase.run() (settle, bisection) and appends one JSON line per run.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time

os.environ["OMP_NUM_THREADS"] = "1"
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

import numpy as np  # noqa: E402

from analytic.options import ModelOptions  # noqa: E402
from yade_scripts.dem import ThresholdCase, _main_builtins_module, clump_members  # noqa: E402
from yade_scripts.settings import DemSettings  # noqa: E402

#: clump references and default (N = 81) clump values from results/convergence/summary.md
CLUMP_REFERENCE = {"f1_a0": 0.0469548, "f0.5_a0": 0.056639, "f0.5_a35": 0.0259982,
                   "f0.25_a0": 0.0373971, "f0.25_a35": 0.0370645}
CLUMP_DEFAULT = {"f1_a0": 0.0469671, "f0.5_a0": 0.0564511, "f0.5_a35": 0.0257428,
                 "f0.25_a0": 0.037545, "f0.25_a35": 0.0373126}
CASES = {"f1_a0": (1.0, 0.0), "f0.5_a0": (0.5, 0.0), "f0.5_a35": (0.5, 35.0),
         "f0.25_a0": (0.25, 0.0), "f0.25_a35": (0.25, 35.0)}


def ellipse_signed_distance(px, py, a, b, n_poly=200000):
    """Signed distance [m] of points (px, py) to the ellipse x^2/a^2 + y^2/b^2 = 1 (< 0 inside).

    Nearest point of a dense polyline (n_poly vertices, chord sag ~ 1e-9 a), sign from the
    ellipse equation.
    """
    from scipy.spatial import cKDTree

    t = np.linspace(0.0, 2.0 * math.pi, n_poly, endpoint=False)
    tree = cKDTree(np.column_stack((a * np.cos(t), b * np.sin(t))))
    d, _ = tree.query(np.column_stack((px.ravel(), py.ravel())))
    inside = (px.ravel() / a) ** 2 + (py.ravel() / b) ** 2 < 1.0
    return np.where(inside, -d, d).reshape(px.shape)


class LSCase(ThresholdCase):
    """ThresholdCase with a twoD level-set ellipse grain on three twoD level-set disks."""

    def __init__(self, *args, n_nodes=400, grain_cells=100, bed_cells=50, **kw):
        super().__init__(*args, **kw)
        self.n_nodes = int(n_nodes)
        # grid spacings: grain a / grain_cells, bed R / bed_cells (grain finer: smaller twoD volume)
        self.h_grain = self.a / grain_cells
        self.h_bed = self.r_bed / bed_cells
        if not self.h_grain < self.h_bed:
            raise ValueError("the grain grid must be finer than the bed's (the grain must carry the nodes)")

    def build(self):
        _main_builtins_module()
        import yade  # noqa: F401
        from yade import O, Quaternion, Vector3, utils
        from yade.wrapper import (Body, Bo1_LevelSet_Aabb, ForceResetter, FrictMat, Ig2_LevelSet_LevelSet_ScGeom,
                                  InsertionSortCollider, InteractionLoop, Ip2_FrictMat_FrictMat_FrictPhys,
                                  Law2_ScGeom_FrictPhys_CundallStrack, LevelSet, NewtonIntegrator, RegularGrid)

        self.O, self.Vector3 = O, Vector3
        O.reset()
        a, r_bed, dem = self.a, self.r_bed, self.dem
        b = a * self.f
        psi = math.radians(self.friction_deg)
        bed_mat = O.materials.append(FrictMat(young=self.k_n / (2.0 * r_bed), poisson=dem.ks_over_kn,
                                              frictionAngle=psi, density=self.model.rho_s))
        grain_mat = O.materials.append(FrictMat(young=1e6 * self.k_n / b, poisson=dem.ks_over_kn,
                                                frictionAngle=psi, density=self.model.rho_s))
        centres = (-r_bed, r_bed, 3.0 * r_bed)
        self.bed_ids = []
        for x in centres:
            body = utils.levelSetBody("disk", center=(x, 0.0, 0.0), radius=r_bed, spacing=self.h_bed,
                                      nSurfNodes=self.n_nodes, dynamic=False, material=bed_mat)
            body.state.blockedDOFs = "xyzXYZ"
            body.mask = 3
            self.bed_ids.append(O.bodies.append(body))
        # grain: exact signed distance to the ellipse on a twoD grid (2 layers at z = -+ h/2)
        h = self.h_grain
        margin = 4 * h
        nx = int(math.ceil(2 * (a + margin) / h)) + 1
        ny = int(math.ceil(2 * (b + margin) / h)) + 1
        gmin = Vector3(-(nx - 1) * h / 2, -(ny - 1) * h / 2, -h / 2)
        grid = RegularGrid(min=gmin, nGP=(nx, ny, 2), spacing=h)
        xs = gmin[0] + h * np.arange(nx)
        ys = gmin[1] + h * np.arange(ny)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        phi = ellipse_signed_distance(X, Y, a, b)
        field = np.repeat(phi[:, :, None], 2, axis=2)
        shape = LevelSet(lsGrid=grid, distField=field.tolist(), twoD=True, nSurfNodes=self.n_nodes)
        shape.inertia()  # runs LevelSet::init(): surface nodes, volume (as utils.levelSetBody does)
        centroid = shape.center()
        if max(abs(centroid[0]), abs(centroid[1])) > 0.6 * h:  # its cell quadrature is off by h/2
            raise RuntimeError(f"level-set centroid {centroid} is off the grid origin")
        grain = Body()
        grain.shape = shape
        grain.material = O.materials[grain_mat]
        grain.mask = 1
        grain.aspherical = not self.sphere
        nodes = np.array([list(v) for v in shape.surfNodes])
        if len(nodes) != self.n_nodes or np.abs(nodes[:, 2]).max() > 1e-12 * a:
            raise RuntimeError(f"unexpected grain nodes: {len(nodes)} nodes, max |z| {np.abs(nodes[:, 2]).max()}")
        ell = np.hypot(nodes[:, 0] / a, nodes[:, 1] / b) - 1.0
        self.node_error_over_b = float(np.abs(ell).max() * 1.0)  # radial error / (radius), ~ / b
        self.node_spacing_over_a = float(np.max(np.hypot(*(np.roll(nodes[:, :2], -1, axis=0) - nodes[:, :2]).T)) / a)
        vol_g, vol_b = shape.volume(), O.bodies[self.bed_ids[0]].shape.volume()
        if not vol_g < vol_b:
            raise RuntimeError(f"grain level-set volume {vol_g} not below the bed's {vol_b}: the bed would carry the nodes")
        grain.state.mass = self.mass
        if self.sphere:
            grain.state.inertia = Vector3(*(3 * [0.4 * self.mass * a * a]))
        else:
            grain.state.inertia = Vector3(self.inertia_major, self.inertia_z, self.inertia_z)
        xc, yc = self.geom.centre
        grain.state.pos = Vector3(xc, yc, 0.0)
        grain.state.refPos = grain.state.pos
        grain.state.ori = Quaternion(Vector3(0, 0, 1), 0.0 if self.sphere else self.geom.alpha)
        grain.state.blockedDOFs = "zXY"
        self.grain_id = O.bodies.append(grain)
        collider = InsertionSortCollider([Bo1_LevelSet_Aabb()])
        collider.avoidSelfInteractionMask = 2
        O.engines = [
            ForceResetter(),
            collider,
            InteractionLoop([Ig2_LevelSet_LevelSet_ScGeom()], [Ip2_FrictMat_FrictMat_FrictPhys()],
                            [Law2_ScGeom_FrictPhys_CundallStrack(sphericalBodies=False)]),
            NewtonIntegrator(gravity=(0.0, -self.model.g, 0.0), damping=dem.damping),
        ]
        O.dt = self.dt
        O.trackEnergy = self.track_energy
        # geometric overlap check of ThresholdCase: the inscribed sphere family of the spheroid
        # (its envelope is the ellipse), finely sampled
        if self.sphere:
            s, r = [0.0], [a]
        else:
            s, r = clump_members(a, self.f, 401)
        self.member_radii = r
        self._member_s, self._member_r = np.array(s), np.array(r)
        self.min_radius = min(r)
        self.overlap_limit = dem.max_overlap_ratio * self.min_radius
        self._bed_x = np.array(centres)
        self._refresh()
        return self

    def contact_report(self):
        """k_n / k_n,target and overlap / a of the real contacts now."""
        out = []
        for i in self.O.interactions:
            if i.isReal:
                out.append({"ids": (i.id1, i.id2), "kn_rel": i.phys.kn / self.k_n, "ks_rel": i.phys.ks / self.k_n,
                            "overlap_over_a": i.geom.penetrationDepth / self.a})
        return out


def make_case(name, nodes, grain_cells=100, bed_cells=50, **dem_changes):
    f, alpha = CASES[name]
    model = ModelOptions()
    dem = DemSettings(progress_every=0.0, **dem_changes)
    return LSCase(f, alpha, 1.0, model, dem, regime="laminar", n_nodes=nodes, grain_cells=grain_cells,
                  bed_cells=bed_cells, log=lambda s: print(s, file=sys.stderr, flush=True))


def rest_check(name, nodes, **kw):
    """Build, settle and compare the rest with the exact tangency (analytic resting geometry)."""
    c = make_case(name, nodes, **kw)
    t0 = time.time()
    c.build()
    c.settle()
    wall = time.time() - t0
    st = c.settled
    b = c.a * c.f
    exact_x, exact_y = c.geom.centre
    return {"case": name, "nodes": nodes, "steps": c.steps, "wall_s": wall, "steps_per_s": c.steps / wall,
            "dy_over_b": (st["y_over_a"] * c.a - exact_y) / b, "dx_over_a": st["x_over_a"] - exact_x / c.a,
            "alpha_deg": st["alpha_deg"], "alpha_exact_deg": math.degrees(c.geom.alpha),
            "touch_b": st["touch_b"], "touch_d": st["touch_d"], "node_spacing_over_a": c.node_spacing_over_a,
            "node_radial_error_rel": c.node_error_over_b, "contacts": c.contact_report()}


def run_case(name, nodes, **kw):
    c = make_case(name, nodes, **kw)
    res = c.run()
    res["case"] = name
    res["nodes"] = nodes
    res["steps_per_s"] = res["steps"] / max(res["wall_time_s"], 1e-9)
    return res


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("what", choices=("rest", "run"))
    p.add_argument("--cases", nargs="+", default=list(CASES))
    p.add_argument("--nodes", type=int, nargs="+", default=[400])
    p.add_argument("--grain-cells", type=int, default=100)
    p.add_argument("--bed-cells", type=int, default=50)
    p.add_argument("--jsonl", default="/tmp/lsdem_runs.jsonl", help="run records appended here (input of 'csv')")
    args = p.parse_args(argv)
    for nodes in args.nodes:
        for name in args.cases:
            kw = dict(grain_cells=args.grain_cells, bed_cells=args.bed_cells)
            if args.what == "rest":
                r = rest_check(name, nodes, **kw)
                print(json.dumps(r), flush=True)
            else:
                r = run_case(name, nodes, **kw)
                line = {k: r.get(k) for k in ("case", "nodes", "status", "reason", "tau_star_c", "tau_star_lo",
                                              "tau_star_hi", "mode", "wall_time_s", "steps", "steps_per_s",
                                              "n_trapped", "settled", "final")}
                line.update(grain_cells=args.grain_cells, bed_cells=args.bed_cells)
                print(json.dumps(line), flush=True)
                with open(args.jsonl, "a", encoding="utf-8") as fh:
                    fh.write(json.dumps(line) + "\n")
    return 0


def write_csv(jsonl, out_csv):
    """One row per (case, nodes, grids) run, with the clump comparison (the required columns first,
    then the grid resolutions, mode, trapped count and settled inclination of the run)."""
    rows = [json.loads(s) for s in open(jsonl, encoding="utf-8") if s.strip()]
    with open(out_csv, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "f", "alpha_deg", "tau_star_c_lsdem", "nodes", "wall_time_s", "status", "reason",
                    "clump_reference", "clump_default", "rel_diff_clump_reference", "rel_diff_clump_default",
                    "grain_cells_per_a", "bed_cells_per_r", "mode", "n_trapped", "settled_alpha_deg"])
        for r in rows:
            f, alpha = CASES[r["case"]]
            tau = r["tau_star_c"]
            ref, dft = CLUMP_REFERENCE[r["case"]], CLUMP_DEFAULT[r["case"]]
            w.writerow([r["case"], f, alpha, "" if tau is None else f"{tau:.6g}", r["nodes"], f"{r['wall_time_s']:.1f}",
                        r["status"], r["reason"] or "", ref, dft,
                        "" if tau is None else f"{tau / ref - 1:+.4f}", "" if tau is None else f"{tau / dft - 1:+.4f}",
                        r["grain_cells"], r["bed_cells"], r["mode"], r["n_trapped"],
                        f"{r['settled']['alpha_deg']:.3f}" if r.get("settled") else ""])


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "csv":
        write_csv(sys.argv[2], sys.argv[3])
        sys.exit(0)
    sys.exit(main())
