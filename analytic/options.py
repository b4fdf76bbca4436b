"""Model options: every constant and every choice the paper leaves open.

Each field is named after the physical quantity, carries its unit in the comment,
and defaults to the paper's reading (Bravo et al., Sections 2 and 4; see
``../shared/spec/MODEL.md``). The same object configures the analytic
thresholds and the DEM flow engine, so both answer the same question.

Options the paper leaves open (MODEL.md, last section), with the default chosen:

``laminar_lift``
    Whether lift acts in the laminar regime. Default ``False``, for a physical
    reason and because Table 1 confirms it: the lift coefficient of Mando and
    Rosendahl (2010) is a correlation for *high* particle Reynolds numbers (it
    is in their title), while at Re* <= 1 the grain sits in a viscous flow
    with Re = U d_eq / nu < 1, where inertial lift is O(Re) small. The literal
    reading of the paper's Eq. (13), lift in both regimes (``True``), puts the
    rolling threshold of the Table 1 cells marked R up to 17 % below the
    published values; without it the worst of them is 9.5 % low and 15 of 18
    agree within 3 % (``results/analytic/table1_comparison.csv``). In the
    turbulent regime lift is always applied.
``blend_exponent``
    Exponent n in C_D(alpha) = C_D0 + (C_D90 - C_D0) sin^n(alpha), Eq. (10).
    The OCR shows ``sin^3`` and Mando and Rosendahl (2010) use 3: default 3.
``kappa``
    Von Karman constant: 0.41 (paper, Section 2.1). The rounded 1/kappa = 2.5
    of the same line is available as ``kappa=0.4``.
``psi_deg``
    Friction angle of the analytic balances [deg]. Default 15 deg, the value
    the paper gives "between particles"; 40 deg is its grain-to-boundary value.
    Only the sliding modes depend on it.
``sphericity_axes``
    ``"per-direction"`` (default): at alpha = 0 the flow sees the transverse
    section pi b c and at alpha = 90 deg the section pi a c, as the
    definitions of Holzer and Sommerfeld (2008) require. ``"paper-literal"``
    uses the OCR text's single pair (S_l = pi a c, S_t = pi b c) for both.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["ModelOptions", "OptionError", "REGIMES"]

#: The two flow regimes of the paper, Section 2.1.
REGIMES = ("laminar", "turbulent")


class OptionError(ValueError):
    """A model option or input outside its allowed range (names the option)."""


def _check_range(name, value, low, high, low_open=False, high_open=False):
    """Raise :class:`OptionError` naming ``name`` unless ``value`` is in range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise OptionError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise OptionError(f"{name} must be finite, got {value!r}")
    lo_ok = v > low if low_open else v >= low
    hi_ok = v < high if high_open else v <= high
    if not (lo_ok and hi_ok):
        lb = "(" if low_open else "["
        rb = ")" if high_open else "]"
        raise OptionError(f"{name} = {value!r} is outside the allowed range {lb}{low:g}, {high:g}{rb}")
    return v


@dataclass(frozen=True)
class ModelOptions:
    """Physical constants and model choices shared by the analytic model and the DEM.

    Defaults are the paper's (Section 4: air, rho_f = 1 kg/m^3, nu = 1e-5 m^2/s,
    g = 9.81 m/s^2, rho_s = 2500 kg/m^3, y0 = 2R/25; Section 2.1: xi = 0.25,
    kappa = 0.41) and MODEL.md's R = a.

    Examples
    --------
    >>> ModelOptions().psi_deg
    15.0
    >>> ModelOptions(kappa=-1)
    Traceback (most recent call last):
    ...
    analytic.options.OptionError: kappa = -1 is outside the allowed range (0, 1]
    """

    rho_f: float = 1.0  # fluid density [kg/m^3], air (paper Sec. 4)
    rho_s: float = 2500.0  # grain density [kg/m^3] (paper Sec. 4)
    nu: float = 1e-5  # kinematic viscosity [m^2/s] (paper Sec. 4)
    g: float = 9.81  # gravity [m/s^2]
    r_bed_over_a: float = 1.0  # bed cylinder radius R / a (MODEL.md: R = a gives 0.047)
    xi: float = 0.25  # virtual level depth / 2R, after van Rijn (1984) (paper Eq. 16)
    y0_over_2r: float = 1.0 / 25.0  # roughness length y0 / 2R (paper Sec. 4: y0 = 2R/25)
    kappa: float = 0.41  # von Karman constant (paper Sec. 2.1)
    psi_deg: float = 15.0  # friction angle of the analytic balances [deg] (paper Sec. 4)
    blend_exponent: float = 3.0  # n in Eq. (10); Mando and Rosendahl (2010) use 3
    laminar_lift: bool = False  # lift in the laminar regime: off, see module docstring
    sphericity_axes: str = "per-direction"  # or "paper-literal", see module docstring
    quadrature_nodes: int = 48  # Gauss-Legendre nodes of the turbulent mean velocity, Eq. (18)

    def __post_init__(self):
        _check_range("rho_f", self.rho_f, 0.0, math.inf, low_open=True, high_open=True)
        _check_range("rho_s", self.rho_s, 0.0, math.inf, low_open=True, high_open=True)
        if not self.rho_s > self.rho_f:
            raise OptionError(
                f"rho_s = {self.rho_s} must exceed rho_f = {self.rho_f}: the grain must sink"
            )
        _check_range("nu", self.nu, 0.0, math.inf, low_open=True, high_open=True)
        _check_range("g", self.g, 0.0, math.inf, low_open=True, high_open=True)
        _check_range("r_bed_over_a", self.r_bed_over_a, 0.05, 20.0)
        _check_range("xi", self.xi, 0.0, 0.5)
        _check_range("y0_over_2r", self.y0_over_2r, 0.0, 1.0, low_open=True)
        _check_range("kappa", self.kappa, 0.0, 1.0, low_open=True)
        _check_range("psi_deg", self.psi_deg, 0.0, 89.0)
        _check_range("blend_exponent", self.blend_exponent, 0.5, 10.0)
        if not isinstance(self.laminar_lift, bool):
            raise OptionError(f"laminar_lift must be true or false, got {self.laminar_lift!r}")
        if self.sphericity_axes not in ("per-direction", "paper-literal"):
            raise OptionError(
                "sphericity_axes must be 'per-direction' or 'paper-literal', "
                f"got {self.sphericity_axes!r}"
            )
        if not (isinstance(self.quadrature_nodes, int) and 4 <= self.quadrature_nodes <= 512):
            raise OptionError(
                f"quadrature_nodes = {self.quadrature_nodes!r} must be an integer in [4, 512]"
            )

    @property
    def mu(self) -> float:
        """Coulomb friction coefficient tan(psi) [-]."""
        return math.tan(math.radians(self.psi_deg))

    @property
    def relative_density(self) -> float:
        """s = rho_s / rho_f [-]."""
        return self.rho_s / self.rho_f

    def replace(self, **changes) -> "ModelOptions":
        """A copy with ``changes`` applied (validated again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_mapping(cls, mapping) -> "ModelOptions":
        """Build from a config mapping; an unknown key is an error that names it."""
        mapping = dict(mapping or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(mapping) - names)
        if unknown:
            raise OptionError(
                f"unknown model option(s) {unknown}; allowed: {sorted(names)}"
            )
        return cls(**mapping)

    def as_dict(self) -> dict:
        """Plain dict of all fields (for JSON output next to every result)."""
        return dataclasses.asdict(self)

