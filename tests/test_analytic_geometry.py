"""Resting geometry: closure, symmetry, sphere limits, and the grains that cannot rest."""

import math

import numpy as np
import pytest

from analytic.geometry import (
    GeometryError,
    resting_geometry,
    surface_point,
    vertical_extent,
)
from analytic.options import OptionError

SHAPES = [(f, al) for f in (1.0, 0.9, 0.75, 0.5, 0.3, 0.15) for al in (0.0, 15.0, 35.0, 60.0)]


def _implicit(geom, x, y):
    """Ellipse equation value (1 on the surface) of a global point."""
    xc, yc = geom.centre
    ca, sa = math.cos(geom.alpha), math.sin(geom.alpha)
    u = ca * (x - xc) + sa * (y - yc)
    v = -sa * (x - xc) + ca * (y - yc)
    return (u / geom.a) ** 2 + (v / geom.b) ** 2


@pytest.mark.parametrize("f,alpha", SHAPES)
def test_contacts_on_grain_and_cylinders(f, alpha):
    """Both contact points lie on the grain surface and on their cylinder (to 1e-10 a)."""
    g = resting_geometry(f, alpha)
    r = g.r_bed
    assert g.residual < 1e-10
    for (px, py), ox in ((g.contact_b, -r), (g.contact_d, r)):
        assert _implicit(g, px, py) == pytest.approx(1.0, abs=1e-10)
        assert math.hypot(px - ox, py) == pytest.approx(r, abs=1e-10)


@pytest.mark.parametrize("f,alpha", SHAPES)
def test_no_overlap_with_either_cylinder(f, alpha):
    """Every surface point of the grain is at least R from both cylinder axes (touching, not cutting)."""
    g = resting_geometry(f, alpha)
    theta = np.linspace(-math.pi, math.pi, 20001)
    x, y = surface_point(g.a, g.f, g.alpha, theta)
    x = x + g.centre[0]
    y = y + g.centre[1]
    for ox in (-g.r_bed, g.r_bed):
        gap = np.hypot(x - ox, y) - g.r_bed
        assert gap.min() > -1e-9
        assert gap.min() < 1e-4 * g.a  # and it does touch


def test_symmetry_at_zero_inclination():
    """At alpha = 0 the rest position is mirror-symmetric about the pocket's axis."""
    for f in (0.9, 0.5, 0.2):
        g = resting_geometry(f, 0.0)
        assert g.centre[0] == pytest.approx(0.0, abs=1e-12)
        assert g.contact_b[0] == pytest.approx(-g.contact_d[0], abs=1e-12)
        assert g.contact_b[1] == pytest.approx(g.contact_d[1], abs=1e-12)
        assert g.theta_n_b == pytest.approx(g.theta_n_d, abs=1e-12)


def test_sphere_on_equal_cylinders():
    """R = a: centres form an equilateral triangle, height sqrt(3) R, contact normals at 60 deg."""
    g = resting_geometry(1.0, 0.0)
    assert g.centre[1] == pytest.approx(math.sqrt(3.0), rel=1e-12)
    assert math.degrees(g.theta_n_d) == pytest.approx(60.0, abs=1e-9)
    assert g.p_y == pytest.approx(2.0)


def test_sphere_on_other_cylinders():
    """Sphere of radius a on cylinders of radius R: height sqrt((a+R)^2 - R^2)."""
    for r in (0.5, 2.0, 5.0):
        g = resting_geometry(1.0, 0.0, a=1.0, r_bed=r)
        assert g.centre[1] == pytest.approx(math.sqrt((1 + r) ** 2 - r**2), rel=1e-12)


def test_alpha_is_ignored_for_a_sphere():
    ref = resting_geometry(1.0, 0.0)
    for al in (15.0, 35.0, 89.0):
        g = resting_geometry(1.0, al)
        assert g.centre == pytest.approx(ref.centre, abs=1e-12)


def test_scales_with_size():
    """Lengths scale with a at fixed R/a."""
    g1 = resting_geometry(0.6, 25.0, a=1.0, r_bed=1.0)
    g2 = resting_geometry(0.6, 25.0, a=2e-3, r_bed=2e-3)
    assert np.allclose(np.array(g2.centre) / 2e-3, g1.centre, rtol=1e-9)


def test_vertical_extent_matches_projection():
    """p_y of Eq. (15) equals the extent of the sampled surface."""
    for f, al in ((0.5, 30.0), (0.25, 60.0), (0.9, 10.0)):
        t = np.linspace(-math.pi, math.pi, 20001)
        _, y = surface_point(1.0, f, math.radians(al), t)
        assert vertical_extent(1.0, f, math.radians(al)) == pytest.approx(y.max() - y.min(), rel=1e-6)


def test_positive_inclination_raises_downstream_end():
    """alpha > 0: the downstream tip is above the upstream tip and D sits higher than B."""
    g = resting_geometry(0.5, 25.0)
    tip = np.array([math.cos(g.alpha), math.sin(g.alpha)]) * g.a
    assert g.centre[1] + tip[1] > g.centre[1] - tip[1] + 0.8 * g.a  # 2 a sin 25 = 0.85 a
    assert g.contact_d[1] > g.contact_b[1]
    assert g.centre[0] > 0.0  # the grain leans into the downstream cylinder


def test_flat_inclined_grains_cannot_rest():
    """YADE-NOTES: f = 0.3 and 0.25 at 35 deg tip over D under gravity alone."""
    for f in (0.3, 0.25):
        g = resting_geometry(f, 35.0)
        assert not g.rests
        assert g.centre[0] > g.contact_d[0]
        with pytest.raises(GeometryError, match=rf"f = {f:g} at alpha = 35 deg cannot rest"):
            resting_geometry(f, 35.0, require_rest=True)
    assert resting_geometry(0.5, 35.0).rests


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"f": 0.0, "alpha_deg": 0.0}, r"f = 0.0 is outside the allowed range \(0, 1\]"),
        ({"f": 1.5, "alpha_deg": 0.0}, r"f = 1.5 is outside the allowed range \(0, 1\]"),
        ({"f": 0.5, "alpha_deg": -1.0}, r"alpha = -1.0 is outside the allowed range \[0, 90\) deg"),
        ({"f": 0.5, "alpha_deg": 90.0}, r"alpha = 90.0 is outside the allowed range \[0, 90\) deg"),
    ],
)
def test_bad_input_names_the_field(kwargs, match):
    with pytest.raises(OptionError, match=match):
        resting_geometry(**kwargs)
