"""One DEM threshold case: scene, one-way flow loading, loading protocols, mode.

Runs under Debian's ``/usr/bin/python3`` in YADE library mode (no launcher, no
network port): ``OMP_NUM_THREADS=1`` is set before yade is imported. Physics
(drag, lift, velocity profile, resting geometry, analytic thresholds) comes
from the ``analytic`` package and is not repeated here.

Frame (as in ``analytic.geometry``): flow +x, y up, motion in the (x, y) plane.
Bed cylinders of radius R centred at (-R, 0) (upstream, contact B), (R, 0)
(downstream, contact D) and (3R, 0) (the next one downstream).

Per-step path
-------------
Drag and lift are recomputed every step from the grain's current centre height
and inclination by one call of :meth:`analytic.flow.GrainFlow.forces` and
applied as a permanent force on the grain (plus buoyancy), then ``O.step()``.
This is a Python engine written as a loop around ``O.step()`` rather than a
``PyRunner(iterPeriod=1)``: both run the same Python every step between
ForceResetter and NewtonIntegrator semantics (a permanent force set before the
step is what Newton integrates in that step), but the loop avoids the PyRunner
dispatch (measured in ``benchmarks/bench_dem.py``: YADE-NOTES gives ~20 us per
PyRunner call). The loop also lets the checks of passage, rest and stability
stop a hold at the step they are decided.
"""

from __future__ import annotations

import math
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
_YADE_PY = "/usr/lib/x86_64-linux-gnu/yade-double/py"
if _YADE_PY not in sys.path:
    sys.path.insert(0, _YADE_PY)
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

import numpy as np  # noqa: E402

from analytic.flow import GrainFlow, regime_for  # noqa: E402
from analytic.geometry import GeometryError, resting_geometry  # noqa: E402
from analytic.options import ModelOptions  # noqa: E402
from analytic.shape import inertia_minor, volume  # noqa: E402
from analytic.thresholds import shields_thresholds  # noqa: E402

from yade_scripts.settings import DemSettings, SettingsError  # noqa: E402

__all__ = ["ThresholdCase", "clump_members", "critical_time_step", "classify_mode", "MODE_RULE"]

#: The mode rule, written once (also copied into every JSON result).
MODE_RULE = (
    "Contacts are sampled every check_every steps over the onset of each move: the first "
    "mode_window * a of path (centre displacement + a |rotation|) of every trapped move that led "
    "to the state the threshold load started from, and of the passing hold. Later motion (over "
    "the crest, where a rolling grain may start to slip) is not incipient motion. Each sample is "
    "labelled from the most loaded member contact with the upstream (B) and with the downstream "
    "(D) cylinder: S = both touching and both at the Coulomb limit; R = B lost, D touching and "
    "sticking; SC = B lost, D touching and sliding; other samples (both touching with at most one "
    "sliding, flight, B only) carry no label. Labels are weighted by the path travelled between "
    "samples. The mode is the label with >= 80 % of the labelled path; otherwise M (a mix)."
)
MODE_DOMINANCE = 0.8
#: A held grain is at rest when it also moved less than this fraction of a over a rest window
#: (a grain creeping away at 1e-4 of its threshold excess moves ~6e-5 a in 2 t_g).
REST_SHIFT = 1e-5


def clump_members(a, f, n):
    """Centres (on the major axis) and radii of n spheres whose envelope is the spheroid.

    A sphere centred at s on the major axis and tangent to the ellipse from inside
    has radius r(s) = b sqrt(1 - s^2 / (a^2 - b^2)) for |s| <= a - b^2/a; the tips
    are the spheres of the ellipse's end curvature (r = b^2 / a). The continuous
    family of these spheres has exactly the spheroid as envelope.

    >>> s, r = clump_members(1.0, 0.5, 3)
    >>> [round(x, 6) for x in s], [round(x, 6) for x in r]
    ([-0.75, 0.0, 0.75], [0.25, 0.5, 0.25])
    """
    b = a * f
    half = a - b * b / a
    s = np.linspace(-half, half, n)
    r = b * np.sqrt(np.clip(1.0 - s**2 / (a * a - b * b), 0.0, None))
    return [float(x) for x in s], [float(x) for x in r]


def critical_time_step(mass, inertia_z, k_n, r_max):
    """Stability bound of the explicit step [s]: sqrt(min(m, I_z / r_max^2) / k_n).

    Translation (sqrt(m/k_n)) and rotation about z of a contact at arm r_max
    (sqrt(I_z / (k_n r_max^2))); YADE-NOTES: thresholds agree to 4-5 digits up to
    sqrt(m/k_n) and are wrong at 1.5 sqrt(m/k_n).

    >>> round(critical_time_step(4.0, 1.0, 1.0, 1.0), 12)
    1.0
    """
    return math.sqrt(min(mass, inertia_z / r_max**2) / k_n)


def classify_mode(path_by_label):
    """Mode from the labelled path, see :data:`MODE_RULE`.

    >>> classify_mode({"R": 0.9, "SC": 0.1, "S": 0.0})
    'R'
    >>> classify_mode({"R": 0.5, "SC": 0.5, "S": 0.0})
    'M'
    >>> classify_mode({})
    'M'
    """
    total = sum(path_by_label.get(k, 0.0) for k in ("R", "S", "SC"))
    if total <= 0.0:
        return "M"
    best = max(("R", "S", "SC"), key=lambda k: path_by_label.get(k, 0.0))
    return best if path_by_label.get(best, 0.0) >= MODE_DOMINANCE * total else "M"


class Unstable(RuntimeError):
    """The integration went wrong (NaN, grain thrown off, too deep an overlap)."""


class ThresholdCase:
    """Build the scene of one (f, alpha, Re*) case and find its threshold.

    Parameters
    ----------
    f, alpha_deg, re_star : float
        Aspect ratio, inclination [deg] and fixed friction Reynolds number.
    model : ModelOptions
    dem : DemSettings
    regime : str, optional
        Default :func:`analytic.flow.regime_for` of ``re_star``.
    log : callable, optional
        Receives progress lines.
    track_energy : bool, optional
        Account the energy of every hold (YADE's ``O.trackEnergy``: a few % slower).
    allow_unstable_dt : bool, optional
        Test only: accept ``dem.dt`` above the stability limit, to check that a blow-up is caught.
    """

    def __init__(self, f, alpha_deg, re_star, model: ModelOptions, dem: DemSettings, regime=None, log=None,
                 track_energy=False, allow_unstable_dt=False):
        self.f = float(f)
        self.alpha_deg = 0.0 if self.f == 1.0 else float(alpha_deg)
        self.re_star = float(re_star)
        self.model = model
        self.dem = dem
        self.regime = regime or regime_for(self.re_star)
        self.log = log or (lambda s: print(s, file=sys.stderr, flush=True))
        a = dem.a
        self.a = a
        self.r_bed = model.r_bed_over_a * a
        self.sphere = self.f == 1.0
        self.geom = resting_geometry(self.f, self.alpha_deg, a=a, r_bed=self.r_bed)
        try:
            thr = shields_thresholds(self.f, self.alpha_deg, self.re_star, self.regime, model)
            self.analytic = {k: _num_or_none(v[0]) for k, v in thr.tau_star.items()}
            self.analytic_min = float(thr.tau_star_c[0])
            self.analytic_mode = str(thr.mode[0])
            self.rests = True
        except GeometryError as exc:  # e.g. f = 0.25 at 35 deg: gravity alone tips it
            self.analytic = {"rolling": None, "sliding": None, "sc": None}
            self.analytic_min = None
            self.analytic_mode = None
            self.rests = False
            self.rest_note = str(exc)
        self.flow = GrainFlow(a, self.f, self.regime, model)
        self.mass = float(model.rho_s * volume(a, self.f))
        self.inertia_z = float(inertia_minor(self.mass, a, self.f))
        self.inertia_major = 0.4 * self.mass * (a * self.f) ** 2
        self.weight = self.flow.submerged_weight
        self.buoyancy = float(model.rho_f * model.g * volume(a, self.f))
        self.k_n = dem.kn_factor * self.weight / a
        self.dt_crit = critical_time_step(self.mass, self.inertia_z, self.k_n, a)
        if dem.dt is not None and dem.dt > self.dt_crit and not allow_unstable_dt:
            raise SettingsError(
                f"dt = {dem.dt:g} s is above the stability limit dt_crit = {self.dt_crit:.4g} s "
                f"(sqrt(min(m, I_z/a^2)/k_n) for kn_factor = {dem.kn_factor:g}, a = {a:g} m); "
                f"use dt <= {self.dt_crit:.4g} s or set dt_safety instead"
            )
        self.dt = dem.dt if dem.dt is not None else dem.dt_safety * self.dt_crit
        self.t_g = math.sqrt(a / model.g)
        self.friction_deg = model.psi_deg if dem.friction_deg is None else dem.friction_deg
        self.mu = math.tan(math.radians(self.friction_deg))
        self.track_energy = bool(track_energy)
        self.flow_work = 0.0  # [J] work of drag and lift since the scene was built (all holds)
        self.energy_holds = []  # energy balance of each hold when track_energy
        self.failure = None
        self.steps = 0
        self.max_overlap = 0.0
        self.n_trapped = 0
        self.n_timeouts = 0
        self.trials = []
        self._last_progress = time.time()
        self._tau_now = 0.0
        self._bracket = (None, None)

    # ------------------------------------------------------------------ scene
    def build(self):
        """Bed, grain at its analytic resting position, engines. Returns self."""
        _main_builtins_module()
        import yade  # noqa: F401
        from yade import O, Quaternion, Vector3, utils
        from yade.wrapper import (
            Bo1_Sphere_Aabb,
            ForceResetter,
            FrictMat,
            Ig2_Sphere_Sphere_ScGeom,
            InsertionSortCollider,
            InteractionLoop,
            Ip2_FrictMat_FrictMat_FrictPhys,
            Law2_ScGeom_FrictPhys_CundallStrack,
            NewtonIntegrator,
        )

        self.O, self.Vector3 = O, Vector3
        O.reset()
        dem, model, a, r_bed = self.dem, self.model, self.a, self.r_bed
        psi = math.radians(self.friction_deg)
        # YADE's FrictPhys: k_n = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2), k_t = ks/kn ratio * k_n with
        # "poisson" the ks/kn ratio. E R = k_n on both sides gives k_n on every contact,
        # whatever the member radius.
        def material(radius):
            return O.materials.append(
                FrictMat(young=self.k_n / radius, poisson=dem.ks_over_kn, frictionAngle=psi, density=model.rho_s)
            )

        bed_mat = material(r_bed)
        # bed bodies: mask 3 with avoidSelfInteractionMask 2 (no bed-bed contacts); grain mask 1
        self.bed_ids = []
        centres = (-r_bed, r_bed, 3.0 * r_bed)
        ig2, law2, bo1 = [Ig2_Sphere_Sphere_ScGeom()], [Law2_ScGeom_FrictPhys_CundallStrack()], [Bo1_Sphere_Aabb()]
        if dem.bed == "spheres":
            for x in centres:
                self.bed_ids.append(
                    O.bodies.append(utils.sphere((x, 0.0, 0.0), r_bed, fixed=True, material=bed_mat, mask=3))
                )
        else:
            from yade import gridpfacet
            from yade.wrapper import (
                Bo1_GridConnection_Aabb,
                Ig2_Sphere_GridConnection_ScGridCoGeom,
                Law2_ScGridCoGeom_FrictPhys_CundallStrack,
            )

            from yade.wrapper import Ig2_GridNode_GridNode_GridNodeGeom6D

            half = 4.0 * (a + r_bed)  # long enough that the grain never sees the rounded ends
            ig2.append(Ig2_GridNode_GridNode_GridNodeGeom6D())  # the node-node link of each cylinder
            # gridConnection() creates that link at once: the dispatchers must exist already
            O.engines = [InteractionLoop(list(ig2), [Ip2_FrictMat_FrictMat_FrictPhys()], list(law2))]
            for x in centres:
                nodes, cyls = [], []
                gridpfacet.cylinder(
                    (x, 0.0, -half), (x, 0.0, half), r_bed, nodesIds=nodes, cylIds=cyls,
                    fixed=True, intMaterial=bed_mat, extMaterial=bed_mat, mask=3,
                )
                self.bed_ids.append(cyls[0])
            ig2.append(Ig2_Sphere_GridConnection_ScGridCoGeom())
            law2.append(Law2_ScGridCoGeom_FrictPhys_CundallStrack())
            bo1.append(Bo1_GridConnection_Aabb())
        xc, yc = self.geom.centre
        alpha = self.geom.alpha
        if self.sphere:
            self.grain_id = O.bodies.append(utils.sphere((xc, yc, 0.0), a, material=material(a), mask=1))
            self.member_radii = [a]
            body = O.bodies[self.grain_id]
            body.state.mass = self.mass
            body.state.inertia = Vector3(*(3 * [0.4 * self.mass * a * a]))
        else:
            s, r = clump_members(a, self.f, dem.n_spheres)
            self.member_radii = r
            spheres = [utils.sphere((si, 0.0, 0.0), ri, material=material(ri), mask=1) for si, ri in zip(s, r)]
            self.grain_id, member_ids = O.bodies.appendClumped(spheres, discretization=0)
            body = O.bodies[self.grain_id]
            # built along x: YADE's principal frame must be the identity with the major axis first
            ang = body.state.ori.toAxisAngle()[1]
            inert = body.state.inertia
            if abs(ang) > 1e-9 or not (inert[0] < inert[1] and abs(inert[1] - inert[2]) <= 1e-9 * inert[1]):
                raise RuntimeError(f"unexpected clump principal frame: ori angle {ang}, inertia {inert}")
            body.state.mass = self.mass
            body.state.inertia = Vector3(self.inertia_major, self.inertia_z, self.inertia_z)
            ori = Quaternion(Vector3(0, 0, 1), alpha)
            pos = Vector3(xc, yc, 0.0)
            body.state.pos, body.state.ori = pos, ori
            for mid, si in zip(member_ids, s):
                m = O.bodies[mid]
                m.state.pos = pos + ori * Vector3(si, 0.0, 0.0)
                m.state.ori = ori
        body.state.blockedDOFs = "zXY"  # planar: x, y translation and rotation about z
        collider = InsertionSortCollider(bo1)
        collider.avoidSelfInteractionMask = 2
        O.engines = O.engines[:0] + [
            ForceResetter(),
            collider,
            InteractionLoop(ig2, [Ip2_FrictMat_FrictMat_FrictPhys()], law2),
            NewtonIntegrator(gravity=(0.0, -model.g, 0.0), damping=dem.damping),
        ]
        O.dt = self.dt
        O.trackEnergy = self.track_energy  # saved with every saveTmp state
        self.min_radius = min(self.member_radii)
        self.overlap_limit = dem.max_overlap_ratio * self.min_radius
        if self.sphere:
            self._member_s, self._member_r = np.zeros(1), np.array([a])
        else:
            self._member_s, self._member_r = np.array(s), np.array(r)
        self._bed_x = np.array(centres)
        self._refresh()
        return self

    def _refresh(self):
        """Re-fetch body handles (a loadTmp replaces every object) and restart the overlap bound."""
        self.state = st = self.O.bodies[self.grain_id].state
        self._overlap_exact = self.exact_overlap(st.pos[0], st.pos[1], self.inclination())
        self._overlap_bound = 0.0

    # ------------------------------------------------------------------ stepping
    def _advance(self, n, u_star):
        """n steps with the flow at u_star; one GrainFlow.forces call per step.

        Every step is checked right after it is taken (so a failure is reported at the step
        it happened, whatever ``check_every``): the centre inside the box around the bed
        (a NaN fails this test too), and the deepest overlap of any member with the three
        bed bodies below ``max_overlap_ratio`` of the smallest member radius. The overlap
        test is exact but costs ~10 us, so it runs only when it could fail: between exact
        tests the overlap can grow by at most the path of the farthest member point,
        |dx| + |dy| + a |d theta| per step, which is summed and compared with the margin
        left by the last exact test. The work of the flow force (drag dx + lift dy, from
        the displacement of each step) is summed into ``self.flow_work``.
        """
        O, V3 = self.O, self.Vector3
        st, gid, buoy = self.state, self.grain_id, self.buoyancy
        set_f = O.forces.setPermF
        forces, re_star, step = self.flow.forces, self.re_star, O.step
        x_lo, x_hi = -3.0 * self.r_bed, 5.0 * self.r_bed + 2 * self.a
        y_lo, y_hi = 0.0, 2.0 * self.r_bed + 4.0 * self.a
        atan2, a = math.atan2, self.a
        sphere = self.sphere
        limit = self.overlap_limit
        p = st.pos
        x, y = p[0], p[1]
        q = st.ori
        th = 0.0 if sphere else 2.0 * atan2(q[2], q[3])
        drag = lift = 0.0
        if u_star == 0.0:
            set_f(gid, V3(0.0, buoy, 0.0))
        work = 0.0
        bound = self._overlap_bound
        margin = limit - self._overlap_exact
        for k in range(1, n + 1):
            if u_star != 0.0:
                drag, lift = forces(u_star, y, th, re_star)
                set_f(gid, V3(drag, lift + buoy, 0.0))
            step()
            p = st.pos
            xn, yn = p[0], p[1]
            if sphere:
                thn = 0.0
            else:
                q = st.ori  # rotation about z only: (0, 0, sin(t/2), cos(t/2))
                thn = 2.0 * atan2(q[2], q[3])
            if not (y_lo < yn < y_hi and x_lo < xn < x_hi):
                self.steps += k
                self._overlap_bound = bound
                self._fail_step("thrown_off", f"grain thrown off or NaN position {tuple(p)} at step {O.iter}")
            work += drag * (xn - x) + lift * (yn - y)
            inc = abs(xn - x) + abs(yn - y) + a * abs(thn - th)
            bound += inc
            x, y, th = xn, yn, thn
            if not (bound <= margin):  # also true for a NaN
                ov = self.exact_overlap(x, y, th)
                if not (ov <= limit):
                    self.steps += k
                    self._overlap_bound = bound - inc  # the guarantee held at the step before
                    self.max_overlap = max(self.max_overlap, ov) if ov == ov else self.max_overlap
                    self._fail_step("overlap", f"overlap {ov / self.min_radius:.3g} of the smallest member radius "
                                    f"exceeds max_overlap_ratio = {self.dem.max_overlap_ratio:g} at step {O.iter}", overlap=ov)
                self._overlap_exact, bound = ov, 0.0
                margin = limit - ov
                self.max_overlap = max(self.max_overlap, ov)
        self._overlap_bound = bound
        self.flow_work += work
        self.steps += n
        self._check_state()

    def exact_overlap(self, x, y, th):
        """Deepest overlap [m] of any grain member with the three bed bodies (planar geometry).

        Member i at s_i on the major axis, radius r_i; bed circle j of radius R at (x_j, 0):
        overlap = r_i + R - |C + s_i e(th) - O_j|. A NaN input gives NaN.
        """
        s, r = self._member_s, self._member_r
        px = x + s * math.cos(th)
        py = y + s * math.sin(th)
        bx = self._bed_x[:, None]
        d = np.sqrt((px[None, :] - bx) ** 2 + py[None, :] ** 2)
        ov = (r[None, :] + self.r_bed) - d
        m = float(ov.max())
        return m if not np.isnan(ov).any() else math.nan

    def _fail_step(self, kind, message, overlap=None):
        self.failure = {"kind": kind, "step": self.O.iter, "steps_total": self.steps,
                        "overlap_over_min_radius": None if overlap is None else overlap / self.min_radius,
                        # overlap guaranteed at the step before (last exact value + path since)
                        "overlap_bound_before_over_min_radius": (self._overlap_exact + self._overlap_bound)
                        / self.min_radius}
        raise Unstable(message)

    def _check_state(self):
        st = self.state
        if not all(math.isfinite(v) for v in (*st.pos, *st.vel, *st.angVel)):
            raise Unstable(f"NaN in the grain state at step {self.O.iter}")

    def inclination(self):
        """Current inclination of the major axis [rad] (0 for a sphere)."""
        if self.sphere:
            return 0.0
        q = self.state.ori
        return 2.0 * math.atan2(q[2], q[3])

    def probe(self):
        """Position, speed, contacts with the three bed bodies, max overlap."""
        st = self.state
        p, v, w = st.pos, st.vel, st.angVel
        contacts = []
        overlap = 0.0
        for bid in self.bed_ids:
            touch = slide = False
            fn_max = 0.0
            for i in self.O.interactions.withBody(bid):
                if not i.isReal:
                    continue
                fn = i.phys.normalForce.norm()
                if fn <= 0.0:
                    continue
                touch = True
                overlap = max(overlap, i.geom.penetrationDepth)
                if fn > fn_max:  # a cylinder's contact state is that of its most loaded member
                    fn_max = fn
                    slide = i.phys.shearForce.norm() >= (1.0 - 1e-6) * self.mu * fn
            contacts.append((touch, slide))
        self.max_overlap = max(self.max_overlap, overlap)
        if overlap > self.overlap_limit:  # the contact law's own depth (the per-step test is geometric)
            self._fail_step("overlap", f"overlap {overlap / self.min_radius:.3g} of the smallest member radius "
                            f"exceeds max_overlap_ratio = {self.dem.max_overlap_ratio:g} at step {self.O.iter}")
        speed = max(math.hypot(v[0], v[1]), abs(w[2]) * self.a)
        return (p[0], p[1], self.inclination()), speed, contacts

    @staticmethod
    def label(contacts):
        (tb, sb), (td, sd), _ = contacts
        if tb and td:
            return "S" if (sb and sd) else None
        if td:
            return "SC" if sd else "R"
        return None

    # ------------------------------------------------------------------ holds
    def hold(self, tau_star, max_time, stop_at_rest=True):
        """Hold tau* from the current state until the grain passes, rests, or max_time [t_g].

        Returns (outcome, info): outcome in 'passed', 'rest', 'timeout'; info has the start and
        end position, whether the rest is a trapped move, and the labelled path.
        """
        self._tau_now = tau_star
        u_star = self.flow.u_star_of(tau_star) if tau_star > 0 else 0.0
        dem, a, r_bed = self.dem, self.a, self.r_bed
        n = dem.check_every
        v_rest = dem.rest_speed * math.sqrt(self.model.g * a)
        window = dem.rest_window * self.t_g
        t_max = max_time * self.t_g
        t0 = self.O.time
        start, _, _ = self.probe()
        e0 = self.energy_snapshot() if self.track_energy else None
        last = start
        path = {"R": 0.0, "S": 0.0, "SC": 0.0, "other": 0.0}
        rest_t, rest_pos = None, None
        onset, travelled = dem.mode_window * a, 0.0
        runs = []  # [label, x_start / a, x_end / a, path / a]: the contact history, run-length coded
        outcome = "timeout"
        while self.O.time - t0 < t_max:
            self._advance(n, u_star)
            pos, speed, contacts = self.probe()
            if travelled < onset:  # label the onset of motion only, see MODE_RULE
                dl = math.hypot(pos[0] - last[0], pos[1] - last[1]) + a * abs(pos[2] - last[2])
                lab = self.label(contacts) or "other"
                path[lab] += dl
                travelled += dl
                if runs and runs[-1][0] == lab:
                    runs[-1][2] = pos[0] / a
                    runs[-1][3] += dl / a
                else:
                    runs.append([lab, last[0] / a, pos[0] / a, dl / a])
            last = pos
            if pos[0] > r_bed and (contacts[2][0] or pos[0] > 2.0 * r_bed):
                outcome = "passed"
                break
            if stop_at_rest:
                if speed < v_rest:
                    if rest_t is None:
                        rest_t, rest_pos = self.O.time, pos
                    elif self.O.time - rest_t >= window:
                        shift = math.hypot(pos[0] - rest_pos[0], pos[1] - rest_pos[1]) + a * abs(pos[2] - rest_pos[2])
                        if shift < REST_SHIFT * a:
                            outcome = "rest"
                            break
                        rest_t, rest_pos = self.O.time, pos
                else:
                    rest_t = None
            self._progress(pos)
        end = last
        moved = math.hypot(end[0] - start[0], end[1] - start[1]) / a + abs(end[2] - start[2])
        trapped = outcome == "rest" and moved > dem.trap_distance
        energy = None
        if e0 is not None:
            energy = self.energy_balance(e0, self.energy_snapshot())
            energy.update(tau_star=tau_star, outcome=outcome)
            self.energy_holds.append(energy)
        return outcome, {
            "energy": energy,
            "tau_star": tau_star,
            "outcome": outcome,
            "trapped": trapped,
            "moved": moved,
            "sim_time_tg": (self.O.time - t0) / self.t_g,
            "end": end,
            "path": path,
            "runs": runs,
        }

    def energy_snapshot(self):
        """State energies [J] now, and YADE's cumulated dissipation (differences make a balance).

        YADE's ``O.energy.clear()`` is not used: after it the engines' cached entries stop
        reporting in this build (the items stay empty), so counters are differenced instead.
        """
        st = self.state
        v, w = st.vel, st.angVel
        e = dict(self.O.energy.items())
        return {
            "kinetic": 0.5 * self.mass * (v[0] ** 2 + v[1] ** 2) + 0.5 * self.inertia_z * w[2] ** 2,
            "potential": self.weight * st.pos[1],  # submerged weight: gravity and buoyancy
            "elastic": e.get("elastPotential", 0.0),
            "plastic": e.get("plastDissip", 0.0),
            "damping": e.get("nonviscDamp", 0.0),
            "flow_work": self.flow_work,
        }

    @staticmethod
    def energy_balance(e0, e1):
        """Work of the flow against kinetic, potential, elastic and dissipated energy of one hold.

        ``residual_rel`` = (work - dE_kin - dE_pot - dE_el - dissipated) divided by the largest of
        |work| and the sum of the magnitudes of the other terms (a hold without flow has no work).
        Dissipation: YADE's ``plastDissip`` (Coulomb slip of CundallStrack) and ``nonviscDamp``
        (NewtonIntegrator's local damping), both counted from ``e0`` to ``e1``.
        """
        plast, damp = e1["plastic"] - e0["plastic"], e1["damping"] - e0["damping"]
        work = e1["flow_work"] - e0["flow_work"]
        d_kin, d_pot = e1["kinetic"] - e0["kinetic"], e1["potential"] - e0["potential"]
        d_el = e1["elastic"] - e0["elastic"]
        residual = work - d_kin - d_pot - d_el - plast - damp
        scale = max(abs(work), abs(d_kin) + abs(d_pot) + abs(d_el) + abs(plast) + abs(damp), 1e-300)
        return {"flow_work_J": work, "d_kinetic_J": d_kin, "d_potential_J": d_pot, "d_elastic_J": d_el,
                "plastic_dissipation_J": plast, "damping_dissipation_J": damp, "residual_J": residual,
                "residual_rel": residual / scale, "scale_J": scale}

    def _progress(self, pos):
        every = self.dem.progress_every
        if every <= 0:
            return
        now = time.time()
        if now - self._last_progress >= every:
            self._last_progress = now
            lo, hi = self._bracket
            self.log(
                f"[dem f={self.f:g} alpha={self.alpha_deg:g} Re*={self.re_star:g}] tau*={self._tau_now:.5g} "
                f"bracket=({_fmt(lo)}, {_fmt(hi)}) x/a={pos[0] / self.a:.4f} y/a={pos[1] / self.a:.4f} "
                f"incl={math.degrees(pos[2]):.2f} deg steps={self.steps}"
            )

    def settle(self):
        """Gravity only, then zero the shear forces built while sinking in; repeated."""
        n = max(1, int(self.dem.settle_time * self.t_g / self.dt))
        for _ in range(self.dem.settle_cycles):
            self._advance(n, 0.0)
            for i in self.O.interactions:
                if i.isReal:
                    i.phys.shearForce = self.Vector3(0, 0, 0)
        self._advance(n, 0.0)
        pos, speed, contacts = self.probe()
        self.settled = {"x_over_a": pos[0] / self.a, "y_over_a": pos[1] / self.a,
                        "alpha_deg": math.degrees(pos[2]), "speed_over_sqrt_ga": speed / math.sqrt(self.model.g * self.a),
                        "touch_b": contacts[0][0], "touch_d": contacts[1][0]}
        return self.settled

    # ------------------------------------------------------------------ protocols
    def reference_tau(self):
        """Analytic rolling threshold if it exists, else the analytic minimum (first guesses)."""
        return self.analytic.get("rolling") or self.analytic_min

    def sphere_tau(self):
        """Analytic threshold of the sphere of the same Re* and regime [-]."""
        ref = shields_thresholds(1.0, 0.0, self.re_star, self.regime, self.model)
        return float(ref.tau_star_c[0])

    def tau_scale(self):
        """Load scale of the start: analytic minimum, or the sphere's when the grain cannot rest."""
        return self.analytic_min if self.analytic_min is not None else self.sphere_tau()

    def tau_cap(self):
        """Largest load tried: tau_cap_factor times the larger of the analytic minimum and the
        sphere's threshold (a grain balanced near its tipping point has a tiny analytic minimum,
        e.g. f = 0.25 at 25 deg, yet a trapped flat grain needs more than a sphere)."""
        return self.dem.tau_cap_factor * max(self.tau_scale(), self.sphere_tau())

    def run_bisection(self):
        dem = self.dem
        O = self.O
        scale = self.tau_scale()
        cap = self.tau_cap()
        tau_lo = dem.tau_start_factor * scale
        outcome, info = self.hold(tau_lo, dem.trial_time)
        self.trials.append(info)
        if outcome != "rest":
            return self._finish("failed", f"the grain did not rest at the start load tau* = {tau_lo:.4g} ({outcome})")
        history = [info["path"]] if info["trapped"] else []
        self.n_trapped += int(info["trapped"])
        O.saveTmp("lo")
        ref = self.reference_tau() or scale
        guesses = sorted(t for t in (ref * (1 - dem.bracket_rel), ref * (1 + dem.bracket_rel)) if t > tau_lo)
        growth = 2.0 * dem.bracket_rel
        tau_hi, hi_info, hi_stale = None, None, False
        while True:
            self._bracket = (tau_lo, tau_hi)
            if tau_hi is None:
                if guesses:
                    tau = guesses.pop(0)
                else:
                    tau = tau_lo * (1.0 + growth)
                    growth *= 2.0
                if tau > cap:
                    tau = cap if tau_lo < cap else None
                if tau is None:
                    return self._finish("none", f"no passage below the cap tau* = {cap:.4g}", tau_lo=tau_lo)
            elif hi_stale:
                tau = tau_hi
            else:
                if tau_hi / tau_lo - 1.0 <= dem.rel_tol:
                    break
                tau = math.sqrt(tau_lo * tau_hi)
                guesses = []
            O.loadTmp("lo")
            self._refresh()
            outcome, info = self.hold(tau, dem.trial_time)
            self.trials.append(info)
            if outcome in ("passed", "timeout"):
                self.n_timeouts += outcome == "timeout"
                tau_hi, hi_info, hi_stale = tau, dict(info, history=list(history)), False
            else:
                if info["trapped"]:
                    self.n_trapped += 1
                    history.append(info["path"])
                    hi_stale = tau_hi is not None
                tau_lo = tau
                O.saveTmp("lo")
                if tau_hi is not None and tau_hi <= tau_lo:
                    tau_hi, hi_stale = None, False
        return self._finish("ok", "", tau_lo=tau_lo, tau_hi=tau_hi, passing=hi_info)

    def run_staircase(self):
        """The paper's protocol: tau* raised in relative steps, each held staircase_hold t_g."""
        dem = self.dem
        scale = self.tau_scale()
        cap = self.tau_cap()
        tau = dem.tau_start_factor * scale
        history = []
        prev = None
        while tau <= cap:
            self._bracket = (prev, None)
            outcome, info = self.hold(tau, dem.staircase_hold, stop_at_rest=False)
            self.trials.append({k: v for k, v in info.items() if k != "path"})
            if outcome == "passed":
                return self._finish("ok", "", tau_lo=prev, tau_hi=tau, passing=dict(info, history=history))
            if info["moved"] > dem.trap_distance:
                self.n_trapped += 1
                history.append(info["path"])
            prev = tau
            tau *= 1.0 + dem.staircase_step
        return self._finish("none", f"no passage below the cap tau* = {cap:.4g}", tau_lo=prev)

    def _finish(self, status, reason, tau_lo=None, tau_hi=None, passing=None):
        mode, shares = "none", {}
        tau_c = None
        if status == "ok":
            tau_c = tau_hi if tau_lo is None else math.sqrt(tau_lo * tau_hi)
            total = {"R": 0.0, "S": 0.0, "SC": 0.0, "other": 0.0}
            for p in passing["history"] + [passing["path"]]:
                for k in total:
                    total[k] += p[k]
            mode = classify_mode(total)
            shares = total
        return {
            "status": status,
            "reason": reason,
            "tau_star_c": tau_c,
            "tau_star_lo": tau_lo,
            "tau_star_hi": tau_hi,
            "mode": mode,
            "labelled_path_over_a": {k: v / self.a for k, v in shares.items()},
            "passing_end": None if passing is None else {
                "x_over_a": passing["end"][0] / self.a, "y_over_a": passing["end"][1] / self.a,
                "inclination_deg": math.degrees(passing["end"][2])},
        }

    def run(self):
        """Build, settle and run the configured protocol; returns the result dict (never raises
        for a numerical failure: status 'unstable' or 'failed' with the reason)."""
        t0 = time.time()
        res = {"status": "failed", "reason": "", "tau_star_c": None, "mode": "none"}
        try:
            self.build()
            self.settle()
            res = self.run_bisection() if self.dem.protocol == "bisection" else self.run_staircase()
        except Unstable as exc:
            res = {"status": "unstable", "reason": str(exc), "tau_star_c": None, "mode": "none"}
        except Exception as exc:  # noqa: BLE001 - always write a result with the reason
            import traceback

            res = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}",
                   "traceback": traceback.format_exc(), "tau_star_c": None, "mode": "none"}
        res["wall_time_s"] = time.time() - t0
        res.update(self.summary())
        return res

    def summary(self):
        out = {
            "f": self.f,
            "alpha_deg": self.alpha_deg,
            "re_star": self.re_star,
            "regime": self.regime,
            "steps": self.steps,
            "dt": self.dt,
            "dt_crit": self.dt_crit,
            "n_spheres": 1 if self.sphere else self.dem.n_spheres,
            "k_n": self.k_n,
            "mass": self.mass,
            "inertia_z": self.inertia_z,
            "analytic": {"tau_star": self.analytic, "tau_star_c": self.analytic_min, "mode": self.analytic_mode,
                         "rests": self.rests, "resting_geometry": self.geom.as_dict()},
            "n_trapped": self.n_trapped,
            "n_timeouts": self.n_timeouts,
            "n_trials": len(self.trials),
            "trials": [{k: v for k, v in t.items() if k in ("tau_star", "outcome", "trapped", "moved", "sim_time_tg")}
                       for t in self.trials],
            "max_overlap_over_min_radius": self.max_overlap / min(getattr(self, "member_radii", [self.a])),
            "failure": self.failure,
            "energy_holds": self.energy_holds if self.track_energy else None,
            "mode_rule": MODE_RULE,
            "settings": self.dem.as_dict(),
            "model": self.model.as_dict(),
            "settled": getattr(self, "settled", None),
        }
        if hasattr(self, "state"):
            try:
                p = self.state.pos
                out["final"] = {"x_over_a": p[0] / self.a, "y_over_a": p[1] / self.a,
                                "inclination_deg": math.degrees(self.inclination()), "sim_time_s": self.O.time}
            except Exception:  # noqa: BLE001
                out["final"] = None
        return out


def _main_builtins_module():
    """YADE's import runs ``__builtins__.<label> = ...`` in ``__main__``'s namespace, which fails
    where ``__main__`` is an imported module (a multiprocessing "spawn" worker's ``__mp_main__``
    holds ``__builtins__`` as a dict): give it the builtins module, as a script has."""
    import builtins

    main = sys.modules.get("__main__")
    if main is not None and not isinstance(getattr(main, "__builtins__", builtins), type(builtins)):
        main.__builtins__ = builtins


def _num_or_none(x):
    x = float(x)
    return None if math.isnan(x) else x


def _fmt(x):
    return "-" if x is None else f"{x:.5g}"
