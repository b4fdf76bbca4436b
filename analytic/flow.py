"""Flow forces on one grain from its current height, orientation and velocity.

:class:`GrainFlow` is the single path from (u*, grain position, inclination,
grain velocity) to drag and lift, used by the analytic thresholds (with the
resting position) and by the DEM flow engine (every time step, with the
grain's current position and velocity). Shape-only quantities are computed
once in the constructor, so a call costs about ten microseconds.

A grain in a natural bed can be *sheltered* (``shelter_level``): the part of its projected outline
below a fixed level is hidden from the flow by its upstream neighbours. The drag and lift then act
on the exposed part only: the velocity is the mean over the part of the outline above the shelter
level, and the force is scaled by that part's share of the whole outline
(:meth:`GrainFlow.exposed_ratio_3d`). ``exposed_average`` says which mean: ``area`` (the paper's
Eq. 14, the mean of u, squared) or ``square`` (the mean of u^2, the drag of Wiberg and Smith 1987,
doi:10.1029/WR023i008p01471: each strip of the outline at its own dynamic pressure). The two
agree within a few per cent on a grain wholly in the log layer; on a partly buried grain, whose outline
reaches down to where the profile is zero, the squared mean counts the slow part twice (it lowers the
mean, which is then squared), and ``square`` is the drag the grain-scale models use. A shelter level of
-inf is the exposed-part path with nothing hidden: the whole outline, the part below the profile's
start at zero velocity. Without a shelter level (every case but a grain tested in place in a natural
bed) nothing of this runs, and the numbers are those of the whole outline, bit for bit.

Below the crests of a natural bed the profile can be replaced (``sublayer``, heights of the trough and
the crest in the frame of ``y_centre``): the log law, or the continuous profile, is the spatial mean
above the roughness layer; in the interfacial sublayer between the crests and the troughs the
double-averaged velocity is close to linear in height (Nikora et al. 2001, J. Hydraul. Eng. 127(2),
123-133, doi:10.1061/(ASCE)0733-9429(2001)127:2(123)). With a sublayer the velocity is the profile's
above the crest, falls linearly from the profile's value at the crest to zero at the trough, and is
zero below it (:meth:`GrainFlow.profile_velocity_plus`). It acts on the exposed-part path only.
"""

from __future__ import annotations

import math

import numpy as np

from .drag import DragModel
from .geometry import vertical_extent, vertical_extent_ey
from .options import PROFILES, REGIMES, TRANSITION_RE_STAR, ModelOptions, OptionError, regime_for
from .profile import (mean_velocity_ratio_continuous, mean_velocity_ratio_continuous_gradient, u_plus_continuous,
                      zero_velocity_height_plus)
from .shape import check_f, equivalent_diameter, volume
from .velocity import (
    delta_star,
    ellipse_rule,
    log_law,
    mean_velocity_ratio_laminar,
    mean_velocity_ratio_laminar_gradient,
    mean_velocity_ratio_turbulent,
    mean_velocity_ratio_turbulent_gradient,
)

__all__ = ["GrainFlow", "StepForces", "StepForces3D", "TRANSITION_RE_STAR", "regime_for", "check_regime", "check_re_star",
           "check_profile", "ellipse_fraction_above", "ellipse_level_of_fraction"]


def ellipse_fraction_above(t):
    r"""The share of an ellipse's area above the chord at :math:`t` (-1: the bottom, 1: the top) [-].

    .. math:: F(t) = \frac{1}{\pi}\left(\arccos t - t\sqrt{1 - t^2}\right),

    the weights of :func:`analytic.velocity.ellipse_rule` summed over the part above t (the
    circular segment of the unit disk, scaled).

    >>> ellipse_fraction_above(-1.0), ellipse_fraction_above(0.0), ellipse_fraction_above(1.0)
    (1.0, 0.5, 0.0)
    """
    t = max(-1.0, min(1.0, float(t)))
    return (math.acos(t) - t * math.sqrt(1.0 - t * t)) / math.pi


def ellipse_level_of_fraction(fraction):
    """The chord t in [-1, 1] above which an ellipse has the share ``fraction`` of its area
    (:func:`ellipse_fraction_above` inverted, by bisection to 1e-15).

    >>> t = ellipse_level_of_fraction(0.25)
    >>> abs(ellipse_fraction_above(t) - 0.25) < 1e-14, ellipse_level_of_fraction(1.0), ellipse_level_of_fraction(0.0)
    (True, -1.0, 1.0)
    """
    fraction = float(fraction)
    if not 0.0 <= fraction <= 1.0:
        raise OptionError(f"fraction = {fraction!r} is outside the allowed range [0, 1]")
    lo, hi = -1.0, 1.0
    if fraction >= 1.0:
        return -1.0
    if fraction <= 0.0:
        return 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if ellipse_fraction_above(mid) > fraction:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def check_regime(regime, name="regime"):
    """Validate a regime name.

    >>> check_regime("laminar")
    'laminar'
    >>> check_regime("viscous")
    Traceback (most recent call last):
    ...
    analytic.options.OptionError: regime = 'viscous' is not one of 'laminar', 'turbulent'
    """
    if regime not in REGIMES:
        raise OptionError(f"{name} = {regime!r} is not one of 'laminar', 'turbulent'")
    return regime


def check_profile(profile, name="profile"):
    """Validate the velocity profile of a flow: 'continuous', 'laminar' or 'turbulent'.

    >>> check_profile("paper")
    Traceback (most recent call last):
    ...
    analytic.options.OptionError: profile = 'paper' is not one of 'continuous', 'laminar', 'turbulent'
    """
    if profile not in PROFILES:
        raise OptionError(f"{name} = {profile!r} is not one of 'continuous', 'laminar', 'turbulent'")
    return profile


def check_re_star(re_star, name="re_star"):
    """Validate Re* > 0 (finite); raise naming ``name``.

    >>> check_re_star(0)
    Traceback (most recent call last):
    ...
    analytic.options.OptionError: re_star = 0 is outside the allowed range (0, inf)
    """
    arr = np.asarray(re_star, dtype=float)
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0.0):
        raise OptionError(f"{name} = {re_star!r} is outside the allowed range (0, inf)")
    return re_star


class GrainFlow:
    """Drag and lift on a spheroid of semi-axes (a, a f, a f) on the cylinder row.

    Parameters
    ----------
    a : float
        Major semi-axis [m].
    f : float
        Aspect ratio b / a in (0, 1].
    profile : {"continuous", "laminar", "turbulent"}
        Velocity profile: the continuous one (:mod:`analytic.profile`) or a branch of the paper's
        (Section 2.1); :meth:`analytic.options.ModelOptions.branch` gives the one of an Re*.
    options : ModelOptions, optional
    shelter_level : float, optional
        Height [m] (the frame of ``y_centre``) below which the grain's projected outline is sheltered
        by its upstream neighbours: drag and lift on the exposed part only (see the module); -inf: that
        path with nothing hidden. None (the default): the whole outline sees the flow (the paper's path).
    exposed_average : {"area", "square"}
        With a shelter level: the velocity over the exposed part is the mean of u (``area``, the default)
        or the root of the mean of u^2 (``square``, Wiberg and Smith 1987), see the module.

    Examples
    --------
    The paper's sphere at Re* = 1 has U/u* = 0.616 (Eq. 17, R = a); the continuous profile
    gives the same there (the bed is hydraulically smooth):

    >>> gf = GrainFlow(1e-3, 1.0, "laminar")
    >>> round(gf.velocity_ratio(math.sqrt(3) * 1e-3, 0.0, re_star=1.0), 6)
    0.616025
    >>> round(GrainFlow(1e-3, 1.0, "continuous").velocity_ratio(math.sqrt(3) * 1e-3, 0.0, re_star=1.0), 4)
    0.6159
    """

    def __init__(self, a, f, profile, options: ModelOptions | None = None, shelter_level=None,
                 exposed_average="area", sublayer=None):
        check_f(f)
        check_profile(profile)
        self.options = options or ModelOptions()
        o = self.options
        if profile == "continuous" and (o.log_datum != "virtual" or o.velocity_average != "area"):
            raise OptionError("log_datum and velocity_average are readings of the paper's branches: use them "
                              "with profile: paper (the continuous profile keeps the virtual datum and the area mean)")
        self.a = float(a)
        self.f = float(f)
        self.profile = profile
        self.regime = profile  # the name earlier versions used
        self.r_bed = o.r_bed_over_a * self.a
        self.d_eq = float(equivalent_diameter(self.a, self.f))
        self.y0 = o.y0_over_2r * 2.0 * self.r_bed
        self.drag = DragModel(self.f, o)
        self.lift = o.lift_model(profile)
        self.submerged_weight = float((o.rho_s - o.rho_f) * o.g * volume(self.a, self.f))
        self.mass = float(o.rho_s * volume(self.a, self.f))
        self.buoyancy = float(o.rho_f * o.g * volume(self.a, self.f))
        self._area = math.pi * self.d_eq**2 / 4.0
        self._q = 0.5 * o.rho_f * self._area  # dynamic pressure per (m/s)^2 times the area [kg/m]
        self._n = o.quadrature_nodes
        self._relative = bool(o.relative_velocity)
        self._coefficients_sc = self.drag.coefficients_sc
        if shelter_level is not None and not (math.isfinite(shelter_level) or shelter_level == -math.inf):
            raise OptionError(f"shelter_level = {shelter_level!r} must be a finite height [m], -inf or None")
        if exposed_average not in ("area", "square"):
            raise OptionError(f"exposed_average = {exposed_average!r} is not one of 'area', 'square'")
        self.shelter_level = None if shelter_level is None else float(shelter_level)
        self.exposed_average = exposed_average
        if sublayer is not None:
            if shelter_level is None:
                raise OptionError("sublayer needs a shelter_level (-inf for none): it acts on the exposed-part path")
            y_t, y_c = (float(v) for v in sublayer)
            if not (math.isfinite(y_t) and math.isfinite(y_c) and y_t < y_c):
                raise OptionError(f"sublayer = {sublayer!r} must be (trough, crest) heights [m] with trough < crest")
            sublayer = (y_t, y_c)
        self.sublayer = sublayer

    # --- pieces -----------------------------------------------------------------
    def velocity_ratio(self, y_centre, alpha_rad, re_star=None):
        """U / u* over the grain whose centre is at height ``y_centre`` [m] (bed tops at y = R).

        ``re_star`` (u* d_eq / nu) is needed by the laminar and the continuous profiles; a float gives a
        float (the DEM's path), an array an array (the thresholds').
        """
        return self._ratio(y_centre, vertical_extent(self.a, self.f, alpha_rad), re_star)

    def velocity_ratio_3d(self, y_centre, e_y, re_star):
        """U / u* over the grain whose unit major axis has the vertical component ``e_y`` (any orientation:
        the projection of a spheroid on the plane normal to the flow is an ellipse whose chords across
        the flow scale as sqrt(1 - ((y - y_c) / (p_y / 2))^2), so the mean over it is that of the
        in-plane grain with the same vertical extent p_y)."""
        return self._ratio(y_centre, vertical_extent_ey(self.a, self.f, max(-1.0, min(1.0, e_y))), re_star)

    def _ratio(self, y_centre, p_y, re_star):
        """U / u* of the grain of vertical extent ``p_y`` [m] centred at ``y_centre`` [m]."""
        o = self.options
        y_low = y_centre - 0.5 * p_y
        d_s = delta_star(y_low, self.r_bed, o.xi)
        if self.profile == "continuous":
            return mean_velocity_ratio_continuous(re_star, d_s, p_y, self.d_eq, self.y0, o.kappa, n=self._n)
        if self.profile == "laminar":
            return mean_velocity_ratio_laminar(re_star, d_s, p_y, self.d_eq, self._n, o.velocity_average)
        d_log = d_s if o.log_datum == "virtual" else y_low - self.r_bed
        return mean_velocity_ratio_turbulent(d_log, p_y, self.y0, o.kappa, self._n, o.velocity_average)

    def velocity_ratio_and_gradient(self, y_centre, alpha_rad, re_star):
        """U / u* and its derivatives by the centre height [1/m] and the inclination [1/rad] (area mean).

        The chain rule through delta* = y - p_y/2 - (R - 2 xi R) and p_y of e_y = sin(alpha)
        (:func:`analytic.geometry.vertical_extent_ey`), dp_y/dalpha = dp_y/de_y cos(alpha).
        """
        p_y, dp_de = vertical_extent_ey(self.a, self.f, math.sin(alpha_rad), derivative=True)
        return self._ratio_and_gradient(y_centre, p_y, dp_de * math.cos(alpha_rad), re_star)

    def velocity_ratio_and_gradient_ey(self, y_centre, e_y, re_star):
        """U / u* and its derivatives by the centre height [1/m] and by e_y, the vertical component of
        the unit major axis (any orientation, :func:`analytic.geometry.vertical_extent_ey`)."""
        p_y, dp_de = vertical_extent_ey(self.a, self.f, e_y, derivative=True)
        return self._ratio_and_gradient(y_centre, p_y, dp_de, re_star)

    def _ratio_and_gradient(self, y_centre, p_y, dp, re_star):
        """U / u* of the grain of vertical extent p_y centred at y_centre, its derivative by the centre
        height and, through dp (the derivative of p_y by the orientation parameter), by that parameter."""
        o = self.options
        y_low = y_centre - 0.5 * p_y
        d_s = delta_star(y_low, self.r_bed, o.xi)
        if self.profile == "continuous":
            u, ud, up = mean_velocity_ratio_continuous_gradient(re_star, d_s, p_y, self.d_eq, self.y0, o.kappa,
                                                                n=self._n)
        elif self.profile == "laminar":
            u, ud, up = mean_velocity_ratio_laminar_gradient(re_star, d_s, p_y, self.d_eq, self._n)
        else:
            d_log = d_s if o.log_datum == "virtual" else y_low - self.r_bed
            u, ud, up = mean_velocity_ratio_turbulent_gradient(d_log, p_y, self.y0, o.kappa, self._n)
        return u, ud, ud * (-0.5 * dp) + up * dp

    def exposed_ratio_3d(self, y_centre, e_y, re_star):
        r"""(U/u* over the exposed part of the outline, that part's share of the outline) [-, -].

        The exposed part is the part of the projected ellipse (height p_y, centred at ``y_centre``) above
        :attr:`shelter_level`. With heights h above the virtual level, the ellipse's chord t in [-1, 1]
        at :math:`h = \delta^* + (p_y/2)(1 + t)` and :math:`t_s` that of the shelter level, the share
        is :math:`\phi = F(t_s)` (:func:`ellipse_fraction_above`) and the velocity

        .. math:: \frac{U_{exp}}{u^*} = \frac{1}{\phi}\,\frac{2}{\pi}\int_{t_{low}}^{1}
                  \frac{u(h(t))}{u^*}\sqrt{1 - t^2}\,dt, \qquad t_{low} = \max(t_s, t_c),

        the area mean of the profile u(h) over the exposed part, on the nodes of
        :func:`analytic.velocity.ellipse_rule` from the higher of the shelter level and the height t_c
        where the profile starts (zero below it). ``exposed_average: square`` (or the paper's
        ``velocity_average: square``) takes the root of the mean of u^2 instead. A grain wholly below
        the shelter level gets (0, 0).
        """
        o = self.options
        p_y = float(vertical_extent_ey(self.a, self.f, max(-1.0, min(1.0, e_y))))
        h = 0.5 * p_y
        virtual = self.r_bed - 2.0 * o.xi * self.r_bed  # the height of the virtual level in the frame of y
        d_s = y_centre - h - virtual
        t_s = (self.shelter_level - virtual - d_s) / h - 1.0
        phi = ellipse_fraction_above(t_s)
        if phi <= 0.0:
            return 0.0, 0.0
        u, h_c = self._profile_plus(re_star)
        t_low = max(t_s, (h_c - d_s) / h - 1.0)
        if t_low >= 1.0:
            return 0.0, phi
        t, w = ellipse_rule(self._n, t_low)
        vel = np.maximum(u(d_s + h * (1.0 + t)), 0.0)
        if o.velocity_average == "square" or self.exposed_average == "square":
            return math.sqrt(float(np.dot(w, vel * vel)) / phi), phi
        return float(np.dot(w, vel)) / phi, phi

    def _profile_plus(self, re_star):
        """(u(z) / u* as a function of the height z [m] above the virtual level, the height where it starts
        [m]): the profile of the flow, with the interfacial sublayer below the crest if ``sublayer`` is set."""
        o = self.options
        scale = re_star / self.d_eq  # heights -> wall units
        if self.profile == "continuous":
            y0_plus = scale * self.y0
            h_c = zero_velocity_height_plus(y0_plus, o.kappa) / scale

            def u(z):
                return u_plus_continuous(scale * z, y0_plus, o.kappa)
        elif self.profile == "laminar":
            h_c = 0.0

            def u(z):
                return scale * np.maximum(z, 0.0)
        else:
            shift = 0.0 if o.log_datum == "virtual" else 2.0 * o.xi * self.r_bed  # y of the log law from the tops
            h_c = self.y0 + shift

            def u(z):
                return log_law(z - shift, self.y0, o.kappa)
        if self.sublayer is None:
            return u, h_c
        virtual = self.r_bed - 2.0 * o.xi * self.r_bed
        z_t, z_c = (y - virtual for y in self.sublayer)
        u_c = max(float(u(np.array([z_c]))[0]) if z_c > h_c else 0.0, 0.0)

        def u_sub(z):
            z = np.asarray(z, float)
            above = u(np.maximum(z, z_c))  # evaluated at or above the crest only
            return np.where(z >= z_c, above, u_c * np.clip((z - z_t) / (z_c - z_t), 0.0, 1.0))
        return u_sub, min(z_t, h_c)

    def profile_velocity_plus(self, y, re_star):
        """u / u* at heights ``y`` [m] (the frame of ``y_centre``): the profile the exposed-part path averages
        (with the interfacial sublayer if set), zero where it has not started. With the trough at y = 0 and
        the crest at 1.5 mm, linear between them and zero below:

        >>> gf = GrainFlow(1e-3, 1.0, "continuous", shelter_level=-math.inf, sublayer=(0.0, 1.5e-3))
        >>> u = gf.profile_velocity_plus(np.array([-1.0, 0.25, 0.5, 1.0]) * 1.5e-3, re_star=1000.0)
        >>> bool(u[0] == 0.0), round(float(u[1] / u[2]), 12), round(float(u[2] / u[3]), 12)
        (True, 0.5, 0.5)
        """
        u, h_c = self._profile_plus(re_star)
        z = np.asarray(y, float) - (self.r_bed - 2.0 * self.options.xi * self.r_bed)
        return np.where(z >= h_c, np.maximum(u(z), 0.0), 0.0)

    def coefficients(self, re, alpha_rad):
        """C_D and C_L (the lift model of the profile, ``options.lift``) at particle Reynolds number ``re``."""
        return self.drag.coefficients(re, alpha_rad, self.lift)

    def forces_3d(self, u_star, y_centre, axis, re_star=None, velocity=(0.0, 0.0, 0.0)):
        """Flow force (x along the flow, y up, z across) [N] on a grain of any orientation.

        Parameters
        ----------
        u_star : float
            Friction velocity [m/s].
        y_centre : float
            Height of the grain centre [m], bed cylinder centres (or the mean bed sphere centre) at y = 0.
        axis : (float, float, float)
            Unit vector of the major axis (either sense).
        re_star : float, optional
            The friction Reynolds number held fixed (see :meth:`forces`).
        velocity : (float, float, float)
            Velocity of the grain [m/s]; with ``options.relative_velocity`` the forces act on the flow's
            velocity relative to it, w = (U - vx, -vy, -vz).

        Notes
        -----
        Drag along w with C_D of the angle phi between w and the axis (Holzer and Sommerfeld, blended
        over sin^n phi, Eq. 10); lift of Mando and Rosendahl's magnitude C_L = C_D sin^2 phi cos phi
        (or its inertial part, ``options.lift``) in the plane of w and the axis, normal to w, towards
        the axis's end that w meets last (for the in-plane grain, up when the downstream end is raised,
        alpha > 0, down when it dips). With the axis in the flow plane and the grain at rest these are
        :meth:`forces`'s drag and lift.

        Examples
        --------
        >>> gf = GrainFlow(1e-3, 0.5, "continuous")
        >>> a = 0.3
        >>> fx, fy, fz = gf.forces_3d(0.1, 1.2e-3, (math.cos(a), math.sin(a), 0.0), re_star=10.0)
        >>> [round(v / w, 12) for v, w in zip((fx, fy), gf.forces(0.1, 1.2e-3, a, re_star=10.0))], fz
        ([1.0, 1.0], 0.0)
        """
        if re_star is None:
            re_star = u_star * self.d_eq / self.options.nu
        ex, ey, ez = axis
        vx, vy, vz = velocity
        if self.shelter_level is not None:  # a sheltered grain: the exposed part of its outline only
            ratio, phi = self.exposed_ratio_3d(y_centre, ey, re_star)
            if phi <= 0.0:
                return 0.0, 0.0, 0.0
            fx, fy, fz = self._forces_from_ratio(max(0.0, ratio), u_star, re_star, ex, ey, ez, vx, vy, vz)
            return phi * fx, phi * fy, phi * fz
        ratio = max(0.0, float(self.velocity_ratio_3d(y_centre, ey, re_star)))
        return self._forces_from_ratio(ratio, u_star, re_star, ex, ey, ez, vx, vy, vz)

    def _forces_planar(self, ratio, u_star, re_star, ca, sa, vx, vy):
        """(fx, fy) [N] of :meth:`_forces_from_ratio` for a grain in the flow plane (inclination alpha,
        ca = cos(alpha), sa = sin(alpha), velocity (vx, vy)): its case e_z = v_z = 0, the DEM's per-step
        call in the plane (:meth:`forces`, :class:`StepForces`), written with the signed angle b from
        the relative flow to the axis (sin b = sa u_x - ca u_y, cos b = ca u_x + sa u_y): C_L =
        C_D sin b |sin b| cos b then carries the sign of the lift, normal to w. tests/test_flow_paths.py
        holds the two equal to 1e-15.
        """
        if not self._relative:
            vx = vy = 0.0
        wx = ratio * u_star - vx
        if vy == 0.0 and wx > 0.0:  # at rest, or moving along the flow: w along x
            w, ux, uy, cb, sb = wx, 1.0, 0.0, ca, sa
        else:
            w2 = wx * wx + vy * vy
            if w2 == 0.0:
                return 0.0, 0.0
            w = math.sqrt(w2)
            ux, uy = wx / w, -vy / w
            cb, sb = ca * ux + sa * uy, sa * ux - ca * uy
        cd, cl = self._coefficients_sc(w / u_star * re_star, sb, cb, self.lift)
        q = self._q * w * w
        drag, lift = cd * q, cl * q
        return drag * ux - lift * uy, drag * uy + lift * ux

    def _forces_from_ratio(self, ratio, u_star, re_star, ex, ey, ez, vx, vy, vz):
        """Drag and lift (fx, fy, fz) [N] of the mean velocity U = ratio u* on a grain of unit axis e moving
        at v: the one place where the flow force is assembled (:meth:`forces_3d` and
        :class:`StepForces3D` call it; in the flow plane, :meth:`_forces_planar` is its special case).

        Drag along the relative flow w = (U - vx, -vy, -vz); lift of magnitude C_L q in the plane of w and
        the axis, normal to w, towards the end of the axis that w meets last; C_D and C_L at
        Re = |w| d_eq / nu and at the angle phi between w and the axis (sin phi = |e - (e.w) w| / |e|).
        """
        if not self._relative or (vx == 0.0 and vy == 0.0 and vz == 0.0):
            # the grain at rest (every step of a hold): w = (U, 0, 0), the general case below with u = e_x
            if ratio <= 0.0:
                return 0.0, 0.0, 0.0
            s = math.sqrt(ey * ey + ez * ez)
            norm = math.sqrt(s * s + ex * ex)
            cd, cl = self._coefficients_sc(ratio * re_star, s / norm, abs(ex) / norm, self.lift)
            u_mean = ratio * u_star
            q = self._q * u_mean * u_mean
            drag, lift = cd * q, cl * q
            if s > 0.0 and lift != 0.0:
                k = lift / s if ex >= 0.0 else -lift / s
                return drag, k * ey, k * ez
            return drag, 0.0, 0.0
        wx = ratio * u_star - vx
        w2 = wx * wx + vy * vy + vz * vz
        if w2 == 0.0:
            return 0.0, 0.0, 0.0
        w = math.sqrt(w2)
        ux, uy, uz = wx / w, -vy / w, -vz / w
        c = ex * ux + ey * uy + ez * uz  # e . w / |w|
        px, py, pz = ex - c * ux, ey - c * uy, ez - c * uz  # the axis's part normal to the flow
        s = math.sqrt(px * px + py * py + pz * pz)
        norm = math.sqrt(s * s + c * c)  # |e|: 1 for a unit axis
        cd, cl = self._coefficients_sc(w / u_star * re_star, s / norm, abs(c) / norm, self.lift)
        q = self._q * w2
        drag, lift = cd * q, cl * q
        if s > 0.0 and lift != 0.0:
            k = lift / s if c >= 0.0 else -lift / s
            return drag * ux + k * px, drag * uy + k * py, drag * uz + k * pz
        return drag * ux, drag * uy, drag * uz

    def still_fluid_forces(self, axis, velocity, u_star_nu, re_star):
        """Drag and lift (fx, fy, fz) [N] on the grain moving at ``velocity`` [m/s] through fluid at rest
        (U = 0: the relative flow is -v), for a grain of unit major axis ``axis``.

        The viscosity is nu = u_star_nu d_eq / re_star: the DEM holds Re* while u* varies, and in fluid at
        rest takes the viscosity of its trials at the load scale, ``u_star_nu``. This is what damps a grain
        that settles in water, where the DEM's numerical damping is off (config/water.yaml).

        >>> gf = GrainFlow(1e-3, 1.0, "continuous", ModelOptions(fluid="water"))
        >>> fx, fy, fz = gf.still_fluid_forces((1.0, 0.0, 0.0), (0.0, -0.01, 0.0), 0.04, 1.0)
        >>> fy > 0.0 and fx == 0.0 and fz == 0.0   # against the motion
        True
        """
        ex, ey, ez = axis
        vx, vy, vz = velocity
        if vx == 0.0 and vy == 0.0 and vz == 0.0:
            return 0.0, 0.0, 0.0
        return self._forces_from_ratio(0.0, u_star_nu, re_star, ex, ey, ez, vx, vy, vz)

    def step_forces(self, u_star, re_star, refresh, three_d=False):
        """The DEM's per-step force function at one (u*, Re*): see :class:`StepForces` (in the flow
        plane) and :class:`StepForces3D` (any orientation)."""
        return (StepForces3D if three_d else StepForces)(self, u_star, re_star, refresh)

    # --- the per-step call of the DEM --------------------------------------------
    def forces(self, u_star, y_centre, alpha_rad, re_star=None, vx=0.0, vy=0.0):
        """Flow force on the grain (x along the flow, y up) [N] at friction velocity ``u_star``.

        Parameters
        ----------
        u_star : float
            Friction velocity [m/s].
        y_centre : float
            Height of the grain centre [m], bed cylinder centres at y = 0.
        alpha_rad : float
            Current inclination of the major axis [rad] (any sign).
        re_star : float, optional
            Hold the friction Reynolds number at this value while u* varies
            (the viscosity implied is u* d_eq / Re*), as the paper does by
            "rescaling its components" (Section 4). Default: u* d_eq / nu.
        vx, vy : float
            Velocity of the grain [m/s]. With ``options.relative_velocity`` drag and lift act on
            the flow's velocity relative to the grain, w = (U - vx, -vy): drag along w, lift
            normal to it, the coefficients at Re = norm(w) d_eq / nu and at the inclination of the
            axis to w. A grain at rest (the analytic model) has w = (U, 0).

        Returns
        -------
        fx, fy : float
            The force along the flow and upwards: drag and lift for a grain at rest.

        Examples
        --------
        >>> gf = GrainFlow(1e-3, 1.0, "laminar")
        >>> drag, lift = gf.forces(0.1, math.sqrt(3) * 1e-3, 0.0, re_star=1.0)
        >>> tau = gf.tau_star_of(0.1)
        >>> round(drag / gf.submerged_weight / tau, 6)  # = (3/4) (U/u*)^2 C_D
        12.295874
        >>> moving, _ = gf.forces(0.1, math.sqrt(3) * 1e-3, 0.0, re_star=1.0, vx=0.01)
        >>> bool(moving < drag)  # a grain moving with the flow feels less drag
        True
        """
        if re_star is None:
            re_star = u_star * self.d_eq / self.options.nu
        if self.shelter_level is not None:  # the sheltered forces of forces_3d, in the flow plane
            fx, fy, _ = self.forces_3d(u_star, y_centre, (math.cos(alpha_rad), math.sin(alpha_rad), 0.0), re_star,
                                       (vx, vy, 0.0))
            return fx, fy
        ratio = max(0.0, float(self.velocity_ratio(y_centre, alpha_rad, re_star)))
        return self._forces_planar(ratio, u_star, re_star, math.cos(alpha_rad), math.sin(alpha_rad), vx, vy)

    # --- unit conversions -----------------------------------------------------------
    def u_star_of(self, tau_star):
        """Friction velocity [m/s] of a Shields number."""
        o = self.options
        return math.sqrt(tau_star * (o.rho_s - o.rho_f) * o.g * self.d_eq / o.rho_f)

    def tau_star_of(self, u_star):
        """Shields number of a friction velocity, tau* = rho_f u*^2 / ((rho_s - rho_f) g d_eq)."""
        o = self.options
        return o.rho_f * u_star**2 / ((o.rho_s - o.rho_f) * o.g * self.d_eq)


class StepForces:
    """Flow forces for the DEM's per-step call at fixed u* and Re*.

    Drag and lift are computed every step by the same formulas as :meth:`GrainFlow.forces`, the
    drag and lift coefficients at the step's relative velocity exactly; only U/u*, the mean velocity
    over the grain (an integral over the projected ellipse), is evaluated exactly at a reference
    position and expanded to first order in the centre height and the inclination around it. The
    expansion is refreshed (exact value and gradient) as soon as the grain has moved farther than
    ``refresh`` [m] (height plus a times inclination) from its reference. The error is second order
    in that distance: about 1e-7 of U for refresh = 1e-3 a (``tests/test_throughput.py``). A grain
    at rest, most of the steps of a hold, costs one expansion. ``refresh = 0`` evaluates exactly
    every step. The root-mean-square average (``velocity_average: square``) is always exact.
    """

    def __init__(self, flow, u_star, re_star, refresh):
        self.flow = flow
        self.u_star = float(u_star)
        self.re_star = float(re_star)
        self.refresh = float(refresh) if flow.options.velocity_average == "area" else 0.0
        self._ref = None  # (y, alpha, U, dU/dy, dU/dalpha)
        self.evaluations = 0
        self._forces = flow._forces_planar if type(self) is StepForces else flow._forces_from_ratio

    def ratio(self, y, alpha):
        """U / u* at (y, alpha): the expansion, refreshed when the grain has moved beyond ``refresh``."""
        if self.refresh <= 0.0:
            return float(self.flow.velocity_ratio(y, alpha, self.re_star))
        ref = self._ref
        if ref is not None:
            dy, da = y - ref[0], alpha - ref[1]
            if abs(dy) + self.flow.a * abs(da) <= self.refresh:
                return ref[2] + ref[3] * dy + ref[4] * da
        u, du_dy, du_da = self.flow.velocity_ratio_and_gradient(y, alpha, self.re_star)
        self.evaluations += 1
        self._ref = (y, alpha, u, du_dy, du_da)
        return u

    def __call__(self, y, alpha, vx=0.0, vy=0.0):
        """(force along the flow, upwards) [N], as :meth:`GrainFlow.forces`."""
        if self.flow.shelter_level is not None:
            return self.flow.forces(self.u_star, y, alpha, self.re_star, vx, vy)
        ratio = self.ratio(y, alpha)
        return self._forces(ratio if ratio > 0.0 else 0.0, self.u_star, self.re_star, math.cos(alpha),
                            math.sin(alpha), vx, vy)


class StepForces3D(StepForces):
    """:class:`StepForces` for a grain of any orientation: U/u* expanded in the centre height and e_y,
    the vertical component of the unit axis (the only orientation it depends on)."""

    def ratio_ey(self, y, e_y):
        """U / u* at (y, e_y): the expansion in the centre height and e_y, refreshed when the grain has
        moved beyond ``refresh`` (height plus a times the change of e_y)."""
        if self.refresh <= 0.0:
            return float(self.flow.velocity_ratio_3d(y, e_y, self.re_star))
        ref = self._ref
        if ref is not None:
            dy, de = y - ref[0], e_y - ref[1]
            if abs(dy) + self.flow.a * abs(de) <= self.refresh:
                return ref[2] + ref[3] * dy + ref[4] * de
        u, du_dy, du_de = self.flow.velocity_ratio_and_gradient_ey(y, e_y, self.re_star)
        self.evaluations += 1
        self._ref = (y, e_y, u, du_dy, du_de)
        return u

    def __call__(self, y, axis, velocity=(0.0, 0.0, 0.0)):
        """(fx, fy, fz) [N], as :meth:`GrainFlow.forces_3d` (a sheltered grain: exactly that, at every call)."""
        if self.flow.shelter_level is not None:
            return self.flow.forces_3d(self.u_star, y, axis, self.re_star, velocity)
        ex, ey, ez = axis
        ratio = self.ratio_ey(y, ey)
        vx, vy, vz = velocity
        return self._forces(ratio if ratio > 0.0 else 0.0, self.u_star, self.re_star, ex, ey, ez, vx, vy, vz)
