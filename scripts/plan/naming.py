"""What a DEM case is called: a name made from its inputs, never from the code.

A case's name holds its grain and flow (f, alpha, the yaw if any, Re*), its replica or realisation,
and a key: eight hex digits of a SHA-1 over the resolved ``model`` and ``dem`` settings (all fields
spelled out; ``progress_every``, which changes no number, left out) and over the numerics version
(:data:`yade_scripts.engine.settings.NUMERICS_VERSION`, an integer raised by hand when a change is
meant to change results). So a changed setting makes new cases instead of reusing or overwriting
finished ones, a raised numerics version renames every case, and a refactor renames nothing.

Names::

    f<f>_a<alpha>_re<Re*>_<key>                 a table or diagram cell, e.g. f0.9_a15_re1_<key>
    f<f>_a<alpha>_y<yaw>_re<Re*>_<key>          the same at a yaw (3D)
    ..._<key>_r<k>                              replica k of a table cell (k = 1, 2, ...)
    ..._<key>_r<k>_p<x>_<y>                     the same with perturbation sizes other than 1e-4 a, 0.01 deg
    ens_<bed>_f<f>_i<index>_re<Re*>_<key>       realisation <index> of an ensemble, bed row or random
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

from yade_scripts.engine.settings import NUMERICS_VERSION

__all__ = ["Case", "settings_hash", "DEFAULT_PERTURBATION", "UNNAMED_DEM_FIELDS", "LATER_DEM_DEFAULTS"]

#: A replica's perturbation sizes (position [a], angle [deg]) unless the config sets others.
DEFAULT_PERTURBATION = (1e-4, 0.01)

#: DEM settings that change no number (how often a running case prints a line): not in the key.
UNNAMED_DEM_FIELDS = ("progress_every",)
#: DEM settings added after the numerics version was last raised, with the value every case had before them:
#: left out of the key at that value (so adding a setting renames no case), in it at any other.
LATER_DEM_DEFAULTS = {"ramp_shape": "linear"}


def settings_hash(model, dem, numerics_version=None) -> str:
    """Eight hex digits identifying a case's model and DEM settings and the numerics version.

    ``model`` and ``dem`` are :class:`analytic.options.ModelOptions` and
    :class:`yade_scripts.engine.settings.DemSettings` (or anything with ``as_dict()``);
    ``numerics_version`` defaults to :data:`~yade_scripts.engine.settings.NUMERICS_VERSION`.
    The code is not hashed: the same inputs and version give the same key whatever the code looks like.

    >>> from analytic.options import ModelOptions
    >>> from yade_scripts.engine.settings import DemSettings
    >>> k = settings_hash(ModelOptions(), DemSettings())
    >>> k == settings_hash(ModelOptions(), DemSettings(progress_every=0.0)), len(k)
    (True, 8)
    >>> k == settings_hash(ModelOptions(psi_deg=20.0), DemSettings())
    False
    >>> k == settings_hash(ModelOptions(), DemSettings(), numerics_version=NUMERICS_VERSION + 1)
    False
    >>> k == settings_hash(ModelOptions(), DemSettings(ramp_shape="linear")), k == settings_hash(
    ...     ModelOptions(), DemSettings(ramp_shape="geometric"))
    (True, False)
    """
    version = NUMERICS_VERSION if numerics_version is None else int(numerics_version)
    dem_d = {k: v for k, v in dem.as_dict().items()
             if k not in UNNAMED_DEM_FIELDS and not (k in LATER_DEM_DEFAULTS and v == LATER_DEM_DEFAULTS[k])}
    blob = json.dumps({"model": model.as_dict(), "dem": dem_d, "numerics_version": version}, sort_keys=True)
    return hashlib.sha1(blob.encode()).hexdigest()[:8]


@dataclass(frozen=True)
class Case:
    """One DEM case: a table or diagram cell (``replica`` 0, or a replica with a perturbed start), or
    one realisation of an ensemble (``ensemble`` names its bed: row or random)."""

    f: float
    sphericity: float
    alpha_deg: float
    re_star: float
    regime: str  # the velocity profile at its Re*: continuous, laminar or turbulent
    key: str  # settings hash (model, DEM settings, numerics version)
    replica: int = 0  # 0: the cell itself; k > 0: the k-th replica (perturbation seed k)
    perturbation: tuple = ()  # (position [a], angle [deg]) of a replica
    ensemble: str = ""  # "" for a cell; the bed of an ensemble realisation: row or random
    index: int = -1  # the realisation's index in the ensemble's sequence
    yaw_deg: float = 0.0
    random_bed: tuple = ()  # the random bed's fields, as sorted (key, value) pairs

    @property
    def name(self) -> str:
        if self.ensemble:
            return f"ens_{self.ensemble}_f{self.f:g}_i{self.index:04d}_re{self.re_star:g}_{self.key}"
        yaw = f"_y{self.yaw_deg:g}" if self.yaw_deg else ""
        base = f"f{self.f:g}_a{self.alpha_deg:g}{yaw}_re{self.re_star:g}_{self.key}"
        if self.replica == 0:
            return base
        if self.perturbation == DEFAULT_PERTURBATION:
            return f"{base}_r{self.replica}"
        return f"{base}_r{self.replica}_p{self.perturbation[0]:g}_{self.perturbation[1]:g}"  # other sizes: other cases

    @property
    def grain(self) -> tuple:
        """What a settled rest state depends on besides the settings: the grain's shape and start (f,
        alpha, yaw, replica). The cases of one grain at several Re* share it."""
        return (self.f, self.alpha_deg, self.yaw_deg, self.replica)

    def spec_fields(self) -> dict:
        """The CaseSpec fields beyond (f, alpha, Re*, model, dem) that this case sets."""
        out = {}
        if self.yaw_deg:
            out["yaw_deg"] = self.yaw_deg
        if self.random_bed:
            out["random_bed"] = dict(self.random_bed)
        if self.replica:
            out["perturbation"] = {"seed": self.replica, "position": self.perturbation[0],
                                   "angle_deg": self.perturbation[1]}
        return out

    def meta(self) -> dict:
        """What a record says about where the case comes from (merged into it by the batch runner)."""
        out = {"case": self.name, "f": self.f, "sphericity": self.sphericity, "alpha_deg": self.alpha_deg,
               "yaw_deg": self.yaw_deg, "re_star": self.re_star, "regime": self.regime, "settings_hash": self.key,
               "numerics_version": NUMERICS_VERSION, "replica": self.replica}
        if self.ensemble:
            out.update(ensemble_bed=self.ensemble, index=self.index, start_alpha_deg=self.alpha_deg,
                       start_yaw_deg=self.yaw_deg)
        return out
