"""Published Shields curves: formulas, the tau*(Re*) conversion, the band.

Literal expected values are worked out by hand from the published formulas
(the arithmetic is in the comments), so a wrong coefficient or exponent in
``analytic/shields_curves.py`` fails here.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from analytic import shields_curves as sc

#: (name, function of Re* with full_output, native function, power p with Re* = sqrt(tau) X**p)
CONVERSIONS = [
    ("soulsby_whitehouse_1997", sc.soulsby_whitehouse_1997_of_re_star, sc.soulsby_whitehouse_1997, 1.5),
    ("brownlie_1981", sc.brownlie_1981_of_re_star, sc.brownlie_1981, 1.0),
    ("cao_pender_meng_2006", sc.cao_pender_meng_2006_of_re_star, sc.cao_pender_meng_2006, 1.0),
    ("paphitis_2001", sc.paphitis_2001_of_re_star, None, 1.0),
]
IDS = [c[0] for c in CONVERSIONS]


# --- the native formulas -----------------------------------------------------


def test_soulsby_whitehouse_hand_value():
    # 0.30 / 2.2 = 0.1363636; 0.055 (1 - exp(-0.02)) = 0.055 * 0.0198013 = 0.0010891
    assert sc.soulsby_whitehouse_1997(1.0) == pytest.approx(0.1374527, rel=1e-6)


def test_soulsby_whitehouse_asymptotes():
    assert sc.soulsby_whitehouse_1997(1e-9) == pytest.approx(0.30, rel=1e-6)
    assert sc.soulsby_whitehouse_1997(1e8) == pytest.approx(0.055, rel=1e-6)


def test_brownlie_hand_values_and_asymptote():
    # Rp = 100: x = 100**-0.6 = 0.0630957; 0.22 x = 0.0138811;
    # 0.06 exp(-17.77 x) = 0.06 exp(-1.121211) = 0.06 * 0.325884 = 0.0195530
    assert sc.brownlie_1981(100.0) == pytest.approx(0.0334341, rel=1e-5)
    assert sc.brownlie_1981(1e15) == pytest.approx(0.06, rel=1e-5)
    # fine grains: 0.22 Rp^-0.6, the exponential term vanishes
    assert sc.brownlie_1981(1e-3) == pytest.approx(0.22 * 10**1.8, rel=1e-9)


def test_cao_pieces_and_joints():
    assert sc.cao_pender_meng_2006(1.0) == pytest.approx(0.1414, rel=1e-12)
    below, at = sc.cao_pender_meng_2006(np.array([np.nextafter(6.61, 0.0), 6.61]))
    # the published coefficients leave a 1.49 % step at Ri = 6.61 (0.09148 -> 0.09013)
    assert below == pytest.approx(0.0914768, rel=1e-5)
    assert at == pytest.approx(0.0901310, rel=1e-5)
    assert abs(below / at - 1.0) < 0.016
    at2, above2 = sc.cao_pender_meng_2006(np.array([282.84, np.nextafter(282.84, np.inf)]))
    assert abs(at2 / above2 - 1.0) < 0.01  # 0.22 %
    assert np.all(sc.cao_pender_meng_2006(np.array([283.0, 1e3, 1e6])) == 0.045)


def test_paphitis_hand_values():
    # Re* = 0.01: 0.188/1.01 = 0.1861386;
    # 0.0475 (1 - 0.699 exp(-0.00015)) = 0.0475 * 0.3011048 = 0.0143025
    assert sc.paphitis_2001(0.01) == pytest.approx(0.2004411, rel=1e-6)
    # Re* = 1e4: 0.188/10001 + 0.0475 (1 - 0.699 e^-150) = 1.88e-5 + 0.0475
    assert sc.paphitis_2001(1e4) == pytest.approx(0.0475188, rel=1e-6)


def test_scalar_in_float_out_and_shape_kept():
    assert type(sc.paphitis_2001(1.0)) is float
    assert type(sc.brownlie_1981_of_re_star(1.0)) is float
    grid = np.logspace(-1, 3, 12).reshape(3, 4)
    for _, of_re, _, _ in CONVERSIONS:
        assert np.shape(of_re(grid)) == (3, 4)


# --- the Re* conversion ------------------------------------------------------


@pytest.mark.parametrize("name, of_re, native, power", CONVERSIONS, ids=IDS)
@settings(max_examples=200, deadline=None)
@given(log_re=st.floats(min_value=-3.0, max_value=5.0))
def test_round_trip(name, of_re, native, power, log_re):
    re_star = 10.0**log_re
    tau, param = of_re(re_star, full_output=True)
    assert math.sqrt(tau) * param**power == pytest.approx(re_star, rel=1e-6)
    if native is not None:  # the returned tau* is on the published curve
        assert native(param) == pytest.approx(tau, rel=1e-9)


@pytest.mark.parametrize("name, of_re, native, power", CONVERSIONS, ids=IDS)
def test_round_trip_vectorised(name, of_re, native, power):
    re_star = np.logspace(-3, 5, 401)
    tau, param = of_re(re_star, full_output=True)
    np.testing.assert_allclose(np.sqrt(tau) * param**power, re_star, rtol=1e-6)


@pytest.mark.parametrize("re_star", [0.05, 1.0, 10.0, 300.0, 5e3])
def test_conversion_matches_brentq(re_star):
    # an independent solver on the native formula
    d_star = brentq(lambda x: math.sqrt(sc.soulsby_whitehouse_1997(x)) * x**1.5 - re_star, 1e-6, 1e6, xtol=1e-14)
    assert sc.soulsby_whitehouse_1997_of_re_star(re_star) == pytest.approx(
        sc.soulsby_whitehouse_1997(d_star), rel=1e-8
    )
    rp = brentq(lambda x: math.sqrt(sc.brownlie_1981(x)) * x - re_star, 1e-6, 1e6, xtol=1e-14)
    assert sc.brownlie_1981_of_re_star(re_star) == pytest.approx(sc.brownlie_1981(rp), rel=1e-8)


def mid_piece(ri):
    return (1 + (0.0223 * ri) ** 2.8358) ** 0.3542 / (3.0946 * ri**0.6769)


def test_cao_of_re_star_takes_smaller_ri_in_overlap():
    # Re* in [1.9844, 1.9992] is reached on the first piece (Ri < 6.61) and on the second
    tau, ri = sc.cao_pender_meng_2006_of_re_star(1.99, full_output=True)
    assert ri < 6.61
    assert tau == pytest.approx(0.1414 * ri**-0.2306, rel=1e-12)
    # Re* in [59.9994, 60.0657] on the second piece (Ri <= 282.84) and on the third
    tau, ri = sc.cao_pender_meng_2006_of_re_star(60.03, full_output=True)
    assert 250.0 < ri <= 282.84
    assert tau == pytest.approx(mid_piece(ri), rel=1e-12)
    assert tau > 0.045
    tau, ri = sc.cao_pender_meng_2006_of_re_star(59.0, full_output=True)
    assert 6.61 <= ri <= 282.84
    assert tau == pytest.approx(mid_piece(ri), rel=1e-12)
    assert sc.cao_pender_meng_2006_of_re_star(60.07) == 0.045


def test_re_star_increases_with_grain_parameter():
    x = np.logspace(-4, 6, 5001)
    assert np.all(np.diff(np.sqrt(sc.soulsby_whitehouse_1997(x)) * x**1.5) > 0)
    assert np.all(np.diff(np.sqrt(sc.brownlie_1981(x)) * x) > 0)
    for lo, hi in [(1e-4, 6.6), (6.61, 282.84), (283.0, 1e6)]:  # each Cao piece
        r = np.logspace(np.log10(lo), np.log10(hi), 2001)
        assert np.all(np.diff(np.sqrt(sc.cao_pender_meng_2006(r)) * r) > 0)


@pytest.mark.parametrize("name", sorted(sc.PUBLISHED_CURVES))
def test_shape_of_shields_curve(name):
    """Falls with Re* in the viscous range; minimum near 0.03 at Re* of order 10."""
    re_star = np.logspace(-2, 4, 3001)
    tau = sc.tau_star_of_re_star(re_star, name)
    assert np.all(np.diff(tau[re_star < 1.0]) < 0)
    i = int(np.argmin(tau))
    assert 5.0 < re_star[i] < 50.0
    assert 0.025 < tau[i] < 0.035
    assert 0.04 < tau[-1] < 0.065  # rough-bed plateau


# --- registry and band -------------------------------------------------------


def test_registry_entries():
    assert set(sc.PUBLISHED_CURVES) == {n for n, *_ in CONVERSIONS}
    for name, curve in sc.PUBLISHED_CURVES.items():
        assert curve.re_star_min < curve.re_star_max
        assert curve.citation
        assert curve.tau_star(1.0) == sc.tau_star_of_re_star(1.0, name)
    with pytest.raises(TypeError):
        sc.PUBLISHED_CURVES["new"] = None


def test_band_brackets_every_curve_and_touches_them():
    re_star = np.logspace(-2, 4, 301)
    lower, upper = sc.shields_band(re_star)
    all_tau = np.array([c.tau_star(re_star) for c in sc.PUBLISHED_CURVES.values()])
    np.testing.assert_array_equal(lower, all_tau.min(axis=0))
    np.testing.assert_array_equal(upper, all_tau.max(axis=0))
    assert np.all(upper > lower)


def test_band_of_one_curve_is_that_curve():
    lower, upper = sc.shields_band([0.5, 5.0], curves=["paphitis_2001"])
    np.testing.assert_array_equal(lower, upper)
    assert lower[0] == pytest.approx(0.188 / 1.5 + 0.0475 * (1 - 0.699 * math.exp(-0.0075)))


def test_band_hand_values():
    # at Re* = 100: Paphitis 0.04195 is the lowest, Cao 0.045 the highest
    lower, upper = sc.shields_band(100.0)
    assert lower == pytest.approx(0.0419529, rel=1e-5)
    assert upper == 0.045


# --- errors ------------------------------------------------------------------


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
@pytest.mark.parametrize("name, of_re, native, power", CONVERSIONS, ids=IDS)
def test_re_star_out_of_range(bad, name, of_re, native, power):
    with pytest.raises(ValueError, match=r"re_star = .* outside the allowed range \(0, inf\)"):
        of_re(np.array([1.0, bad]))


def test_native_out_of_range_names_argument():
    with pytest.raises(ValueError, match=r"^d_star = 0\.0 is outside the allowed range \(0, inf\)"):
        sc.soulsby_whitehouse_1997(0.0)
    with pytest.raises(ValueError, match=r"^rp = -2\.0 is outside"):
        sc.brownlie_1981(-2.0)
    with pytest.raises(ValueError, match=r"^ri = "):
        sc.cao_pender_meng_2006([1.0, 0.0])
    with pytest.raises(ValueError, match=r"^s = 1\.0 is outside the allowed range \(1, inf\)"):
        sc.grain_reynolds_number(1e-3, 1.0, 1e-6)


def test_band_out_of_range_names_re_star_and_range():
    with pytest.raises(ValueError, match=r"re_star = 100000\.0 .* allowed range \[0\.01, 10000\.0\]"):
        sc.shields_band([1.0, 1e5])
    with pytest.raises(ValueError, match=r"re_star = 0\.001 "):
        sc.shields_band(1e-3)


def test_unknown_curve():
    with pytest.raises(ValueError, match="curve = 'shields'"):
        sc.tau_star_of_re_star(1.0, "shields")
    with pytest.raises(ValueError, match="curve = 'shields'"):
        sc.shields_band(1.0, curves=["shields"])
