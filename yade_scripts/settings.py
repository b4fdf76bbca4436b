"""Numerical settings of the YADE threshold model, validated before any scene is built.

A case config is YAML with two sections::

    model:   # analytic.options.ModelOptions fields (physics shared with the analytic model)
      psi_deg: 15
    dem:     # DemSettings fields below (numerics of the discrete model only)
      n_spheres: 41

This module imports neither yade nor anything outside Debian's python3 with
numpy/scipy/pyyaml, so the Snakemake pipeline (a pip venv) can validate
configs with it. Every field is scale-free where it can be: stiffness and
times are given relative to the grain (``kn_factor`` = k_n a / W, times in
units of sqrt(a/g)), so the threshold does not depend on the grain size a.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["DemSettings", "SettingsError", "load_config", "load_configs", "PROTOCOLS", "BEDS"]

#: Loading protocols: the fast default and the paper's staircase (Section 4).
PROTOCOLS = ("bisection", "staircase")
#: Bed representations: fixed spheres on the cylinder axes in the flow plane, or real cylinders.
BEDS = ("spheres", "cylinders")


#: Settings whose values are names, not numbers.
_STRING_FIELDS = ("bed", "protocol")


class SettingsError(ValueError):
    """A DEM setting outside its allowed range, or an unknown key (the message names it)."""


@dataclass(frozen=True)
class DemSettings:
    """Numerics of one DEM threshold case. Defaults are the chosen production values.

    Time-like settings are in units of the grain's free-fall time sqrt(a/g)
    (``t_g`` below), so they mean the same thing for every grain size.
    """

    # --- scene ---------------------------------------------------------------------------
    a: float = 1e-3  # major semi-axis [m]; the paper needs a >= 5e-4 m; results are scale-free
    n_spheres: int = 81  # clump members for f < 1 (odd: one at the centre); results/convergence: the
    #                      flat grains are within 0.7 % of the finest clumps at 81, up to 1 % off at 41
    bed: str = "spheres"  # "spheres": fixed spheres of radius R on the cylinder axes (same planar contact)
    #                       "cylinders": yade.gridpfacet cylinders (slower, same result; tested)
    # --- contacts ----------------------------------------------------------------------------
    kn_factor: float = 1e4  # k_n a / W [-]: static overlap ~ a / kn_factor, so 1e4 changes the
    #                         rest geometry by ~1e-4 a (negligible) at a moderate time step
    ks_over_kn: float = 1.0  # k_t / k_n [-]; the paper uses K_N = K_T
    friction_deg: float | None = None  # grain-bed friction angle [deg]; None: model.psi_deg
    #                                    (the analytic balances' angle, 15 deg by default)
    # --- time step ------------------------------------------------------------------------
    dt_safety: float = 0.5  # dt = dt_safety * dt_crit, dt_crit = sqrt(min(m, I_z / r_max^2) / k_n)
    dt: float | None = None  # explicit step [s]; refused if above dt_crit
    damping: float = 0.2  # YADE non-viscous (local) damping of the grain [-]: lets a trapped
    #                       grain come to rest; does not move a static equilibrium
    # --- settling --------------------------------------------------------------------------
    settle_time: float = 3.0  # [t_g] gravity-only settling per cycle
    settle_cycles: int = 2  # cycles of (settle, zero the shear forces): removes locked-in shear
    # --- loading protocol --------------------------------------------------------------------
    protocol: str = "bisection"  # "bisection": hold loads from saved rest states, bisect;
    #                              "staircase": the paper's steps of load held for a fixed time
    rel_tol: float = 1e-3  # converged when tau_hi / tau_lo - 1 <= rel_tol [-]
    tau_start_factor: float = 0.5  # first load / analytic minimum threshold [-] (well below it)
    tau_cap_factor: float = 3.0  # give up (mode "none") above this many analytic minima [-]
    bracket_rel: float = 0.01  # first trials at analytic rolling (1 -/+ bracket_rel) [-]
    trial_time: float = 300.0  # [t_g] longest hold of one load before it counts as moving
    rest_speed: float = 1e-4  # at rest: speed below rest_speed * sqrt(g a) ... [-]
    rest_window: float = 2.0  # ... for this long [t_g]
    trap_distance: float = 0.01  # a rest position this far (/ a, or rad) from the last one is a
    #                              trapped move [-]
    staircase_rel_step: float | None = None  # staircase step of tau* (relative) [-]; None: rel_tol
    staircase_hold: float = 50.0  # [t_g] hold time of each staircase step
    mode_window: float = 0.1  # [a] path of each move (centre + a * rotation) whose contacts set the mode
    # --- monitoring ------------------------------------------------------------------------
    check_every: int = 50  # steps between checks of passage, rest, contacts and overlap
    max_overlap_ratio: float = 0.25  # overlap / smallest member radius above which the run is unstable
    progress_every: float = 10.0  # [s wall] between progress lines on stderr; 0 = silent

    def __post_init__(self):
        _num("a", self.a, 5e-4, 1.0)
        if not (isinstance(self.n_spheres, int) and not isinstance(self.n_spheres, bool)):
            raise SettingsError(f"n_spheres = {self.n_spheres!r} must be an odd integer in [3, 401]")
        if not (3 <= self.n_spheres <= 401 and self.n_spheres % 2 == 1):
            raise SettingsError(f"n_spheres = {self.n_spheres!r} must be an odd integer in [3, 401]")
        _choice("bed", self.bed, BEDS)
        _num("kn_factor", self.kn_factor, 1e2, 1e8)
        _num("ks_over_kn", self.ks_over_kn, 0.0, 10.0, low_open=True)
        if self.friction_deg is not None:
            _num("friction_deg", self.friction_deg, 0.0, 89.0)
        _num("dt_safety", self.dt_safety, 0.0, 1.0, low_open=True)
        if self.dt is not None:
            _num("dt", self.dt, 0.0, math.inf, low_open=True, high_open=True)
        _num("damping", self.damping, 0.0, 1.0, high_open=True)
        _num("settle_time", self.settle_time, 0.0, 1e4, low_open=True)
        _int("settle_cycles", self.settle_cycles, 1, 20)
        _choice("protocol", self.protocol, PROTOCOLS)
        _num("rel_tol", self.rel_tol, 1e-5, 0.1)
        _num("tau_start_factor", self.tau_start_factor, 0.0, 1.0, low_open=True, high_open=True)
        _num("tau_cap_factor", self.tau_cap_factor, 1.0, 100.0, low_open=True)
        _num("bracket_rel", self.bracket_rel, 1e-4, 0.5)
        _num("trial_time", self.trial_time, 1.0, 1e5)
        _num("rest_speed", self.rest_speed, 0.0, 1e-1, low_open=True)
        _num("rest_window", self.rest_window, 0.0, 1e3, low_open=True)
        _num("trap_distance", self.trap_distance, 0.0, 1.0, low_open=True)
        if self.staircase_rel_step is not None:
            _num("staircase_rel_step", self.staircase_rel_step, 1e-5, 0.5)
        _num("staircase_hold", self.staircase_hold, 0.1, 1e5)
        _num("mode_window", self.mode_window, 0.0, 10.0, low_open=True)
        _int("check_every", self.check_every, 1, 10000)
        _num("max_overlap_ratio", self.max_overlap_ratio, 0.0, 1.0, low_open=True)
        _num("progress_every", self.progress_every, 0.0, 1e6)

    @property
    def staircase_step(self) -> float:
        """Relative tau* increment of the staircase [-] (``rel_tol`` unless set)."""
        return self.rel_tol if self.staircase_rel_step is None else self.staircase_rel_step

    @classmethod
    def from_mapping(cls, mapping) -> "DemSettings":
        """Build from a config mapping; unknown keys are an error that names them."""
        mapping = dict(mapping or {})
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(mapping) - set(names))
        if unknown:
            raise SettingsError(f"unknown dem setting(s) {unknown}; allowed: {sorted(names)}")
        for name in list(mapping):
            # YAML 1.1 reads "1e-3" (no dot) as a string: accept it for a float setting
            if isinstance(mapping[name], str) and name not in _STRING_FIELDS:
                try:
                    mapping[name] = float(mapping[name])
                except ValueError:
                    pass  # the range check names it
        return cls(**mapping)

    def as_dict(self) -> dict:
        """Plain dict of all fields (written next to every result)."""
        return dataclasses.asdict(self)

    def replace(self, **changes) -> "DemSettings":
        """A validated copy with ``changes``."""
        return dataclasses.replace(self, **changes)


def _num(name, value, low, high, low_open=False, high_open=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SettingsError(f"{name} must be a number, got {value!r}")
    v = float(value)
    lo_ok = v > low if low_open else v >= low
    hi_ok = v < high if high_open else v <= high
    if not math.isfinite(v) or not (lo_ok and hi_ok):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise SettingsError(f"{name} = {value!r} is outside the allowed range {lb}{low:g}, {high:g}{rb}")
    return v


def _int(name, value, low, high):
    if isinstance(value, bool) or not isinstance(value, int) or not (low <= value <= high):
        raise SettingsError(f"{name} = {value!r} must be an integer in [{low}, {high}]")
    return value


def _choice(name, value, allowed):
    if value not in allowed:
        raise SettingsError(f"{name} = {value!r} is not one of {', '.join(map(repr, allowed))}")
    return value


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
    """Read YAML configs; each later file updates the earlier ones (as ``snakemake --configfile``)."""
    import yaml

    config: dict = {}
    for path in paths:
        with open(path, encoding="utf-8") as fh:
            _deep_update(config, yaml.safe_load(fh) or {})
    return config


def _deep_update(base, new):
    for k, v in new.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            _deep_update(base[k], v)
        else:
            base[k] = v
    return base
