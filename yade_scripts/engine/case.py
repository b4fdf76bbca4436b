"""One DEM case: what to run (:class:`CaseSpec`), and the one way to run it (:func:`run`).

:func:`check` refuses a bad spec before YADE is imported (errors name the
field and its range). :func:`run` builds the scene, settles the grain, runs the
protocol and returns the record; it never raises for a numerical failure (the
record then has status ``unstable`` or ``failed``, the reason and, for an
unexpected error, the traceback). Every caller (the command line, the
Snakemake case script, the studies, the benchmarks) goes through it.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time
from collections import OrderedDict
from dataclasses import dataclass, field

from analytic.flow import GrainFlow, check_re_star
from analytic.geometry import GeometryError, check_alpha, resting_geometry
from analytic.options import ModelOptions
from analytic.shape import check_f
from analytic.thresholds import options_for_regime, shields_thresholds

from .grains import GrainProperties
from .modes import MODE_RULE
from .record import clean
from .settings import DemSettings, SettingsError

__all__ = ["CaseSpec", "CaseRun", "check", "run", "KINDS", "AnalyticReference", "forget_rest_states"]

#: Settings that do not change a settled grain (the load protocol's and the flow's): cases that differ
#: only in these (and in Re*) start from the same rest state.
PROTOCOL_ONLY_DEM = ("protocol", "passage", "rel_tol", "tau_start_factor", "tau_cap_factor", "bracket_rel", "bracket_growth",
                     "trial_time", "rest_speed", "rest_window", "trap_distance", "staircase_rel_step",
                     "staircase_hold", "mode_window", "progress_every", "flow_refresh", "rotation_tolerance_deg",
                     "ramp_time", "ramp_shape", "chunk_time", "chunk_path")
FLOW_ONLY_MODEL = ("nu", "profile", "regime", "xi", "y0_over_2r", "kappa", "log_datum", "velocity_average",
                   "drag_correction", "blend_exponent", "lift", "laminar_lift", "sphericity_axes",
                   "relative_velocity", "quadrature_nodes")
#: The least local damping a grain settles with (the trials have ``dem.damping``): see CaseRun.settle.
SETTLE_DAMPING = 0.2
#: Settled scenes of this process, by rest key (YADE's in-memory saveTmp states), most recent last.
_REST_STATES = OrderedDict()
_REST_KEEP = 32


def forget_rest_states():
    """Drop the settled scenes kept for reuse (the next case settles again)."""
    _REST_STATES.clear()

#: What a case does: find the threshold, or hold one load from the settled state.
KINDS = ("threshold", "hold")


@dataclass(frozen=True)
class CaseSpec:
    """Everything that decides one DEM case."""

    f: float
    alpha_deg: float
    re_star: float
    model: ModelOptions = field(default_factory=ModelOptions)
    dem: DemSettings = field(default_factory=DemSettings)
    regime: str | None = None  # None: the model's profile; auto / laminar / turbulent: the paper's branches
    kind: str = "threshold"
    hold_tau: float | None = None  # kind "hold": tau* held
    hold_time: float | None = None  # kind "hold": duration [sqrt(a/g)]; None: dem.trial_time
    stop_at_rest: bool = True  # kind "hold": end the hold once the grain rests
    track_energy: bool = False  # account the energy of every hold (O.trackEnergy: a few % slower)
    allow_unstable_dt: bool = False  # TEST ONLY: accept dem.dt above the stability limit
    label: str = ""  # a name for progress lines and records
    yaw_deg: float = 0.0  # yaw of the major axis from the flow direction [deg], [0, 180): 3D motion
    random_bed: dict | None = None  # a random bed of spheres (realisation.RandomBed fields) instead of the row
    perturbation: dict | None = None  # a replica's perturbation of the start (realisation.Perturbation fields)
    first_bracket: tuple | None = None  # the bisection's first two loads (tau_lo, tau_hi); None: around the analytic value
    natural: dict | None = None  # a surface grain of a deposited bed tested in place (yade_scripts.natural.inplace)

    @property
    def inclination_deg(self) -> float:
        """The inclination actually used (a sphere has none)."""
        return 0.0 if float(self.f) == 1.0 else float(self.alpha_deg)

    @property
    def yaw(self) -> float:
        """The yaw actually used [deg] (a sphere has none)."""
        return 0.0 if float(self.f) == 1.0 else float(self.yaw_deg)

    @property
    def planar(self) -> bool:
        """The grain moves in the flow plane: ``dem.motion`` planar, or auto without yaw or random bed."""
        if self.dem.motion == "auto":
            return self.yaw == 0.0 and self.random_bed is None and self.natural is None
        return self.dem.motion == "planar"

    @property
    def bed_spec(self):
        """The random bed (:class:`~.realisation.RandomBed`), or None for the row."""
        from .realisation import RandomBed

        return None if self.random_bed is None else RandomBed.from_mapping(self.random_bed)

    @property
    def natural_spec(self):
        """The grain in place (:class:`~yade_scripts.natural.inplace.InPlaceSpec`), or None."""
        if self.natural is None:
            return None
        from yade_scripts.natural.inplace import natural_spec

        return natural_spec(self.natural)

    @property
    def bed_kind(self) -> str:
        """'row', 'random' (a dropped grain on a random monolayer) or 'natural' (a grain in place)."""
        return "natural" if self.natural is not None else ("random" if self.random_bed is not None else "row")

    @property
    def perturbation_spec(self):
        from .realisation import Perturbation

        return None if self.perturbation is None else Perturbation.from_mapping(self.perturbation)

    @property
    def effective_model(self) -> ModelOptions:
        """The model options the case runs with (``regime`` selects the paper's profile)."""
        return options_for_regime(self.model, self.regime)

    @property
    def flow_regime(self) -> str:
        """The velocity profile at this Re*: 'continuous', 'laminar' or 'turbulent'."""
        return self.effective_model.branch(self.re_star)

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in (f.name for f in dataclasses.fields(self))}
        d["model"], d["dem"] = self.model.as_dict(), self.dem.as_dict()
        return d

    @classmethod
    def from_dict(cls, d) -> "CaseSpec":
        d = dict(d)
        d["model"] = ModelOptions.from_mapping(d.get("model") or {})
        d["dem"] = DemSettings.from_mapping(d.get("dem") or {})
        return cls(**d)


@dataclass(frozen=True)
class AnalyticReference:
    """The analytic model's answer for the case, and the load scales the protocols start from."""

    tau_star: dict  # mode -> tau* or None
    tau_star_c: float | None
    mode: str | None
    rests: bool
    rest_note: str
    sphere_tau: float

    @classmethod
    def of(cls, spec, re_star=None):
        """The row's answer for the case (``re_star``: the flow's Re* if not the case's, a grain in place)."""
        model = spec.effective_model
        re_star = spec.re_star if re_star is None else re_star
        sphere = float(shields_thresholds(1.0, 0.0, re_star, None, model).tau_star_c[0])
        try:
            thr = shields_thresholds(spec.f, spec.inclination_deg, re_star, None, model)
        except GeometryError as exc:  # e.g. f = 0.25 at 35 deg: gravity alone tips it
            return cls({"rolling": None, "sliding": None, "sc": None}, None, None, False, str(exc), sphere)
        tau = {k: clean(float(v[0])) for k, v in thr.tau_star.items()}
        return cls(tau, float(thr.tau_star_c[0]), str(thr.mode[0]), True, "", sphere)

    @property
    def scale(self) -> float:
        """Load scale of the start: analytic minimum, or the sphere's when the grain cannot rest."""
        return self.tau_star_c if self.tau_star_c is not None else self.sphere_tau

    @property
    def first_guess(self) -> float:
        """The analytic minimum threshold (the lowest load at which any mode can start), else the scale."""
        return self.tau_star_c or self.scale

    def cap(self, dem) -> float:
        """Largest load tried: tau_cap_factor times the larger of the analytic minimum and the
        sphere's threshold (a grain balanced near its tipping point has a tiny analytic minimum,
        e.g. f = 0.25 at 25 deg, yet a trapped flat grain needs more than a sphere)."""
        return dem.tau_cap_factor * max(self.scale, self.sphere_tau)

    def as_dict(self, geometry) -> dict:
        return {"tau_star": self.tau_star, "tau_star_c": self.tau_star_c, "mode": self.mode, "rests": self.rests,
                "resting_geometry": geometry.as_dict()}


def check(spec):
    """Refuse a bad spec before YADE is touched (OptionError / SettingsError naming the field).

    Returns the grain flow, its properties and its resting geometry.
    """
    return checked(spec)[:3]


#: The grains in place this process has prepared, by their inputs and their bed files' modification times: the
#: worker checks every case of a batch before the first runs, then runs each (and a retry with half the time
#: step), and each of these needs the same scene pieces (pure numpy, 50-100 ms for a spheroid's neighbourhood).
#: The scene pieces are only read, never changed, after :func:`~yade_scripts.natural.inplace.prepare`.
_PREPARED: dict = {}
_PREPARED_MAX = 128


def _prepared(prepare, natural, *args):
    folder = os.path.dirname(os.path.abspath(natural.bed))
    stamp = tuple(os.stat(os.path.join(folder, n)).st_mtime_ns if os.path.exists(os.path.join(folder, n)) else None
                  for n in ("bed.npz", "stats.json", "surface_grains.csv"))
    key = (natural, args, stamp)
    if key not in _PREPARED:
        if len(_PREPARED) >= _PREPARED_MAX:
            _PREPARED.clear()
        _PREPARED[key] = prepare(natural, *args)
    return _PREPARED[key]


def checked(spec):
    """:func:`check`, and for a grain in place its scene pieces and the flow's Re* (else None and the
    case's Re*): (flow, properties, resting geometry, in-place scene, Re* of the flow)."""
    check_f(spec.f, "f")
    check_alpha(spec.alpha_deg, "alpha")
    check_re_star(spec.re_star, "re_star")
    options_for_regime(spec.model, spec.regime)  # a bad regime name is refused here
    if spec.kind not in KINDS:
        raise SettingsError(f"kind = {spec.kind!r} is not one of {', '.join(map(repr, KINDS))}")
    if spec.kind == "hold":
        if spec.hold_tau is None or not (math.isfinite(spec.hold_tau) and spec.hold_tau >= 0):
            raise SettingsError(f"hold_tau = {spec.hold_tau!r} must be a number >= 0")
        if spec.hold_time is not None and not (math.isfinite(spec.hold_time) and spec.hold_time > 0):
            raise SettingsError(f"hold_time = {spec.hold_time!r} must be > 0")
    if not (isinstance(spec.yaw_deg, (int, float)) and 0.0 <= spec.yaw_deg < 180.0):
        raise SettingsError(f"yaw_deg = {spec.yaw_deg!r} is outside the allowed range [0, 180) deg")
    bed, perturbation = spec.bed_spec, spec.perturbation_spec  # RealisationError names a bad field
    natural = spec.natural_spec  # NaturalError names a bad field
    if natural is not None:
        for name, bad in (("random_bed", bed is not None), ("perturbation", perturbation is not None),
                          ("yaw_deg", spec.yaw_deg != 0.0), ("alpha_deg", spec.alpha_deg != 0.0),
                          ("dem.motion = 'planar'", spec.dem.motion == "planar")):
            if bad:
                raise SettingsError(f"{name} cannot be used with natural: a grain tested in place keeps its own "
                                    "deposited pocket and pose (give alpha_deg 0, yaw_deg 0, no random_bed or "
                                    "perturbation, motion auto or 3d)")
    if spec.first_bracket is not None:
        fb = spec.first_bracket
        if not (len(fb) == 2 and all(isinstance(t, (int, float)) and math.isfinite(t) and t > 0 for t in fb)
                and fb[0] < fb[1]):
            raise SettingsError(f"first_bracket = {fb!r} must be two loads 0 < tau_lo < tau_hi")
    if spec.dem.motion == "planar" and (spec.yaw != 0.0 or bed is not None):
        raise SettingsError("dem.motion = 'planar' cannot be used with a yaw or a random bed: the grain "
                            "leaves the flow plane (use motion 'auto' or '3d')")
    if spec.dem.body == "levelset" and not spec.planar:
        raise SettingsError("body = 'levelset' cannot be used with a yaw or a random bed: the level-set "
                            "grain is a twoD ellipse that moves in the flow plane only")
    model, dem = spec.effective_model, spec.dem
    if bed is not None and bed.size_ratio != model.r_bed_over_a:
        raise SettingsError(f"random_bed.size_ratio = {bed.size_ratio:g} differs from model.r_bed_over_a = "
                            f"{model.r_bed_over_a:g}: the flow's datum (the bed top, the virtual level below it) is "
                            f"the bed's; set model.r_bed_over_a = {bed.size_ratio:g}")
    if float(spec.f) < 1.0 and dem.body == "clump":
        # the static overlap ~ a / kn_factor against the clump's smallest member, the tips of radius f^2 a:
        # it must stay below half the overlap that counts as unstable
        ratio = 1.0 / (dem.kn_factor * float(spec.f) ** 2)
        if ratio > 0.5 * dem.max_overlap_ratio:
            f_min = math.sqrt(2.0 / (dem.kn_factor * dem.max_overlap_ratio))
            kn_min = 2.0 / (dem.max_overlap_ratio * float(spec.f) ** 2)
            raise SettingsError(
                f"f = {spec.f:g} is too flat for kn_factor = {dem.kn_factor:g}: the static contact overlap "
                f"(a / kn_factor) would be {ratio:.2g} of the smallest clump member's radius (f^2 a), above half "
                f"of max_overlap_ratio = {dem.max_overlap_ratio:g}; use f >= {f_min:.3g}, or kn_factor >= "
                f"{kn_min:.3g} (the time step shrinks with it)")
    a = dem.a
    inplace, re_flow = None, float(spec.re_star)
    if natural is not None:
        from yade_scripts.natural.inplace import NaturalError, bed_shape, load_bed_data, prepare

        shape, f_bed, _ = bed_shape(load_bed_data(natural.bed))
        if float(spec.f) != f_bed:
            raise NaturalError(f"f = {spec.f:g} differs from the bed's f = {f_bed:g} (natural.bed = {natural.bed!r}, "
                               f"a bed of {shape}s): a grain tested in place has the bed's shape")
        inplace = _prepared(prepare, natural, a, dem.n_spheres, model.r_bed_over_a * a, model.xi, model.kappa)
        # the bed's roughness sets the profile's y0; its Re* is the bed's (on D50), the grain's own u* d / nu
        model = dataclasses.replace(model, y0_over_2r=inplace.y0_over_2r)
        re_flow = float(spec.re_star) * inplace.d_over_d50
    flow = GrainFlow(a, spec.f, spec.flow_regime, model, **({} if inplace is None else inplace.flow_kwargs()))
    props = GrainProperties.of(flow, model, dem)
    if dem.dt is not None and dem.dt > props.dt_crit and not spec.allow_unstable_dt:
        raise SettingsError(
            f"dt = {dem.dt:g} s is above the stability limit dt_crit = {props.dt_crit:.4g} s "
            f"(sqrt(min(m, I_z/a^2)/k_n) for kn_factor = {dem.kn_factor:g}, a = {a:g} m); "
            f"use dt <= {props.dt_crit:.4g} s or set dt_safety instead"
        )
    geom = resting_geometry(spec.f, spec.inclination_deg, a=a, r_bed=model.r_bed_over_a * a)
    return flow, props, geom, inplace, re_flow


def start_state(spec, geom):
    """Where the grain starts: centre (x, y, z) [m], inclination and yaw [rad].

    The paper's case: the analytic rest position. A yawed grain on the row: touching both cylinders
    (:func:`~.realisation.row_start`). A random bed: dropped over its drop point, 0.02 a clear of
    every bed sphere. A replica's perturbation is added last."""
    from .grains import clump_members
    from .realisation import axis_of, drop_point, drop_start, lattice_centres, perturbed, row_start

    a, f = spec.dem.a, float(spec.f)
    alpha_deg, yaw_deg = spec.inclination_deg, spec.yaw
    bed = spec.bed_spec
    if spec.natural is not None:
        raise ValueError("a grain in place starts where its scene puts it (CaseRun.scene_spec)")
    if bed is not None:
        centres = lattice_centres(bed, a)
        x0, z0 = drop_point(bed, a)
        s, r = ([0.0], [a]) if f == 1.0 else clump_members(a, f, spec.dem.n_spheres)
        axis = axis_of(math.radians(alpha_deg), math.radians(yaw_deg))
        y0 = drop_start(centres, bed.size_ratio * a, s, r, x0, z0, axis, 0.02 * a)
        centre = (x0, y0, z0)
    elif spec.planar:
        centre = (geom.centre[0], geom.centre[1], 0.0)
    else:
        centre = row_start(f, alpha_deg, yaw_deg, a, spec.effective_model.r_bed_over_a * a)[0]
    centre, alpha_deg, yaw_deg = perturbed(centre, alpha_deg, yaw_deg, a, spec.perturbation_spec, spec.planar)
    if spec.planar and spec.perturbation is None:
        return (geom.centre[0], geom.centre[1]), geom.alpha, 0.0  # the paper's start, as before
    return centre, (0.0 if f == 1.0 else math.radians(alpha_deg)), (0.0 if f == 1.0 else math.radians(yaw_deg))


class NoPocket(RuntimeError):
    """The grain found no pocket to rest in (rolled off the bed, or never came to rest); on the row,
    status ``cannot-rest``: it could not rest against both cylinders (it tipped over, or kept moving)."""

    def __init__(self, message, status="no-pocket"):
        super().__init__(message)
        self.status = status


class CaseRun:
    """The parts of one running case: build, settle, protocol, summary (:func:`run` calls them in turn)."""

    def __init__(self, spec, log, engine=None):
        from .driver import Counters
        from .protocols import History

        self.spec = spec
        self.log = log
        self.flow, self.props, self.geom, self.inplace, self.re_star = checked(spec)
        self.reference = AnalyticReference.of(spec, self.re_star)
        self.counters = Counters()
        self.history = History()
        self._engine = engine  # None: the process's engine of dem.engine
        self.engine = self.scene = self.bed = self.driver = None
        self.settled = None
        self.timing = {}  # wall time [s] of build, settle and protocol (the trials have theirs)
        self.settle_steps = 0
        self.settle_reused = False

    @property
    def label(self):
        spec = self.spec
        return spec.label or f"f={spec.f:g} alpha={spec.inclination_deg:g} Re*={spec.re_star:g}"

    def scene_spec(self):
        """The engine-neutral scene of this case (:func:`.scenes.scene_of`)."""
        from .scenes import scene_of

        spec = self.spec
        if self.inplace is not None:
            from .scenes import natural_scene

            return natural_scene(spec.effective_model, spec.dem, self.props, self.inplace,
                                 track_energy=spec.track_energy)
        centre, alpha, yaw = start_state(spec, self.geom)
        return scene_of(spec.effective_model, spec.dem, self.props, centre, alpha, yaw=yaw, planar=spec.planar,
                        random_bed=spec.bed_spec, track_energy=spec.track_energy)

    def _driver(self):
        from .driver import Driver

        self.driver = Driver(self.engine, self.scene, self.bed, self.props, self.flow, self.re_star,
                             self.spec.dem, self.counters, log=self.log, label=self.label)
        # the fluid at rest (settling) damps the grain where the fluid is dense (where the added mass is on:
        # water), with the viscosity of the case's trials (nu = u* d_eq / Re* at the load scale); in air it
        # is negligible and left out, so that a settled state serves every Re*
        self.driver.still_u_star = self.flow.u_star_of(self.reference.scale) if self.props.added_mass_on else None
        return self.driver

    def engine_instance(self):
        """The engine this case runs on (the one given, or the process's engine of ``dem.engine``)."""
        from .engines import engine_for

        return self._engine or engine_for(self.spec.dem.engine)

    def build(self):
        from .scenes import geometry_of

        self.engine = self.engine_instance()
        self.scene = self.scene_spec()
        self.engine.build(self.scene)
        self.bed = geometry_of(self.scene, self.props.a, self.spec.bed_spec, self.inplace)
        self._driver().restart()

    def rest_key(self):
        """What decides the settled state: shape, inclination, scene and contact settings, densities."""
        spec = self.spec
        dem = {k: v for k, v in spec.dem.as_dict().items() if k not in PROTOCOL_ONLY_DEM}
        model = {k: v for k, v in spec.effective_model.as_dict().items() if k not in FLOW_ONLY_MODEL}
        key = [float(spec.f), spec.inclination_deg, dem, model, bool(spec.track_energy)]
        if self.props.added_mass_on and spec.effective_model.relative_velocity:
            key.append(float(spec.re_star))  # the fluid at rest damps the settling with the case's viscosity
        if spec.yaw or spec.random_bed is not None or spec.perturbation is not None:
            key += [spec.yaw, spec.random_bed, spec.perturbation]
        if spec.natural is not None:
            key.append(spec.natural_spec.as_dict())
        return json.dumps(key, sort_keys=True)

    def prepare(self, reuse=True):
        """Build and settle, or start from this process's settled state of the same rest key.

        Either way the protocol starts from the saved state, restored: a case that settled itself and a
        case that reuses the rest of another Re* start from the same bits (tested).
        """
        key = self.rest_key()
        hit = _REST_STATES.get(key) if reuse else None
        if hit is not None and (self._engine or None) is not hit["engine_arg"]:
            hit = None
        if hit is None:
            self.build()
            self.settle()
            name = f"settled{len(_REST_STATES)}_{id(self)}"
            self.engine.save(name)
            _REST_STATES[key] = hit = {"name": name, "engine": self.engine, "engine_arg": self._engine or None,
                                       "scene": self.scene, "bed": self.bed, "bed_state": self.bed.state_of(),
                                       "settled": dict(self.settled), "max_overlap": self.counters.max_overlap,
                                       "settle_steps": self.settle_steps}
            while len(_REST_STATES) > _REST_KEEP:
                _REST_STATES.popitem(last=False)
            self.settle_reused = False
        else:
            _REST_STATES.move_to_end(key)
            self.engine, self.scene, self.bed = hit["engine"], hit["scene"], hit["bed"]
            self.engine.restore(hit["name"])  # first: the engine may hold another grain's scene now
            self._driver()
            self.settled = dict(hit["settled"])
            self.counters.max_overlap = hit["max_overlap"]
            self.settle_reused = True
        self.engine.restore(hit["name"])
        self.bed.set_state(hit["bed_state"])
        self.driver.restart()

    def settle(self):
        """Gravity only, then zero the shear forces built while sinking in; repeated; then held without
        flow until the grain is at rest (the rest test of the trials), at most ``trial_time``.

        The grain settles with at least :data:`SETTLE_DAMPING` of local damping: a static rest does not
        depend on the damping that brought the grain to it, and where ``dem.damping`` is 0 (water, whose
        drag is meant to damp a moving grain) the fluid at rest hardly damps a grain rocking in its pocket
        (the drag on a slow grain is second order in its speed), so an undamped grain at Re* = 1000 in
        water did not come to rest in 300 sqrt(a/g). The trials run with ``dem.damping``."""
        from .driver import Unstable
        from .protocols import hold

        dem, dr = self.spec.dem, self.driver
        damped = dem.damping < SETTLE_DAMPING and self.engine.set_damping(SETTLE_DAMPING)
        try:
            self._settle(dem, dr, Unstable, hold)
        finally:
            if damped:
                self.engine.set_damping(dem.damping)  # before the settled state is saved: the trials' damping
        return self.settled

    def _settle(self, dem, dr, Unstable, hold):
        n = max(1, int(dem.settle_time * self.props.t_g / self.props.dt))
        steps0 = self.counters.steps
        for _ in range(dem.settle_cycles):
            dr.advance(n, 0.0)
            self.engine.zero_shear()
        dr.advance(n, 0.0)
        outcome, info = hold(dr, self.flow, dem, 0.0, dem.trial_time, history=None)
        self.settle_steps = self.counters.steps - steps0
        st = self.engine.state()
        if outcome != "rest":
            if not self.spec.planar or not self.reference.rests:
                raise NoPocket(f"the grain did not come to rest under gravity within trial_time "
                               f"{dem.trial_time:g} sqrt(a/g) ({outcome})", self._no_rest_status())
            # the row holds an in-plane grain that can rest: still moving is a numerical vibration
            self.counters.failure = {"kind": "vibration", "step": self.engine.steps}
            raise Unstable(f"the grain still moves at {dr.speed(st) / math.sqrt(self.flow.options.g * self.props.a):.2g} "
                           f"sqrt(g a) after {info['sim_time_tg'] + (dem.settle_cycles + 1) * dem.settle_time:.0f} "
                           "sqrt(a/g) without flow, where the analytic model says it rests: a numerical vibration "
                           "(the time step is too large for its contacts: lower dt_safety)")
        pos = dr.pose(st)
        contacts = dr.contact_states()
        a = self.props.a
        self.settled = {"x_over_a": pos[0] / a, "y_over_a": pos[1] / a, "alpha_deg": math.degrees(pos[2]),
                        "speed_over_sqrt_ga": dr.speed(st) / math.sqrt(self.flow.options.g * a),
                        "touch_b": contacts[0][0], "touch_d": contacts[1][0]}
        if not self.spec.planar:
            pocket = dr.find_pocket(st)
            self.settled.update(z_over_a=pos[3] / a, yaw_deg=math.degrees(dr.yaw(st)), axis=list(pos[4:7]),
                                pocket=pocket)
            if pocket is None or pos[0] >= self.bed.x_pass:
                raise NoPocket("the grain rests on no bed body it could pass (no downstream contact, or "
                               "it tipped over its downstream neighbour while it settled)", self._no_rest_status())
            if self.bed.kind != "row":  # the contact groups follow the pocket just read
                contacts = dr.contact_states()
                self.settled.update(touch_b=contacts[0][0], touch_d=contacts[1][0])
            if self.inplace is not None:
                # how far it moved from its deposited pose while it settled: the centre horizontally (not the lift and
                # the drop back into the pocket) and a times the turn of its axis
                ip = self.inplace
                moved = math.hypot(st.pos[0] - ip.deposited_centre[0], st.pos[2] - ip.deposited_centre[2])
                if self.flow.f < 1.0:  # either sense of the axis is the same grain
                    e = pos[4:7]
                    moved += a * min(math.dist(e, ip.axis), math.dist(e, tuple(-v for v in ip.axis)))
                self.settled["moved_from_deposit_over_a"] = moved / a
        return self.settled

    def _no_rest_status(self):
        return "no-pocket" if self.spec.random_bed is not None and self.spec.natural is None else "cannot-rest"

    def protocol(self):
        from .protocols import bisection, hold, staircase

        spec, dem, ref, dr = self.spec, self.spec.dem, self.reference, self.driver
        if spec.kind == "hold":
            # one trial: the load ramped at the rate of the threshold protocol's trials, then held
            outcome, info = hold(dr, self.flow, dem, spec.hold_tau, spec.hold_time or dem.trial_time,
                                 stop_at_rest=spec.stop_at_rest, history=self.history, scale=ref.scale)
            self.history.trials.append(info)
            return {"status": "ok", "reason": "", "tau_star_c": None, "mode": "none",
                    "hold": {k: v for k, v in info.items() if k != "path"},
                    "hold_path_over_a": {k: v / self.props.a for k, v in info["path"].items()}}
        scale, guess, cap = ref.scale, ref.first_guess, ref.cap(dem)
        pocket = self.pocket_reference()
        if pocket is not None and pocket["tau_star_c"]:
            # a bed of spheres: the load scale, the first guess and the cap from the pocket the grain found
            scale = guess = pocket["tau_star_c"]
            cap = dem.tau_cap_factor * max(scale, ref.sphere_tau)
        if self.inplace is not None:
            # a grain in place: also the pocket the bed's statistics measured (the settled pocket's pivot, the
            # two contacts farthest downstream, can miss the one it turns over: its balance is then 0 or None)
            measured = (self.measured_pocket_reference() or {}).get("tau_star_c")
            values = [t for t in ((pocket or {}).get("tau_star_c"), measured) if t]
            if values:
                scale = guess = values[0]
                cap = dem.tau_cap_factor * max(*values, ref.sphere_tau)
        if self.inplace is not None and not self.flow_reaches(cap):
            from .protocols import finish

            return finish(dr, "no-flow", f"the flow exerts no force on the grain in its pocket even at the cap tau* = "
                          f"{cap:.4g}: all of it is below the profile's start or in the shelter, so it cannot move "
                          "at any load (every other grain is fixed)")
        if dem.protocol == "bisection":
            return bisection(dr, self.flow, dem, scale, guess, cap, self.history, first=spec.first_bracket)
        return staircase(dr, self.flow, dem, scale, cap, self.history)

    def flow_reaches(self, tau_star):
        """Whether the flow at tau* exerts any force (drag or lift) on the grain at rest where it settled. A grain
        in place with none cannot move at any load: its drag and lift scale with the load, every other body is
        fixed, and at rest gravity alone holds it (the shelter level stays where it is)."""
        dr = self.driver
        st = self.engine.state()
        fx, fy, fz = dr.step_forces(self.flow.u_star_of(tau_star))(st.pos[1], dr.axis(st), (0.0, 0.0, 0.0))
        return bool(fx or fy or fz)

    def pocket_reference(self):
        """On a bed of spheres, the analytic threshold of the pocket the grain settled in: rolling over its
        pivot (:func:`analytic.pocket.rolling_threshold`, the pivot-angle moment balance with the drag and
        lift of the shared core); None on the row (the analytic model of :class:`AnalyticReference` is
        the row's own) or without a pocket."""
        if self.spec.bed_kind == "row" or not self.settled or not (self.settled.get("pocket") or {}).get("pivot_points"):
            return None
        from analytic.pocket import rolling_threshold

        s, a = self.settled, self.props.a
        centre = (s["x_over_a"] * a, s["y_over_a"] * a, s["z_over_a"] * a)
        axis = s.get("axis") or (1.0, 0.0, 0.0)
        r = rolling_threshold(self.flow, self.re_star, centre, axis, s["pocket"]["pivot_points"])
        self.settled["analytic_pocket"] = r
        return r

    def measured_pocket_reference(self):
        """A grain in place: the analytic threshold of rolling over the pivot the bed's statistics measured at
        its deposited pose (the two downstream support contacts of :mod:`yade_scripts.natural.stats`), with
        the drag and lift of the same flow (datum, roughness, shelter); None without a measured pivot."""
        ip = self.inplace
        if ip is None or not ip.pivot_points:
            return None
        from analytic.pocket import rolling_threshold

        return rolling_threshold(self.flow, self.re_star, ip.deposited_centre, ip.axis, ip.pivot_points)

    def flow_terms(self):
        """Which fluid terms the case applied (the record says so)."""
        p, fl = self.props, self.flow
        return {"profile": fl.profile, "lift": fl.lift, "buoyancy": True,
                "relative_velocity": bool(self.spec.effective_model.relative_velocity),
                "added_mass": p.added_mass_on, "added_mass_axial_over_mass": p.added_mass_axial / p.mass,
                "added_mass_transverse_over_mass": p.added_mass_transverse / p.mass,
                "added_inertia_over_inertia": p.added_inertia / p.inertia_z,
                "density_ratio": self.spec.effective_model.rho_f / self.spec.effective_model.rho_s}

    def summary(self):
        spec, p, c, h = self.spec, self.props, self.counters, self.history
        min_radius = p.a if self.scene is None else self.scene.grain.min_radius
        out = {
            "f": float(spec.f),
            "alpha_deg": spec.inclination_deg,
            "re_star": float(spec.re_star),
            "regime": spec.flow_regime,
            "kind": spec.kind,
            "engine": spec.dem.engine if self.engine is None else self.engine.name,
            "protocol": spec.dem.protocol,
            "yaw_deg": spec.yaw,
            "motion": "planar" if spec.planar else "3d",
            "bed_kind": spec.bed_kind,
            "random_bed": None if spec.random_bed is None else spec.bed_spec.as_dict(),
            "perturbation": None if spec.perturbation is None else spec.perturbation_spec.as_dict(),
            "first_bracket": None if spec.first_bracket is None else list(spec.first_bracket),
            "steps": c.steps,
            "chunks": c.chunks,
            "dt": p.dt,
            "dt_crit": p.dt_crit,
            "n_spheres": (1 if p.is_sphere else spec.dem.n_spheres) if self.inplace is None else len(self.inplace.member_r),
            "k_n": p.k_n,
            "mass": p.mass,
            "inertia_z": p.inertia_z,
            "analytic": dict(self.reference.as_dict(self.geom),
                             applies_to="row" if spec.bed_kind == "row" else "the row, not this bed"),
            "analytic_pocket": (self.settled or {}).get("analytic_pocket"),
            "n_trapped": h.n_trapped,
            "n_timeouts": h.n_timeouts,
            "n_trials": len(h.trials),
            "trials": [{k: v for k, v in t.items()
                        if k in ("tau_star", "outcome", "trapped", "moved", "sim_time_tg", "steps", "wall_s")}
                       for t in h.trials],
            "timing": dict(self.timing, settle_steps=0 if self.settle_reused else self.settle_steps),
            "settle_reused": self.settle_reused,
            "max_overlap_over_min_radius": c.max_overlap / min_radius,
            "failure": c.failure,
            "energy_holds": h.energy_holds if spec.track_energy else None,
            "mode_rule": MODE_RULE,
            "settings": spec.dem.as_dict(),
            "model": self.flow.options.as_dict(),
            "flow_terms": self.flow_terms(),
            "settled": self.settled,
            "final": None,
        }
        if self.inplace is not None:
            nat = dict(self.inplace.record(), options=spec.natural_spec.options.as_dict(), bed=spec.natural_spec.bed,
                       re_star_grain=self.re_star, re_star_basis="the bed's D50 (re_star); re_star_grain: u* d_eq / nu",
                       analytic_measured_pocket=self.measured_pocket_reference())
            out["natural"] = nat
        if self.engine is not None and self.driver is not None:
            try:
                st = self.engine.state()
                pos = self.driver.pose(st)
                out["final"] = {"x_over_a": pos[0] / p.a, "y_over_a": pos[1] / p.a,
                                "inclination_deg": math.degrees(pos[2]), "sim_time_s": self.engine.time}
                if not spec.planar:
                    out["final"].update(z_over_a=pos[3] / p.a, yaw_deg=math.degrees(self.driver.yaw(st)))
            except Exception as exc:  # noqa: BLE001 - a summary never hides the case's own result
                out["final"] = {"error": f"{type(exc).__name__}: {exc}"}
        return out


def run(spec, log=None, reuse_rest=True, engine=None) -> dict:
    """Run one case and return its record (see the module docstring).

    A spec refused by :func:`check` raises its OptionError / SettingsError (callers check first);
    everything after that ends in a record. With ``reuse_rest`` a case whose settled state this
    process already has (the same grain and settings at another Re*) starts from it.
    """
    from .record import failure_record
    from .driver import Unstable

    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    t0 = time.time()
    r = CaseRun(spec, log, engine=engine)
    timing = r.timing
    try:
        t = time.perf_counter()
        r.prepare(reuse=reuse_rest)
        timing["build_and_settle_s"] = time.perf_counter() - t
        t = time.perf_counter()
        res = r.protocol()
        timing["protocol_s"] = time.perf_counter() - t
    except NoPocket as exc:
        res = {"status": exc.status, "reason": str(exc), "tau_star_c": None, "mode": "none"}
    except Unstable as exc:
        if r.settled is None and not spec.planar and (r.counters.failure or {}).get("kind") == "thrown_off":
            res = {"status": r._no_rest_status(), "reason": f"the grain left the bed while it settled: {exc}",
                   "tau_star_c": None, "mode": "none"}
        else:
            res = {"status": "unstable", "reason": str(exc), "tau_star_c": None, "mode": "none"}
    except Exception as exc:  # noqa: BLE001 - always a record, with the traceback
        res = failure_record(exc)
    res["wall_time_s"] = time.time() - t0
    res.update(r.summary())
    if "natural" in res:  # the threshold on the bed's D50, as the flume data give theirs
        d = res["natural"]["d_over_d50"]
        res["natural"]["tau_star_c_d50"] = None if res.get("tau_star_c") is None else res["tau_star_c"] * d
    return honest_status(res, spec)


def honest_status(res, spec):
    """Say where the grain was when it moved: ``rotated`` for a grain that rests in a pose other than the
    one asked, ``cannot-rest`` for one that finds no rest where the analytic model says it has none.

    A grain that settled farther than ``dem.rotation_tolerance_deg`` from the requested inclination (or,
    free in 3D on the row, whose axis turned farther than that from the requested one) answers a different question: its
    threshold is kept, with status ``rotated`` and the settled pose (``settled_alpha_deg``,
    ``settled_yaw_deg``). A grain dropped on a random bed is asked no pose: it finds its own, which the
    record gives with its pocket. A grain the analytic model says cannot rest on both cylinders reports
    ``cannot-rest`` when the DEM finds no rest on both contacts either. ``failed`` and ``unstable`` are
    never rewritten: they are numerical outcomes, not physical ones (the reason then says what the
    analytic model expected).
    """
    settled = res.get("settled") or {}
    tol = spec.dem.rotation_tolerance_deg
    res["requested_alpha_deg"] = spec.inclination_deg
    res["settled_alpha_deg"] = settled.get("alpha_deg")
    status = res.get("status")
    if not spec.planar:
        res["requested_yaw_deg"] = spec.yaw
        res["settled_yaw_deg"] = settled.get("yaw_deg")
        res["pocket"] = settled.get("pocket")
    if status in ("failed", "unstable"):
        if not (res.get("analytic") or {}).get("rests", True):
            res["reason"] = (f"{res.get('reason')} (the analytic model says this grain cannot rest on both "
                             f"cylinders at {spec.inclination_deg:g} deg)")
        return res
    if spec.natural is not None:  # a grain in place: did it stay in its deposited pocket while it settled?
        moved = settled.get("moved_from_deposit_over_a")
        if status == "ok" and moved is not None and moved > spec.dem.trap_distance:
            res["status"] = "repocketed"
            res["reason"] = (f"the grain moved {moved:.3g} a (horizontally and in turn) from its deposited pose while "
                             "it settled under gravity "
                             f"(more than trap_distance {spec.dem.trap_distance:g} a): the threshold is that of the "
                             "pocket it settled in")
        return res
    if spec.random_bed is not None or float(spec.f) == 1.0 or not settled:
        return res
    if spec.planar or not settled.get("axis"):
        turned = abs(settled["alpha_deg"] - spec.inclination_deg)
    else:  # the angle between the asked and the settled axis, either sense
        from .realisation import axis_of

        asked_axis = axis_of(math.radians(spec.inclination_deg), math.radians(spec.yaw))
        dot = abs(sum(u * v for u, v in zip(asked_axis, settled["axis"])))
        turned = math.degrees(math.acos(min(1.0, dot)))
        res["settled_turn_deg"] = turned
    rotated = turned > tol
    rested = bool(settled.get("touch_b") and settled.get("touch_d"))
    if not (res.get("analytic") or {}).get("rests", True) and not rested:
        res["status"] = "cannot-rest"
        res["reason"] = (f"the analytic model says this grain cannot rest on both cylinders at "
                         f"{spec.inclination_deg:g} deg, and the DEM found no rest either"
                         + (f" ({status}: {res.get('reason')})" if status not in ("ok", "none") else ""))
        res["tau_star_c"], res["mode"] = None, "none"
    elif rotated and status == "ok":
        res["status"] = "rotated"
        where = f"{settled['alpha_deg']:.1f} deg inclination"
        asked = f"{spec.inclination_deg:g}"
        if not spec.planar:
            where += f", {settled['yaw_deg']:.1f} deg yaw"
            asked += f" and {spec.yaw:g}"
        res["reason"] = (f"settled at {where}, not the requested {asked} (tolerance {tol:g} deg): the threshold "
                         "is that of the settled grain")
    return res
