"""The study a config describes: shapes, cases, and their identities.

Shared by the Snakefile and the pipeline's scripts (and usable alone, for
debugging a step outside Snakemake). A config has the sections

``model``     physics, :class:`analytic.options.ModelOptions`;
``dem``       DEM numerics, :class:`yade_scripts.settings.DemSettings`;
``tables``    grids of f by alpha at a few Re* (the paper's Tables 1 and 2);
``diagrams``  extended Shields diagrams: shapes by alpha over a Re* range;
``convergence``, ``stability``  the numerical studies (see their rules).

A shape is given by ``f`` or by ``sphericity`` (converted to f and shown as
both). Each DEM case is named by its (f, alpha, Re*) and a short hash of the
model and DEM settings it ran with and of the code that computes it, so a
change of settings or code makes new cases instead of reusing or overwriting
finished ones.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analytic.flow import regime_for  # noqa: E402
from analytic.options import ModelOptions, OptionError  # noqa: E402
from analytic.shape import f_from_sphericity, sphericity  # noqa: E402
from yade_scripts.settings import DemSettings, SettingsError, load_configs  # noqa: E402,F401

__all__ = ["Shape", "Case", "Study", "ConfigError", "settings_hash", "load_configs"]


class ConfigError(ValueError):
    """A config value that the schema cannot check (the message names the key)."""


@dataclass(frozen=True)
class Shape:
    """A grain shape: f and its sphericity, and how the user gave it."""

    f: float
    sphericity: float
    given_as: str  # "f" or "sphericity"

    @classmethod
    def from_entry(cls, entry, where):
        if not isinstance(entry, dict) or len(set(entry) & {"f", "sphericity"}) != 1:
            raise ConfigError(f"{where}: a shape needs exactly one of 'f' or 'sphericity', got {entry!r}")
        try:
            if "f" in entry:
                f = float(entry["f"])
                if not 0.0 < f <= 1.0:
                    raise OptionError(f"{where}.f = {entry['f']!r} is outside the allowed range (0, 1]")
                return cls(f, float(sphericity(f)), "f")
            f = round(f_from_sphericity(entry["sphericity"]), 6)
            return cls(f, float(entry["sphericity"]), "sphericity")
        except OptionError as exc:
            raise ConfigError(f"{where}: {exc}") from None


@dataclass(frozen=True)
class Case:
    """One DEM threshold case."""

    f: float
    sphericity: float
    alpha_deg: float
    re_star: float
    regime: str
    key: str  # settings hash

    @property
    def name(self) -> str:
        return f"f{self.f:g}_a{self.alpha_deg:g}_re{self.re_star:g}_{self.key}"


#: Source files whose content decides a DEM result besides the settings: the physics and the DEM.
CODE_FILES = ("analytic/*.py", "yade_scripts/dem.py", "yade_scripts/settings.py", "yade_scripts/run_case.py")


def code_hash() -> str:
    """Digest of the code a DEM case runs (``CODE_FILES``), so a code change renames the cases.

    A finished case is then never reused by code that would compute it differently; its
    file stays where it was (nothing is overwritten).
    """
    h = hashlib.sha1()
    for pattern in CODE_FILES:
        for path in sorted(ROOT.glob(pattern)):
            h.update(path.relative_to(ROOT).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def settings_hash(model: ModelOptions, dem: DemSettings) -> str:
    """Eight hex digits identifying the model and DEM settings of a case, and the code that runs it."""
    blob = json.dumps({"model": model.as_dict(), "dem": dem.as_dict(), "code": code_hash()}, sort_keys=True)
    return hashlib.sha1(blob.encode()).hexdigest()[:8]


class Study:
    """Everything the pipeline derives from one validated config mapping."""

    def __init__(self, config: dict):
        self.config = config
        try:
            self.model = ModelOptions.from_mapping(config.get("model") or {})
        except OptionError as exc:
            raise ConfigError(f"model: {exc}") from None
        try:
            self.dem = DemSettings.from_mapping(config.get("dem") or {})
        except SettingsError as exc:
            raise ConfigError(f"dem: {exc}") from None
        self.key = settings_hash(self.model, self.dem)
        t = config.get("tables") or {}
        self.table_shapes = [Shape.from_entry(s, f"tables.shapes[{i}]") for i, s in enumerate(t.get("shapes", []))]
        self.table_alpha = [float(a) for a in t.get("alpha_deg", [])]
        self.table_re = [float(r) for r in t.get("re_star", [])]
        self.table_dem = bool(t.get("dem", True))
        d = config.get("diagrams") or {}
        self.diagram_shapes = [Shape.from_entry(s, f"diagrams.shapes[{i}]") for i, s in enumerate(d.get("shapes", []))]
        self.diagram_alpha = [float(a) for a in d.get("alpha_deg", [])]
        self.diagram_re_range = (float(d.get("re_star_min", 0.1)), float(d.get("re_star_max", 1500.0)))
        if not self.diagram_re_range[1] > self.diagram_re_range[0]:
            raise ConfigError(
                f"diagrams.re_star_max = {self.diagram_re_range[1]:g} must exceed "
                f"diagrams.re_star_min = {self.diagram_re_range[0]:g}"
            )
        self.diagram_points = int(d.get("points", 300))
        self.diagram_dem_re = [float(r) for r in d.get("dem_re_star", [])]

    def _case(self, shape: Shape, alpha, re_star) -> Case:
        alpha = 0.0 if shape.f == 1.0 else float(alpha)  # a sphere has no inclination
        return Case(shape.f, shape.sphericity, alpha, float(re_star), regime_for(re_star), self.key)

    def cases(self) -> dict:
        """All DEM cases of the study by name (table and diagram cases merged)."""
        out = {}
        if self.table_dem:
            for s in self.table_shapes:
                for a in self.table_alpha:
                    for r in self.table_re:
                        c = self._case(s, a, r)
                        out[c.name] = c
        for s in self.diagram_shapes:
            for a in self.diagram_alpha:
                for r in self.diagram_dem_re:
                    c = self._case(s, a, r)
                    out[c.name] = c
        return out

    def case_config(self) -> dict:
        """The ``model`` and ``dem`` sections every case runs with (all fields spelled out)."""
        return {"model": self.model.as_dict(), "dem": self.dem.as_dict()}

