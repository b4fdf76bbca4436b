"""Numerical settings of the DEM threshold model, validated before any scene is built.

A case config is YAML with two sections::

    model:   # analytic.options.ModelOptions fields (physics shared with the analytic model)
      psi_deg: 15
    dem:     # DemSettings fields below (numerics of the discrete model only)
      n_spheres: 41

This module imports neither yade nor anything outside Debian's python3 with
numpy/scipy/pyyaml, so the Snakemake pipeline (a pip venv) validates configs
with it. Every field is scale-free where it can be: stiffness and times are
given relative to the grain (``kn_factor`` = k_n a / W, times in units of
sqrt(a/g)), so the threshold does not depend on the grain size a. Each field
is declared once with its range and unit (:func:`analytic.validation.option`);
``config/schema.yaml`` repeats the ranges and a test keeps the two equal.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from analytic.validation import check_fields, from_mapping, option

__all__ = ["DemSettings", "SettingsError", "load_config", "load_configs", "deep_update", "PROTOCOLS", "BEDS",
           "BODIES", "MOTIONS", "ENGINES", "NUMERICS_VERSION"]

#: The version of the DEM's numerics: an integer raised by hand when a change to the engine (or to the
#: analytic physics it calls) is *meant* to change results, and only then. A case's name is made from
#: its physical and numerical inputs (the model and DEM settings, the grain, the flow, the replica or
#: realisation) and this number, never from the code: a refactor that changes no result renames no
#: case, so finished cases in a case store stay valid; a change that does change results raises this
#: number, which renames every case, so no finished case of the old numerics is reused or overwritten.
#: What guards against a change that moves numbers without raising it is the regression test that
#: reruns a sample of committed cases against their records.
NUMERICS_VERSION = 2

#: Loading protocols: the fast default and the paper's staircase (Section 4).
PROTOCOLS = ("bisection", "staircase")
#: Bed representations: fixed spheres on the cylinder axes in the flow plane, or real cylinders.
BEDS = ("spheres", "cylinders")
#: How the grain may move: auto (planar for the paper's in-plane case), planar, or 3d.
MOTIONS = ("auto", "planar", "3d")
#: Grain bodies: a clump of spheres (the production model), or a level-set body (a cross-check).
BODIES = ("clump", "levelset")
#: DEM codes behind the engine interface (yade_scripts/engine/interface.py).
ENGINES = ("yade", "liggghts")


class SettingsError(ValueError):
    """A DEM setting outside its allowed range, or an unknown key (the message names it)."""


@dataclass(frozen=True)
class DemSettings:
    """Numerics of one DEM threshold case. Defaults are the chosen production values.

    Time-like settings are in units of the grain's free-fall time sqrt(a/g)
    (``t_g`` below), so they mean the same thing for every grain size.
    """

    # --- engine --------------------------------------------------------------------------
    engine: str = option("yade", kind="choice", choices=ENGINES,
                         doc="the DEM code: YADE (the production engine) or LIGGGHTS (a cross-check of the same "
                             "scene, contact law and protocol)")
    # --- scene ---------------------------------------------------------------------------
    a: float = option(1e-3, low=5e-4, high=1.0, unit="m",
                      doc="major semi-axis (the paper needs a >= 5e-4 m); results are scale-free")
    n_spheres: int = option(81, kind="integer", low=3, high=401, odd=True, unit="-",
                            doc="clump members for f < 1 (odd: one at the centre); results/convergence: the flat "
                                "grains are within 0.7 % of the finest clumps at 81, up to 1 % off at 41")
    bed: str = option("spheres", kind="choice", choices=BEDS,
                      doc="bed bodies: fixed spheres on the cylinder axes (the same planar contact), or "
                          "yade.gridpfacet cylinders (slower, same result; tested); a grain that moves out of "
                          "the flow plane always gets the cylinders")
    body: str = option("clump", kind="choice", choices=BODIES,
                       doc="grain body: a clump of spheres, or a twoD level-set ellipse on level-set disks "
                           "(a cross-check of the clump; see yade_scripts/studies/lsdem_reference.py)")
    motion: str = option("auto", kind="choice", choices=MOTIONS,
                         doc="planar: the grain moves in the flow plane (x, y, rotation about z; the paper's "
                             "case); 3d: free in all six degrees of freedom, on real cylinders; auto: planar "
                             "unless the case has a yaw or a random bed")
    ls_nodes: int = option(400, kind="integer", low=16, high=20000, unit="-",
                           doc="surface nodes of the level-set grain (body = levelset only)")
    ls_grain_cells: int = option(100, kind="integer", low=10, high=2000, unit="-",
                                 doc="grid cells per a of the level-set grain (body = levelset only)")
    ls_bed_cells: int = option(50, kind="integer", low=5, high=2000, unit="-",
                               doc="grid cells per R of the level-set bed disks (body = levelset only)")
    # --- contacts ----------------------------------------------------------------------------
    kn_factor: float = option(1e4, low=1e2, high=1e8, unit="-",
                              doc="normal stiffness k_n a / W: the static overlap is ~ a / kn_factor, so 1e4 "
                                  "changes the rest geometry by ~1e-4 a at a moderate time step")
    ks_over_kn: float = option(1.0, low=0.0, high=10.0, low_open=True, unit="-",
                               doc="tangential / normal stiffness (the paper uses K_N = K_T)")
    friction_deg: float | None = option(None, low=0.0, high=89.0, nullable=True, unit="deg",
                                        doc="grain-bed friction angle; null: model.psi_deg (15 deg by default)")
    # --- time step ------------------------------------------------------------------------
    dt_safety: float = option(0.5, low=0.0, high=1.0, low_open=True, unit="-",
                              doc="dt = dt_safety * dt_crit, dt_crit = sqrt(min(m, I_z / a^2) / k_n) (one contact): "
                                  "the thresholds are the same from 0.05 to 1 (results/convergence), but a grain on "
                                  "two contacts (normal and tangential springs) can keep vibrating at rest above 0.5: "
                                  "f = 0.9 at 15 deg did at 1 (kn_factor 1e4) and at 0.7 (kn_factor 1e3), not at 0.5; "
                                  "the settling test catches it (status unstable), and the worker's retry halves it")
    dt: float | None = option(None, low=0.0, low_open=True, nullable=True, unit="s",
                              doc="explicit time step; refused if above dt_crit; null: dt_safety * dt_crit")
    damping: float = option(0.2, low=0.0, high=1.0, high_open=True, unit="-",
                            doc="YADE non-viscous (local) damping of the grain, a numerical device that lets a "
                                "trapped grain come to rest; does not move a static equilibrium. 0.2 in air, where "
                                "nothing else dissipates (the linear contact is elastic): undamped, 6 of 7 grains "
                                "never rest at Re* = 1000. config/water.yaml sets 0: the fluid damps the grain "
                                "itself, 0 and 0.2 agree within 0.6 % (results/fluids/summary.md)")
    # --- settling --------------------------------------------------------------------------
    settle_time: float = option(1.0, low=0.0, high=1e4, low_open=True, unit="sqrt(a/g)",
                                doc="gravity-only settling per cycle (the grain sinks by its static overlap in "
                                    "0.06 sqrt(a/g)); after the cycles it is held until at rest")
    settle_cycles: int = option(2, kind="integer", low=1, high=20, unit="-",
                                doc="cycles of (settle, zero the shear forces): removes locked-in shear")
    # --- loading protocol --------------------------------------------------------------------
    protocol: str = option("bisection", kind="choice", choices=PROTOCOLS,
                           doc="bisection: every trial load ramped from the same settled rest state, the "
                               "threshold the smallest load that moves the grain on (path-independent); "
                               "staircase: the paper's steps of load, each held for a fixed time from where the "
                               "last left the grain (path-dependent)")
    ramp_time: float = option(5.0, low=0.0, high=1000.0, unit="sqrt(a/g)",
                              doc="every trial's load rises at one rate, the analytic minimum per ramp_time, while "
                                  "the grain is still, and stays while it moves, then is held: every trial shares "
                                  "one quasi-static history up to its load, so the outcome is monotone in the load "
                                  "(tested: brackets 25 times apart agree within 2 rel_tol; a ramp of 1 does not); "
                                  "0: at once")
    ramp_shape: str = option("linear", kind="choice", choices=("linear", "geometric"),
                             doc="linear: the load rises by the analytic minimum per ramp_time all the way; "
                                 "geometric: the same rate up to the analytic minimum, then the same relative rate "
                                 "(the load grows by itself per ramp_time), so a grain far above its first guess "
                                 "(a sheltered grain of a natural bed, up to the cap of tau_cap_factor minima) is "
                                 "reached in ramp_time (1 + ln(tau / minimum)) instead of ramp_time tau / minimum; "
                                 "quasi-static all the way, since the load changes by the same fraction per "
                                 "response time sqrt(a/g) as at the minimum; every trial still shares one history")
    rel_tol: float = option(1e-3, low=1e-5, high=0.1, unit="-",
                            doc="converged when tau_hi / tau_lo - 1 <= rel_tol")
    tau_start_factor: float = option(0.5, low=0.0, high=1.0, low_open=True, high_open=True, unit="-",
                                     doc="first load / analytic minimum threshold (well below it)")
    tau_cap_factor: float = option(3.0, low=1.0, high=100.0, low_open=True, unit="-",
                                   doc="give up (status none) above this many analytic minima")
    bracket_rel: float = option(0.0005, low=1e-4, high=0.5, unit="-",
                                doc="first trials at the analytic minimum times (1 -/+ bracket_rel): a rolling grain "
                                    "passes within 0.05 % of it, so one bracket of rel_tol ends the search")
    bracket_growth: float = option(0.005, low=1e-3, high=1.0, unit="-",
                                   doc="a grain that rests in its own pocket until it passes: steps of tau* up from the "
                                       "last rest, this relative step doubled each time, before bisecting; a grain "
                                       "whose every trial passes: the same steps down")
    passage: str = option("crest", kind="choice", choices=("crest", "next-pocket"),
                          doc="a hold ends passed when the centre is past the downstream cylinder's axis "
                              "(crest: no way back from there), or only once the grain also touches the next "
                              "cylinder (next-pocket, the rule before; the same thresholds, longer holds)")
    trial_time: float = option(300.0, low=1.0, high=1e5, unit="sqrt(a/g)",
                               doc="longest hold of one load before it counts as moving")
    rest_speed: float = option(1e-4, low=0.0, high=0.1, low_open=True, unit="sqrt(g a)",
                               doc="at rest: speed below rest_speed sqrt(g a) ...")
    rest_window: float = option(2.0, low=0.0, high=1e3, low_open=True, unit="sqrt(a/g)",
                                doc="... for this long")
    trap_distance: float = option(0.01, low=0.0, high=1.0, low_open=True, unit="a or rad",
                                  doc="a rest position this far from the last one is a trapped move")
    staircase_rel_step: float | None = option(None, low=1e-5, high=0.5, nullable=True, unit="-",
                                              doc="relative staircase step of tau*; null: rel_tol")
    staircase_hold: float = option(50.0, low=0.1, high=1e5, unit="sqrt(a/g)",
                                   doc="hold time of each staircase step")
    rotation_tolerance_deg: float = option(1.0, low=0.0, high=90.0, low_open=True, unit="deg",
                                           doc="a grain that settles farther than this from the requested "
                                               "inclination is reported as rotated, with its settled angle")
    mode_window: float = option(0.1, low=0.0, high=10.0, low_open=True, unit="a",
                                doc="path of each move (centre + a * rotation) whose contacts set the mode")
    flow_refresh: float = option(1e-3, low=0.0, high=0.1, unit="a",
                                 doc="the mean flow velocity over the grain is evaluated exactly when the grain "
                                     "has moved this far (height + a * inclination) and expanded to first order "
                                     "in between (error ~1e-6 of the force at 1e-3); 0: exactly every step")
    chunk_time: float = option(1.0, low=0.0, high=10.0, unit="sqrt(a/g)",
                               doc="longest chunk of steps under one held load (shorter while the grain moves, "
                                   "see chunk_path, and as the overlap's energy bound asks); 0: the load every step")
    chunk_path: float = option(0.01, low=1e-5, high=0.1, unit="a",
                               doc="a moving grain's load is refreshed after at most this path (centre + a "
                                   "rotation) at its current speed")
    # --- monitoring ------------------------------------------------------------------------
    check_every: int = option(50, kind="integer", low=1, high=10000, unit="steps",
                              doc="steps between checks of passage, rest, contacts and overlap")
    max_overlap_ratio: float = option(0.25, low=0.0, high=1.0, low_open=True, unit="-",
                                      doc="overlap / smallest member radius above which the run is unstable")
    progress_every: float = option(10.0, low=0.0, high=1e6, unit="s",
                                   doc="wall time between progress lines on stderr; 0 = silent")

    def __post_init__(self):
        check_fields(self, SettingsError)
        if self.body == "levelset" and self.bed != "spheres":
            raise SettingsError(f"bed = {self.bed!r} cannot be used with body = 'levelset': YADE has no "
                                "level-set/cylinder contact (a level-set grain rests on level-set disks)")
        if self.body == "levelset" and self.motion == "3d":
            raise SettingsError("motion = '3d' cannot be used with body = 'levelset': the level-set grain is a "
                                "twoD ellipse that moves in the flow plane only")

    @property
    def staircase_step(self) -> float:
        """Relative tau* increment of the staircase [-] (``rel_tol`` unless set)."""
        return self.rel_tol if self.staircase_rel_step is None else self.staircase_rel_step

    @classmethod
    def from_mapping(cls, mapping) -> "DemSettings":
        """Build from a config mapping; unknown keys are an error that names them.

        A number written as a string (YAML 1.1 reads ``1e-3`` as one) is accepted for a number field.
        """
        return from_mapping(cls, mapping, "dem setting", SettingsError)

    def as_dict(self) -> dict:
        """Plain dict of all fields (written next to every result)."""
        return dataclasses.asdict(self)


def load_config(path=None, mapping=None):
    """Read a YAML config (or a mapping) into ``(ModelOptions, DemSettings)``.

    Only the top-level sections ``model`` and ``dem`` are read here; any other
    top-level section (the pipeline's own) is ignored. Errors name the key.
    """
    from analytic.options import ModelOptions  # pure numpy/scipy; no yade

    if path is not None:
        import yaml

        with open(path, encoding="utf-8") as fh:
            mapping = yaml.safe_load(fh) or {}
    mapping = mapping or {}
    if not isinstance(mapping, dict):
        raise SettingsError(f"config must be a mapping with sections 'model' and 'dem', got {type(mapping).__name__}")
    for section in ("model", "dem"):
        if mapping.get(section) is not None and not isinstance(mapping[section], dict):
            raise SettingsError(f"config section '{section}' must be a mapping")
    model = ModelOptions.from_mapping(mapping.get("model") or {})
    dem = DemSettings.from_mapping(mapping.get("dem") or {})
    return model, dem


def load_configs(paths) -> dict:
    """Read YAML configs; each later file updates the earlier ones, as ``snakemake --configfile``
    does: mappings merge key by key, anything else (lists included) is replaced whole."""
    import yaml

    config: dict = {}
    for path in paths:
        with open(path, encoding="utf-8") as fh:
            deep_update(config, yaml.safe_load(fh) or {})
    return config


def deep_update(base, new):
    """Merge mapping ``new`` into ``base`` in place (mappings merge, other values replace)."""
    for k, v in new.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            deep_update(base[k], v)
        else:
            base[k] = v
    return base
