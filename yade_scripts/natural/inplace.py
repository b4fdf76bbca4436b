"""A surface grain of a deposited bed tested in place: which grain, with which options, and its scene as data.

A DEM case with ``natural = {"bed": ..., "pick": k, ...}`` (:class:`~yade_scripts.engine.case.CaseSpec`)
tests one surface grain of a saved bed (:mod:`.store`, its statistics beside it: :mod:`.stats`) in
its own deposited pocket and pose, with everything around it fixed. This module turns the bed and
the options into the pieces of that scene (pure numpy: it runs before YADE is imported, so a bad
option or a stale bed is refused with its key before any run):

- **which grain** (:func:`pick_order`): the k-th grain of the bed's pick order, or a grain by index.
  The candidates are the bed's *surface grains*, by the surface rule of :mod:`.stats` (at least half
  of the grain's plan projection seen from above, and no grain resting on it). The order spreads any
  prefix over the surface and over the exposure: the k-th point of the Halton sequence in bases 2, 3
  and 5 (unscrambled, so the same on every machine and numpy) is a target (protrusion rank, x, z),
  the rank the grain's protrusion above the mean surface among the candidates (so the order is the
  same whatever datum a case uses, and options are compared on the same grains), x and z its position
  in the periodic box; the nearest candidate not yet picked is the k-th.
- **the fixed neighbours** (:func:`prepare`): every grain with a clump member within ``reach`` D50 of
  the test grain's centre, whole (all its members, so that passing it means passing all of it), and
  the floor spheres in reach, unwrapped around the test grain (:func:`.stats.neighbourhood`): a bed of
  fixed spheres of one radius each, each sphere's owner grain named (not periodic).
- **the test grain**: its own size and shape, mass and inertia (the engine gives the spheroid's), in
  its deposited pose. Its clump: the bed's own members (``members: bed``, the default) or the engine's
  ``n_spheres`` (``members: engine``). Why the bed's by default: they are the spheres the grain was
  deposited with and the pocket was measured with (:mod:`.stats` reads the pivot from their contacts),
  so the grain sits exactly in its deposited pose with no overlap; the engine's finer clump has a fuller
  envelope (the bed's few members leave up to 4-6 % of b inside the spheroid), overlaps its neighbours
  where the sparse one touched them, and must be lifted clear and settle, into a pose near but not at
  the deposited one. Either way the grain is lifted by its deepest overlap (the bed was deposited at a
  tenth of the engine's stiffness, so even the bed's members overlap by ~a/1e3: only the overlaps whose normal
  is within 60 deg of the vertical set the lift, see :data:`LIFT_CLEARANCE_MAX`) and settles under gravity
  at the engine's own stiffness (the case's settling); the record says by how much it was lifted and how
  far it moved while it settled.
- **the scale**: the engine's grain has the major semi-axis ``dem.a``; the bed is scaled by dem.a / a_i
  around the test grain (results are scale-free; Re* and tau* are ratios).
- **the datum** (``datum``): the zero plane of the velocity profile, one of the bed's levels of
  :mod:`.stats` (``mean`` surface elevation, ``crest``: the mean top of the surface grains,
  ``displacement``: Jackson's zero-plane displacement). The scene's y is shifted so that this level is
  the profile's virtual level (:func:`analytic.velocity.delta_star`: R - 2 xi R above y = 0): the
  profile of :mod:`analytic.flow` starts there as it starts at the row's virtual level.
- **the roughness** (``ks_basis``, ``ks_factor``): the equivalent sand roughness ks = factor x D84 (or x
  the bed's surface roughness, the standard deviation of its top surface), and the roughness length
  y0 = ks / 29.0 that the continuous profile ties to ks (:func:`analytic.profile.equivalent_sand_roughness_plus`).
- **sheltering** (``shelter: exposed``): the drag and lift act on the exposed part of the grain's
  projected outline only (:class:`analytic.flow.GrainFlow` ``shelter_level``). The shelter level is the
  fixed height below which the outline has, at the deposited pose, exactly the share the statistics
  measured as hidden (``exposed_fraction_<datum>`` of :mod:`.stats`: the part above the datum that no
  grain within ``shelter_length`` upstream hides); it stays where it is while the grain moves, so a grain
  that rises out of its pocket is more exposed. ``none``: the whole outline sees the flow, its part
  below the profile's start at zero velocity.
- **the drag of a partly exposed outline** (``exposed_average``): the velocity over the exposed part (the
  whole outline with ``shelter: none``) is the root of the mean of u^2 (``square``, the default) or the
  mean of u (``area``, the paper's Eq. 14, squared), :class:`analytic.flow.GrainFlow` ``exposed_average``.

Physical defaults, and why (docs/natural.md has the references):

- ``datum: displacement``: the level at which the mean drag on the bed acts is the origin of the log law
  over a rough bed (Jackson 1981, doi:10.1017/S0022112081002279); the profile has one datum for every
  Re*, as the row's virtual level is;
- ``ks_factor: 2`` (x D84): Kamphuis (1974, J. Hydraul. Res. 12, 193-203) measured ks = 2 D90 on fixed
  beds of well-sorted grains, and on these beds (sigma_g = 1.25) D90 is within 7 % of D84; Hey (1979,
  J. Hydraul. Div. ASCE 105, 365-379) gives 3.5 D84 for poorly sorted gravel;
- ``shelter: exposed``: the part of a grain hidden behind its upstream neighbours lies in their wake
  (Kirchner et al. 1990, doi:10.1111/j.1365-3091.1990.tb00624.x; Yager et al. 2018,
  doi:10.1029/2018JF004817, take the force on the exposed area);
- ``exposed_average: square``: the drag of Wiberg & Smith (1987, doi:10.1029/WR023i008p01471),
  1/2 rho C_D A <u^2> over the exposed area, each strip of the outline at its own dynamic pressure, as the
  pivot-angle models this study is checked against compute it (Kirchner et al. 1990). The paper's mean of u,
  squared, is within a few per cent of it on a grain wholly in the log layer, but a grain of a deposited
  bed reaches down to where the profile is zero: there the slow part lowers the mean, which is then squared,
  so the force fell with the square of the moving share of the outline, and with ``shelter: none`` the
  whole-outline grain was *more* stable than the sheltered one (at Re* = 1000 on a sphere bed, several times
  the exposed model's threshold). With ``square`` the part at rest adds nothing and the rest its
  own u^2, so ``none`` is never more stable than ``exposed``; ``area`` is kept for comparison with the row;
- ``members: bed``: see above;
- ``reach: 3`` (D50): the grain must be able to roll over its downstream neighbour (about one D50) and
  find the grains beyond it; 3 D50 keeps every grain it can touch on the way.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
from dataclasses import dataclass

import numpy as np

from analytic.validation import check_fields, from_mapping, option

__all__ = ["NaturalOptions", "NaturalError", "InPlaceSpec", "InPlaceScene", "natural_spec", "pick_order",
           "prepare", "load_bed_data", "INPLACE_VERSION", "LIFT_CLEARANCE_MAX", "DATUM_CHOICES", "SHELTERS", "MEMBERS", "KS_BASES", "AVERAGES", "PICK_LIMIT"]

#: The version of the in-place scene and its statuses, in the key of every natural case (scripts/plan/natural.py):
#: raised by hand when a change is meant to change their results, so no case of the old scene is reused.
#: 2: the lift from the overlaps whose normal is within 60 deg of the vertical (LIFT_CLEARANCE_MAX), and the
#: status no-flow for a grain the flow exerts no force on.
INPLACE_VERSION = 2

DATUM_CHOICES = ("displacement", "mean", "crest")
SHELTERS = ("exposed", "none")
MEMBERS = ("bed", "engine")
KS_BASES = ("d84", "roughness")
AVERAGES = ("square", "area")
SUBLAYERS = ("none", "linear")
#: Options added after the first study, with the behaviour every case had before them (not in case keys there).
LATER_DEFAULTS = {"sublayer": "none"}
#: The interfacial sublayer's trough: the mean surface elevation less this many surface roughnesses (standard
#: deviations of the top surface): for a Gaussian surface, the level 2.3 % of the bed's plan lies below.
TROUGH_SIGMAS = 2.0
#: The largest pick index a case may ask for (a bed of 400 x 400 D50 has fewer surface grains).
PICK_LIMIT = 1_000_000


class NaturalError(ValueError):
    """A natural test-grain field outside its range, or a bed that cannot be used (the message names it)."""


@dataclass(frozen=True)
class NaturalOptions:
    """How a surface grain is tested in place (the physics options of the ``natural:`` case field)."""

    datum: str = option("displacement", kind="choice", choices=DATUM_CHOICES,
                        doc="the velocity profile's zero plane: the bed's displacement height (Jackson 1981), "
                            "its mean surface elevation, or its crest (mean top of the surface grains)")
    ks_basis: str = option("d84", kind="choice", choices=KS_BASES,
                           doc="what the roughness ks is a multiple of: the bed's D84, or its surface roughness "
                               "(standard deviation of the top surface)")
    ks_factor: float = option(2.0, low=0.0, high=100.0, low_open=True, unit="-",
                              doc="ks = ks_factor x (D84 or the surface roughness); y0 = ks / 29.0 (the continuous "
                                  "profile's own tie); 2 D84 after Kamphuis 1974 (2 D90 on well-sorted fixed beds)")
    shelter: str = option("exposed", kind="choice", choices=SHELTERS,
                          doc="exposed: drag and lift on the part of the projected outline above the shelter level "
                              "(the exposed fraction the bed's statistics measured); none: on the whole outline")
    exposed_average: str = option("square", kind="choice", choices=AVERAGES,
                                  doc="the velocity over the exposed outline: square, the root of the mean of u^2 "
                                      "(the drag of Wiberg & Smith 1987: a slow, buried part adds nothing and is "
                                      "not squared twice); area, the mean of u (the paper's Eq. 14), squared")
    members: str = option("bed", kind="choice", choices=MEMBERS,
                          doc="the test grain's clump: the bed's own members (its deposited pocket exactly), or the "
                              "engine's n_spheres (lifted clear of its neighbours, then settled)")
    reach: float = option(3.0, low=2.0, high=10.0, unit="D50",
                          doc="the bed grains within this distance of the test grain's centre are kept, fixed")
    sublayer: str = option("none", kind="choice", choices=SUBLAYERS,
                           doc="none: the profile down to where it starts (the log law's zero, y0 above the datum); "
                               "linear: below the bed's crest the interfacial sublayer of Nikora et al. (2001), the "
                               "velocity linear from the profile's value at the crest to zero at the trough (the mean "
                               "surface less TROUGH_SIGMAS surface roughnesses), zero below it")

    def __post_init__(self):
        check_fields(self, NaturalError)

    def key_dict(self) -> dict:
        """The fields that name a case: :meth:`as_dict` without an option added later at the value every earlier
        case had (``LATER_DEFAULTS``), so adding one renames no case."""
        return {k: v for k, v in self.as_dict().items() if not (k in LATER_DEFAULTS and v == LATER_DEFAULTS[k])}

    @classmethod
    def from_mapping(cls, mapping) -> "NaturalOptions":
        return from_mapping(cls, mapping, "natural option", NaturalError, coerce=("number",))

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class InPlaceSpec:
    """The ``natural`` field of a case: the bed file, which surface grain, and the options."""

    bed: str
    bed_hash: str | None
    grain: int | None
    pick: int | None
    options: NaturalOptions

    def as_dict(self) -> dict:
        return {"bed": self.bed, "bed_hash": self.bed_hash, "grain": self.grain, "pick": self.pick,
                **self.options.as_dict()}


def natural_spec(mapping) -> InPlaceSpec:
    """Check a case's ``natural`` mapping (errors name the key): ``bed`` (a bed.npz path), ``bed_hash``
    (optional: the first hex digits of the bed's input hash, at least 8), exactly one of ``grain`` (a grain
    index) or ``pick`` (the k-th grain of :func:`pick_order`), and any :class:`NaturalOptions` field."""
    if not isinstance(mapping, dict):
        raise NaturalError(f"natural must be a mapping (bed, pick or grain, options), got {type(mapping).__name__}")
    m = dict(mapping)
    bed = m.pop("bed", None)
    if not isinstance(bed, str) or not bed:
        raise NaturalError(f"natural.bed = {bed!r} must be the path of a bed file (bed.npz)")
    bed_hash = m.pop("bed_hash", None)
    if bed_hash is not None and not (isinstance(bed_hash, str) and len(bed_hash) >= 8
                                     and all(c in "0123456789abcdef" for c in bed_hash)):
        raise NaturalError(f"natural.bed_hash = {bed_hash!r} must be at least 8 hex digits of the bed's input hash")
    grain, pick = m.pop("grain", None), m.pop("pick", None)
    if (grain is None) == (pick is None):
        raise NaturalError("natural needs exactly one of 'grain' (a grain index of the bed) or 'pick' (the k-th "
                           f"grain of the bed's pick order), got grain = {grain!r}, pick = {pick!r}")
    for name, v in (("grain", grain), ("pick", pick)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= PICK_LIMIT):
            raise NaturalError(f"natural.{name} = {v!r} must be an integer in [0, {PICK_LIMIT}]")
    try:
        options = NaturalOptions.from_mapping(m)
    except NaturalError as exc:
        raise NaturalError(f"natural: {exc}") from None
    return InPlaceSpec(bed, bed_hash, grain, pick, options)


# --------------------------------------------------------------------------------------------- the pick
def _radical_inverse(k, base):
    """The van der Corput radical inverse of k in ``base`` (exact, pure Python)."""
    out, f = 0.0, 1.0 / base
    while k > 0:
        k, d = divmod(k, base)
        out += d * f
        f /= base
    return out


def pick_order(rows, cell):
    """The order in which a bed's surface grains are tested (see the module): a list of grain indices.

    ``rows``: the surface grains (dicts with ``grain``, ``x``, ``z``, ``protrusion_mean_over_d``);
    ``cell``: the periodic box (Lx, Lz) [m].

    >>> rows = [{"grain": g, "x": x, "z": z, "protrusion_mean_over_d": p}
    ...         for g, x, z, p in ((7, 0.1, 0.1, 0.5), (3, 0.9, 0.2, 0.1), (5, 0.4, 0.8, 0.3), (1, 0.6, 0.5, 0.7))]
    >>> pick_order(rows, (1.0, 1.0))
    [7, 3, 5, 1]
    """
    n = len(rows)
    if n == 0:
        return []
    lx, lz = cell
    prot = np.array([float(r["protrusion_mean_over_d"]) for r in rows])
    order = np.argsort(prot, kind="stable")
    rank = np.empty(n)
    rank[order] = (np.arange(n) + 0.5) / n
    pts = np.column_stack((rank, np.array([float(r["x"]) for r in rows]) / lx % 1.0,
                           np.array([float(r["z"]) for r in rows]) / lz % 1.0))
    free = np.ones(n, bool)
    out = []
    for k in range(1, n + 1):
        target = np.array([_radical_inverse(k, 2), _radical_inverse(k, 3), _radical_inverse(k, 5)])
        d = np.abs(pts - target)
        d[:, 1:] = np.minimum(d[:, 1:], 1.0 - d[:, 1:])  # periodic in x and z
        dist = np.where(free, np.sqrt((d * d).sum(axis=1)), np.inf)
        j = int(np.argmin(dist))
        free[j] = False
        out.append(int(rows[j]["grain"]))
    return out


# --------------------------------------------------------------------------------------------- the bed
_CACHE: dict = {}


def load_bed_data(path):
    """The bed (:class:`.store.Bed`), its statistics (stats.json) and its surface grains (surface_grains.csv,
    rows as dicts of numbers and lists) from ``path`` and its folder, checked against each other; cached by
    path and modification times (a batch tests many grains of one bed)."""
    from .store import BedFileError, load_bed

    folder = os.path.dirname(os.path.abspath(path))
    stats_path, rows_path = os.path.join(folder, "stats.json"), os.path.join(folder, "surface_grains.csv")
    try:
        key = (os.path.abspath(path), os.path.getmtime(path), os.path.getmtime(stats_path),
               os.path.getmtime(rows_path))
    except OSError:
        for p, what in ((path, "the bed file"), (stats_path, "stats.json"), (rows_path, "surface_grains.csv")):
            if not os.path.exists(p):
                raise NaturalError(f"natural.bed = {path!r}: {what} is missing ({p}; the statistics are made by "
                                   "python -m yade_scripts.natural.stats)") from None
        raise
    hit = _CACHE.get(key[0])
    if hit is not None and hit[0] == key:
        return hit[1]
    try:
        bed = load_bed(path)
    except BedFileError as exc:
        raise NaturalError(f"natural.bed: {exc}") from None
    with open(stats_path, encoding="utf-8") as fh:
        stats = json.load(fh)
    if stats.get("bed_input_hash") != bed.meta["input_hash"]:
        raise NaturalError(f"natural.bed = {path!r}: stats.json was made from another bed (its bed_input_hash "
                           f"{str(stats.get('bed_input_hash'))[:12]} is not the bed's {bed.meta['input_hash'][:12]}); "
                           "make the statistics again")
    rows = []
    with open(rows_path, encoding="utf-8", newline="") as fh:
        for r in csv.DictReader(fh):
            row = {}
            for k, v in r.items():
                if k in ("grain", "n_contacts"):
                    row[k] = int(v)
                elif k in ("support",):
                    row[k] = v
                elif k in ("neighbours", "pivot_pair"):
                    row[k] = [int(x) for x in v.split(";") if x != ""]
                elif k == "pivot_points":
                    row[k] = [float(x) for x in v.split(";") if x != ""]
                else:
                    row[k] = float(v) if v not in ("", "nan") else float("nan")
            rows.append(row)
    data = {"bed": bed, "stats": stats, "rows": rows, "by_grain": {r["grain"]: r for r in rows},
            "order": pick_order(rows, tuple(bed.cell))}
    _CACHE[key[0]] = (key, data)
    return data


@dataclass
class InPlaceScene:
    """The pieces of a test grain's scene (engine units: the test grain's major semi-axis is ``dem.a``)."""

    grain: int
    pick: int | None
    f: float
    d_over_d50: float  # the test grain's d_eq over the bed's D50 (by mass)
    scale: float  # engine length per bed length
    datum: str
    datum_y: float  # the datum's height in the scene: the profile's virtual level [m]
    datum_over_d50: float  # the datum above the floor's top [D50]
    ks: float  # [m], scene
    y0_over_2r: float
    centres: np.ndarray  # (n, 3) the fixed spheres [m]
    radii: np.ndarray
    owners: np.ndarray  # the bed grain of each sphere (-1 - k: floor sphere k)
    member_s: np.ndarray  # the test grain's members along its axis [m]
    member_r: np.ndarray
    centre: tuple  # the test grain's start (deposited centre, lifted) [m]
    quaternion: tuple  # (x, y, z, w), body x the major axis
    axis: tuple
    lift: float  # [m]
    deposited_centre: tuple  # [m]
    shelter_level: float | None  # [m] (None: no shelter)
    exposed_average: str  # the velocity over the exposed outline (NaturalOptions.exposed_average)
    sublayer: tuple | None  # (trough, crest) heights in the scene [m] of the interfacial sublayer (None: none)
    exposed_fraction: float  # the statistics' exposed fraction above the datum [-]
    half_extent: float  # the scene's box: |x|, |z| below this [m]
    pivot_points: list  # the statistics' pivot contact points, in the scene [m]
    row: dict  # the grain's row of surface_grains.csv
    bed_meta: dict  # input hash, seed, spec's shape and f

    def flow_kwargs(self) -> dict:
        """The shelter of :class:`analytic.flow.GrainFlow` for this grain: its shelter level (-inf with ``shelter:
        none``: the exposed-part path with nothing hidden, so the part below the profile's start is at zero
        velocity in the same mean) and the mean over the exposed outline."""
        return {"shelter_level": -math.inf if self.shelter_level is None else self.shelter_level,
                "exposed_average": self.exposed_average, "sublayer": self.sublayer}

    def record(self) -> dict:
        """What the case record says of the grain in place (lengths over the engine's a or D50)."""
        r = self.row
        return {"grain": self.grain, "pick": self.pick, "f": self.f, "d_over_d50": self.d_over_d50,
                "datum": self.datum, "datum_over_d50": self.datum_over_d50, "ks_over_d50": self.ks / (self.scale * self.bed_meta["d50"]),
                "y0_over_2r": self.y0_over_2r, "n_bed_spheres": int(len(self.radii)),
                "n_bed_grains": int(len(set(self.owners.tolist()))), "n_members": int(len(self.member_r)),
                "lift_over_a": self.lift / self.bed_meta["a_engine"],
                "shelter_level_over_a": None if self.shelter_level is None else
                (self.shelter_level - self.datum_y) / self.bed_meta["a_engine"],
                "sublayer_over_a": None if self.sublayer is None else
                [(y - self.datum_y) / self.bed_meta["a_engine"] for y in self.sublayer],
                "stats": {k: r.get(k) for k in ("pivot_angle_deg", "pivot_angle_x_deg", "support", "n_contacts",
                                                "visible_fraction", f"protrusion_{self.datum}_over_d",
                                                f"exposed_fraction_{self.datum}", f"above_fraction_{self.datum}",
                                                "protrusion_mean_over_d", "inclination_deg", "yaw_deg")},
                "bed_input_hash": self.bed_meta["input_hash"], "bed_seed": self.bed_meta["seed"]}


def _grain_of(spec: InPlaceSpec, data):
    order, rows = data["order"], data["by_grain"]
    if spec.pick is not None:
        if spec.pick >= len(order):
            raise NaturalError(f"natural.pick = {spec.pick}: the bed has only {len(order)} surface grains "
                               f"(picks 0 to {len(order) - 1})")
        return order[spec.pick]
    if spec.grain not in rows:
        raise NaturalError(f"natural.grain = {spec.grain} is not a surface grain of the bed (surface_grains.csv "
                           f"lists {len(rows)}; the surface rule is that of yade_scripts.natural.stats)")
    return spec.grain


def bed_shape(data):
    """(shape, f, f_sd) of the bed's spec."""
    s = data["bed"].meta["spec"]
    return s["shape"], float(s["f"]), float(s["f_sd"])


#: A pair of overlapping spheres sets the test grain's lift only if lifting clears it within this many times its
#: overlap along the normal (a normal within acos(1/2) = 60 deg of the vertical): see :func:`prepare`.
LIFT_CLEARANCE_MAX = 2.0


def prepare(spec: InPlaceSpec, a_engine, n_spheres, r_bed, xi, kappa=0.41) -> InPlaceScene:
    """The scene pieces of the test grain of ``spec`` (see the module): ``a_engine`` the engine's major
    semi-axis [m], ``n_spheres`` its clump members (``members: engine``), ``r_bed`` and ``xi`` the profile's
    R [m] and xi (its virtual level at R - 2 xi R), ``kappa`` its von Karman constant."""
    from analytic.flow import ellipse_level_of_fraction
    from analytic.geometry import vertical_extent_ey
    from analytic.profile import equivalent_sand_roughness_plus
    from yade_scripts.engine.grains import clump_members

    from .geometry import quat_axis
    from .stats import neighbourhood

    data = load_bed_data(spec.bed)
    bed, stats = data["bed"], data["stats"]
    if spec.bed_hash is not None and not bed.meta["input_hash"].startswith(spec.bed_hash):
        raise NaturalError(f"natural.bed_hash = {spec.bed_hash}: the bed {spec.bed} has input hash "
                           f"{bed.meta['input_hash'][:16]} (made from other inputs)")
    shape, f_bed, f_sd = bed_shape(data)
    if f_sd > 0.0:
        raise NaturalError(f"natural.bed = {spec.bed!r} has a shape distribution (f_sd = {f_sd:g}): a grain tested "
                           "in place needs a bed of one shape (f_sd = 0)")
    o = spec.options
    i = _grain_of(spec, data)
    row = data["by_grain"][i]
    d50_nominal = bed.d50
    d50 = float(stats["d50_measured_over_d50"]) * d50_nominal  # the bed's own D50 by mass
    a_i, f = float(bed.a[i]), float(bed.f[i])
    s = float(a_engine) / a_i
    reach = o.reach * d50
    nb = neighbourhood(bed, i, reach + a_i)
    c_i = np.asarray(bed.pos[i], float)
    datum_abs = float(stats["datums_m"][o.datum])
    y_virtual = r_bed - 2.0 * xi * r_bed

    def to_scene(p):
        p = np.atleast_2d(np.asarray(p, float))
        return np.column_stack((s * (p[:, 0] - c_i[0]), s * (p[:, 1] - datum_abs) + y_virtual, s * (p[:, 2] - c_i[2])))

    centres, radii, owners = [], [], []
    axes = quat_axis(np.asarray(nb["quat"], float).reshape(-1, 4))  # every neighbour's major axis at once
    for g, pos, e, (ms, mr) in zip(nb["grains"], nb["pos"], axes, nb["members"]):
        if g == i:
            continue
        mc = np.asarray(pos)[None, :] + np.asarray(ms)[:, None] * e[None, :]
        mr = np.asarray(mr, float)
        if not np.any(np.linalg.norm(mc - c_i, axis=1) - mr < reach):
            continue  # no member of it within reach
        centres.append(mc)
        radii.append(mr)
        owners.append(np.full(len(mr), g, dtype=np.int64))
    fl = np.asarray(nb["floor_pos"], float).reshape(-1, 3)
    if len(fl):
        keep = np.linalg.norm(fl - c_i, axis=1) - nb["floor_r"] < reach
        floor_idx = np.flatnonzero(keep)
        centres.append(fl[keep])
        radii.append(np.full(int(keep.sum()), nb["floor_r"]))
        owners.append(-1 - floor_idx.astype(np.int64))
    if not centres:
        raise NaturalError(f"natural: grain {i} has no neighbour within reach = {o.reach:g} D50")
    centres = to_scene(np.vstack(centres))
    radii = s * np.concatenate(radii)
    owners = np.concatenate(owners)
    e = quat_axis(np.array([bed.quat[i]]))[0]
    w, x, y, z = (float(v) for v in bed.quat[i] / np.linalg.norm(bed.quat[i]))
    if o.members == "bed" or f == 1.0:
        j0, j1 = bed.member_start[i], bed.member_start[i + 1]
        ms, mr = s * np.asarray(bed.member_s[j0:j1], float), s * np.asarray(bed.member_r[j0:j1], float)
    else:
        ms, mr = (np.asarray(v, float) for v in clump_members(float(a_engine), f, int(n_spheres)))
    c0 = to_scene(c_i)[0]
    # the lift that clears the overlaps: member P (radius r) and bed sphere O (radius R) at horizontal distance
    # h need a height difference of at least sqrt((r + R)^2 - h^2) where h < r + R. A pair whose contact normal
    # is far from the vertical is not cleared by lifting: its vertical clearance is many times its overlap (a
    # member of a clump nested in the waist between two members of its neighbour needed lifts of up to 0.95 a,
    # which threw the grain out of its pocket: it resettled elsewhere, or into an overhanging neighbour). So
    # only the pairs whose clearance is at most LIFT_CLEARANCE_MAX times their overlap along the normal (the
    # normal within 60 degrees of the vertical) set the lift; the others keep their overlap, a contact
    # deflection of the deposit (about a over its kn_factor), which the engine's contact pushes apart. With
    # members: engine the fuller clump overlaps by up to a few per cent of b: every overlapping pair is cleared.
    pm = c0[None, :] + ms[:, None] * e[None, :]
    dh2 = (pm[:, None, 0] - centres[None, :, 0]) ** 2 + (pm[:, None, 2] - centres[None, :, 2]) ** 2
    reach2 = (mr[:, None] + radii[None, :]) ** 2
    dy = pm[:, None, 1] - centres[None, :, 1]
    need = np.where(dh2 < reach2, np.sqrt(np.clip(reach2 - dh2, 0.0, None)) - dy, -np.inf)
    dist = np.sqrt(dh2 + dy * dy)
    depth = np.sqrt(reach2) - dist  # the overlap along the normal
    clearable = depth > 0.0
    if o.members == "bed" or f == 1.0:  # the engine's fuller clump overlaps by more: every pair is cleared
        clearable &= need <= LIFT_CLEARANCE_MAX * depth
    lift = max(0.0, float(need[clearable].max())) if np.any(clearable) else 0.0
    centre = (float(c0[0]), float(c0[1] + lift), float(c0[2]))
    # the roughness and the datum
    base = {"d84": float(stats["d84_over_d50"]) * d50_nominal,
            "roughness": float(stats["roughness_over_d50"]) * d50_nominal}[o.ks_basis]
    ks = s * o.ks_factor * base
    y0 = ks / equivalent_sand_roughness_plus(1.0, kappa)
    y0_over_2r = y0 / (2.0 * r_bed)
    if not 0.0 < y0_over_2r <= 1.0:
        raise NaturalError(f"natural.ks_factor = {o.ks_factor:g} gives y0 / 2R = {y0_over_2r:.3g} for this bed "
                           f"(ks = {o.ks_factor:g} x {o.ks_basis}), outside the profile's range (0, 1]")
    phi = float(row[f"exposed_fraction_{o.datum}"])
    shelter_level = None
    if o.shelter == "exposed":
        if not math.isfinite(phi):
            raise NaturalError(f"natural: grain {i} has no exposed fraction above the {o.datum} datum in "
                               "surface_grains.csv")
        p_y = float(vertical_extent_ey(float(a_engine), f, float(e[1])))
        shelter_level = float(c0[1] + ellipse_level_of_fraction(phi) * 0.5 * p_y)
    sublayer = None
    if o.sublayer == "linear":  # the interfacial sublayer between the bed's trough and its crest (above the datum)
        trough = float(stats["mean_surface_over_d50"]) - TROUGH_SIGMAS * float(stats["roughness_over_d50"])
        trough_abs = float(stats["y_floor_top_m"]) + trough * d50_nominal
        crest_abs = float(stats["datums_m"]["crest"])
        sublayer = tuple(float(v) for v in to_scene(np.array([[c_i[0], y, c_i[2]] for y in (trough_abs, crest_abs)]))[:, 1])
    pts = row.get("pivot_points") or []
    pivot = [tuple(float(v) for v in p) for p in to_scene(np.reshape(pts, (-1, 3)))] if len(pts) >= 3 else []
    meta = {"input_hash": bed.meta["input_hash"], "seed": bed.meta.get("seed"), "shape": shape, "f": f_bed,
            "d50": d50, "a_engine": float(a_engine)}
    return InPlaceScene(
        grain=int(i), pick=spec.pick, f=f, d_over_d50=float(bed.d_eq[i]) / d50, scale=s, datum=o.datum,
        datum_y=y_virtual, datum_over_d50=(datum_abs - float(bed.meta["y_floor_top"])) / d50, ks=ks,
        y0_over_2r=y0_over_2r, centres=centres, radii=radii, owners=owners, member_s=ms, member_r=mr, centre=centre,
        quaternion=(x, y, z, w), axis=tuple(float(v) for v in e), lift=lift,
        deposited_centre=tuple(float(v) for v in c0), shelter_level=shelter_level, sublayer=sublayer,
        exposed_average=o.exposed_average, exposed_fraction=phi,
        half_extent=s * reach, pivot_points=pivot, row=row, bed_meta=meta)
