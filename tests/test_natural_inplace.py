"""A surface grain tested in place: the scene, the datum, the roughness, the shelter, the pick, the refusals, and
a sphere in a regular pocket of three spheres through YADE against its pocket's analytic balance.

References: the regular pocket's pivot angle over the pair of downstream spheres is atan(1 / (2 sqrt 2)) =
19.47 deg (Kirchner et al. 1990); the exposed-area force of a sphere in the viscous sublayer is the closed form
of the mean of a linear profile over a circular segment (its centroid, 4 r sin^3(s) / (3 (2 s - sin 2s)) above
the chord, s the half angle).
"""

import math

import numpy as np
import pytest

from analytic.flow import GrainFlow, ellipse_fraction_above, ellipse_level_of_fraction
from analytic.options import ModelOptions
from analytic.profile import mean_velocity_ratio_continuous
from tests.natural_beds import D50, pocket_bed
from tests.workflow import HAS_YADE, run_specs
from yade_scripts.engine import CaseSpec
from yade_scripts.engine.case import checked
from yade_scripts.engine.settings import DemSettings, SettingsError
from yade_scripts.natural.inplace import NaturalError, load_bed_data, natural_spec, pick_order, prepare


@pytest.fixture(scope="module")
def pocket(tmp_path_factory):
    return pocket_bed(tmp_path_factory.mktemp("pocket"))


# ------------------------------------------------------------------------------------------------ the shelter
def test_an_unsheltered_outline_gets_the_forces_of_the_whole_outline():
    """A shelter level below the grain: the forces of the whole outline (1e-13, another quadrature path)."""
    for profile, opts, re_star in (("continuous", ModelOptions(), 10.0), ("laminar", ModelOptions(profile="paper"), 1.0),
                                   ("turbulent", ModelOptions(profile="paper"), 1000.0)):
        free = GrainFlow(1e-3, 0.6, profile, opts)
        low = GrainFlow(1e-3, 0.6, profile, opts, shelter_level=-1.0)
        axis = (math.cos(0.3), math.sin(0.3), 0.0)
        assert low.forces_3d(0.05, 1.9e-3, axis, re_star) == pytest.approx(free.forces_3d(0.05, 1.9e-3, axis, re_star),
                                                                            rel=1e-12)


@pytest.mark.parametrize("fraction", [0.9, 0.5, 0.2])
def test_the_exposed_area_force_is_the_analytic_integral(fraction):
    """A sphere in the viscous sublayer (u = u* y+, the paper's laminar branch, lift off) sheltered below the
    chord that leaves it the share ``fraction`` of its frontal disc: the drag is fraction x 1/2 rho C_D A U^2 with
    U the linear profile at the centroid of the exposed segment, C_D at U d / nu."""
    a, re_star, u_star = 1e-3, 1.0, 0.02
    opts = ModelOptions(profile="paper")
    y_c = 2.5e-3  # the centre above the bed's centres; the virtual level at R - 2 xi R = 0.5 a
    t_s = ellipse_level_of_fraction(fraction)
    flow = GrainFlow(a, 1.0, "laminar", opts, shelter_level=y_c + t_s * a)
    fx, fy, fz = flow.forces_3d(u_star, y_c, (1.0, 0.0, 0.0), re_star)
    s = math.acos(t_s)  # half angle of the exposed segment
    centroid = y_c + 4.0 * a * math.sin(s) ** 3 / (3.0 * (2.0 * s - math.sin(2.0 * s)))
    d = 2.0 * a
    u = u_star * re_star * (centroid - 0.5 * a) / d  # u = u* y+ = u* Re* y / d from the virtual level
    cd, _ = flow.coefficients(u / u_star * re_star, 0.0)
    drag = fraction * 0.5 * opts.rho_f * float(cd) * math.pi * a * a * u * u
    assert fx == pytest.approx(drag, rel=1e-9)
    assert fy == 0.0 and fz == 0.0
    assert ellipse_fraction_above(t_s) == pytest.approx(fraction, abs=1e-14)


@pytest.mark.parametrize("shelter_t", [-math.inf, -0.2, 0.4])
def test_the_exposed_drag_is_the_mean_of_u_squared_over_the_exposed_part(shelter_t):
    """Wiberg & Smith's (1987) drag 1/2 rho C_D A_e <u^2>_e: a sphere in the rough log layer u = u* ln(z / y0) /
    kappa (the paper's turbulent branch, zero below y0) whose outline reaches below y0, sheltered below the chord
    t_s (-inf: nothing hidden), against an independent quadrature of u^2 over the exposed part (1e-6)."""
    a, re_star, u_star = 1e-3, 1000.0, 0.05
    opts = ModelOptions(profile="paper")
    virtual = a * (1.0 - 2.0 * opts.xi)  # the virtual level, R - 2 xi R with R = a
    y_c = virtual + 0.7 * a  # the grain's lowest 0.3 a below the datum, and more of it below y0
    level = -math.inf if shelter_t == -math.inf else y_c + shelter_t * a
    flow = GrainFlow(a, 1.0, "turbulent", opts, shelter_level=level, exposed_average="square")
    fx, fy, fz = flow.forces_3d(u_star, y_c, (1.0, 0.0, 0.0), re_star)
    t = np.linspace(max(-1.0, shelter_t), 1.0, 400001)
    w = np.sqrt(1.0 - t * t)
    z = y_c + a * t - virtual
    u = np.where(z > flow.y0, np.log(np.maximum(z, 1e-300) / flow.y0) / opts.kappa, 0.0) * u_star
    share = np.trapezoid(w, t) / (math.pi / 2.0)
    u2 = np.trapezoid(u * u * w, t) / np.trapezoid(w, t)
    cd, _ = flow.coefficients(math.sqrt(u2) / u_star * re_star, 0.0)
    drag = 0.5 * opts.rho_f * float(cd) * math.pi * a * a * share * u2
    assert fx == pytest.approx(drag, rel=1e-6)
    assert fy == 0.0 and fz == 0.0  # a sphere: no lift in the shared core


def test_a_grain_wholly_in_the_shelter_feels_no_flow():
    flow = GrainFlow(1e-3, 1.0, "continuous", shelter_level=5e-3)
    assert flow.forces_3d(0.05, 2e-3, (1.0, 0.0, 0.0), 10.0) == (0.0, 0.0, 0.0)


# ------------------------------------------------------------------------------------------------ the scene
def test_the_scene_of_a_grain_in_place(pocket):
    """The grain keeps its deposited pose (lifted by nothing: it touches without overlap), its neighbours are the
    three base spheres, owned by their grains, and the statistics' pivot is the regular pocket's."""
    path, geo = pocket
    sp = prepare(natural_spec({"bed": path, "grain": 3, "shelter": "none"}), 1e-3, 41, 1e-3, 0.25)
    r = geo["r"]
    assert sp.scale == pytest.approx(1e-3 / r)
    assert sorted(sp.owners.tolist()) == [0, 1, 2] and np.allclose(sp.radii, 1e-3)
    assert sp.lift == pytest.approx(0.0, abs=1e-15)
    c = np.array(sp.centre)
    assert np.allclose(np.linalg.norm(sp.centres - c, axis=1), 2e-3, rtol=1e-12)  # touching all three
    assert sp.row["pivot_angle_deg"] == pytest.approx(math.degrees(math.atan(1 / (2 * math.sqrt(2)))), abs=1e-6)
    assert len(sp.pivot_points) == 2 and all(p[0] > c[0] for p in sp.pivot_points)  # the downstream pair


def test_an_overlapping_grain_is_lifted_clear(tmp_path):
    path, _ = pocket_bed(tmp_path, drop=0.01)
    sp = prepare(natural_spec({"bed": path, "grain": 3}), 1e-3, 41, 1e-3, 0.25)
    c = np.array(sp.centre)
    assert sp.lift > 0.0
    assert np.linalg.norm(sp.centres - c, axis=1).min() == pytest.approx(2e-3, rel=1e-12)  # touching, no overlap


def test_a_neighbour_overlapping_from_the_side_does_not_lift_the_grain(tmp_path):
    """An overlap whose normal is horizontal (a neighbour beside the grain, 1e-3 r into it) is not cleared by
    lifting: that would need a lift of sqrt((2r)^2 - (2 - 1e-3)^2 r^2) = 0.045 r and, for a clump member nested
    between two of its neighbour's, up to a whole a, out of the pocket. The grain keeps its pose; with an
    overlap from above as well, the lift is the one that clears that."""
    path, _ = pocket_bed(tmp_path / "side", side=1e-3)
    sp = prepare(natural_spec({"bed": path, "grain": 3}), 1e-3, 41, 1e-3, 0.25)
    assert sp.lift == pytest.approx(0.0, abs=1e-15)
    path, _ = pocket_bed(tmp_path / "both", side=1e-3, drop=0.01)
    sp = prepare(natural_spec({"bed": path, "grain": 3}), 1e-3, 41, 1e-3, 0.25)
    c = np.array(sp.centre)
    base = np.linalg.norm(sp.centres[:3] - c, axis=1)  # the three spheres below it (the scene's first three)
    assert base.min() == pytest.approx(2e-3, rel=1e-12)  # touching, no overlap


@pytest.mark.parametrize("datum", ["mean", "displacement", "crest"])
def test_the_datum_is_the_profiles_virtual_level(pocket, datum):
    """The scene puts the chosen datum at the profile's virtual level: the velocity over the grain is that of the
    continuous profile with the grain's lowest point d* = scale x (its height above the datum) over it."""
    import json
    import os

    path, geo = pocket
    model = ModelOptions()
    a = 1e-3
    spec = CaseSpec(1.0, 0.0, 10.0, model=model, natural={"bed": path, "grain": 3, "datum": datum, "shelter": "none"})
    flow, props, _, sp, re_flow = checked(spec)
    with open(os.path.join(os.path.dirname(path), "stats.json")) as fh:
        level = json.load(fh)["datums_m"][datum]
    y_low = geo["centres"][3][1] - geo["r"]  # the deposited sphere's lowest point [m, bed]
    d_star = sp.scale * (y_low - level)
    expect = mean_velocity_ratio_continuous(re_flow, d_star, 2 * a, 2 * a, flow.y0, model.kappa, n=model.quadrature_nodes)
    assert flow.velocity_ratio_3d(sp.deposited_centre[1], 0.0, re_flow) == pytest.approx(expect, rel=1e-12)
    assert sp.datum_y == pytest.approx(a * (1 - 2 * model.xi))


def test_the_interfacial_sublayer_is_linear_from_the_crest_to_the_trough(pocket):
    """sublayer: linear puts the trough at the mean surface less 2 roughnesses and the crest at the crest datum
    (both in the scene's frame); the flow's profile is the continuous one above the crest, linear below it to
    zero at the trough (the doctest of GrainFlow.profile_velocity_plus checks the shape); the pocket's balance
    falls, since the band between the trough and the profile's start now moves."""
    import json
    import os

    from analytic.pocket import rolling_threshold
    from yade_scripts.natural.inplace import TROUGH_SIGMAS

    path, _ = pocket
    with open(os.path.join(os.path.dirname(path), "stats.json")) as fh:
        st = json.load(fh)
    tau = {}
    for sub in ("none", "linear"):
        spec = CaseSpec(1.0, 0.0, 1000.0, natural={"bed": path, "grain": 3, "sublayer": sub})
        flow, _, _, sp, re_flow = checked(spec)
        tau[sub] = rolling_threshold(flow, re_flow, sp.deposited_centre, sp.axis, sp.pivot_points)["tau_star_c"]
        if sub == "none":
            assert sp.sublayer is None and flow.sublayer is None
            continue
        trough = st["y_floor_top_m"] + (st["mean_surface_over_d50"] - TROUGH_SIGMAS * st["roughness_over_d50"]) * D50
        to_scene = sp.scale  # the scene's y = scale (y_bed - datum) + the virtual level
        assert sp.sublayer[0] == pytest.approx(to_scene * (trough - st["datums_m"]["displacement"]) + sp.datum_y,
                                               rel=1e-12)
        assert sp.sublayer[1] == pytest.approx(to_scene * (st["datums_m"]["crest"] - st["datums_m"]["displacement"])
                                               + sp.datum_y, rel=1e-12)
        ys = np.linspace(sp.sublayer[0], sp.sublayer[1], 5)
        u = flow.profile_velocity_plus(ys, re_flow)
        assert u[0] == 0.0 and np.allclose(np.diff(u), u[-1] / 4, rtol=1e-9)
        above = flow.profile_velocity_plus(np.array([sp.sublayer[1] + 1e-4]), re_flow)[0]
        plain = GrainFlow(flow.a, 1.0, "continuous", flow.options, shelter_level=-math.inf)
        assert above == pytest.approx(plain.profile_velocity_plus(np.array([sp.sublayer[1] + 1e-4]), re_flow)[0])
    assert tau["linear"] < tau["none"]


def test_the_roughness_sets_y0_and_the_bed_re_star_is_on_d50(pocket):
    """ks = 2 D84 (here D84 = D50 = d) -> y0 = ks / 29.0 (the continuous profile's tie); Re* of the flow is the
    case's times d / D50; ks on the surface roughness instead: the bed's standard deviation of its top."""
    from analytic.profile import equivalent_sand_roughness_plus

    path, _ = pocket
    flow, _, _, sp, re_flow = checked(CaseSpec(1.0, 0.0, 7.0, natural={"bed": path, "grain": 3}))
    k = equivalent_sand_roughness_plus(1.0)
    assert flow.y0 == pytest.approx(2.0 * 2e-3 / k, rel=1e-12)  # scale 1e-3 / 1e-3: engine units = bed units
    assert re_flow == pytest.approx(7.0)  # the grain's d is the bed's D50
    data = load_bed_data(path)
    flow2, *_ = checked(CaseSpec(1.0, 0.0, 7.0, natural={"bed": path, "grain": 3, "ks_basis": "roughness",
                                                         "ks_factor": 3.0}))
    assert flow2.y0 == pytest.approx(3.0 * data["stats"]["roughness_over_d50"] * D50 * 1e-3 / 1e-3 / k, rel=1e-12)


@pytest.mark.parametrize("datum", ["displacement", "mean"])
@pytest.mark.parametrize("re_star", [1.0, 10.0, 1000.0])
def test_no_shelter_is_never_more_stable_than_the_exposed_part(pocket, datum, re_star):
    """The whole outline in the flow (shelter: none) adds force to the exposed part, never takes it away: its
    pocket balance is at most the sheltered one. (With the mean of u, squared, the part of the outline below
    the profile's start diluted the mean and the squared mean fell below the exposed part's share of it: at
    Re* = 10 the unsheltered grain of this pocket was the more stable one.)"""
    from analytic.pocket import rolling_threshold

    path, _ = pocket
    tau = {}
    for shelter in ("exposed", "none"):
        flow, _, _, sp, re_flow = checked(CaseSpec(1.0, 0.0, re_star, natural={"bed": path, "grain": 3,
                                                                             "datum": datum, "shelter": shelter}))
        assert flow.exposed_average == "square" and flow.shelter_level is not None
        tau[shelter] = rolling_threshold(flow, re_flow, sp.deposited_centre, sp.axis, sp.pivot_points)["tau_star_c"]
    assert 0.0 < tau["none"] <= tau["exposed"] * (1.0 + 1e-12)


def test_the_shelter_level_leaves_the_measured_exposed_fraction(pocket):
    path, _ = pocket
    flow, _, _, sp, re_flow = checked(CaseSpec(1.0, 0.0, 10.0, natural={"bed": path, "grain": 3}))
    _, phi = flow.exposed_ratio_3d(sp.deposited_centre[1], 0.0, re_flow)
    assert phi == pytest.approx(sp.row["exposed_fraction_displacement"], abs=1e-12)
    assert 0.0 < phi < 1.0


# ------------------------------------------------------------------------------------------------ the pick
def test_the_pick_order_is_a_spread_permutation():
    rng = np.random.default_rng(5)
    rows = [{"grain": 10 + k, "x": rng.uniform(0, 1), "z": rng.uniform(0, 1), "protrusion_mean_over_d": rng.normal()}
            for k in range(200)]
    order = pick_order(rows, (1.0, 1.0))
    assert sorted(order) == [r["grain"] for r in rows] and order == pick_order(rows, (1.0, 1.0))
    prot = {r["grain"]: r["protrusion_mean_over_d"] for r in rows}
    median = np.median(list(prot.values()))
    first = order[:20]
    high = sum(prot[g] > median for g in first)
    assert 7 <= high <= 13  # the first 20 picks take both halves of the exposure distribution
    xs = [next(r["x"] for r in rows if r["grain"] == g) for g in first]
    assert 7 <= sum(x > 0.5 for x in xs) <= 13  # and both halves of the box


# ------------------------------------------------------------------------------------------------ refusals
@pytest.mark.parametrize("change, words", [
    ({"datum": "top"}, ["datum = 'top'", "'displacement', 'mean', 'crest'"]),
    ({"ks_factor": 0}, ["ks_factor = 0", "(0, 100]"]),
    ({"reach": 1}, ["reach = 1", "[2, 10]"]),
    ({"shelter": "wake"}, ["shelter = 'wake'"]),
    ({"pick": 5, "grain": None}, ["natural.pick = 5", "only 1 surface grains"]),
    ({"grain": 0}, ["natural.grain = 0 is not a surface grain"]),
    ({"pick": 0}, ["exactly one of 'grain'", "'pick'"]),
    ({"colour": 1}, ["unknown natural option(s) ['colour']"]),
    ({"bed_hash": "xyz"}, ["natural.bed_hash", "8 hex digits"]),
    ({"bed_hash": "00000000"}, ["natural.bed_hash = 00000000", "made from other inputs"]),
])
def test_a_bad_natural_field_is_refused_in_one_line(pocket, change, words):
    path, _ = pocket
    nat = {"bed": path, "grain": 3, **change}
    nat = {k: v for k, v in nat.items() if v is not None}
    with pytest.raises(NaturalError) as exc:
        checked(CaseSpec(1.0, 0.0, 1.0, natural=nat))
    msg = str(exc.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


@pytest.mark.parametrize("kwargs, words", [
    ({"f": 0.7}, ["f = 0.7 differs from the bed's f = 1"]),
    ({"alpha_deg": 10.0, "f": 0.7}, ["alpha_deg cannot be used with natural"]),
    ({"yaw_deg": 20.0}, ["yaw_deg cannot be used with natural"]),
    ({"random_bed": {"seed": 1}}, ["random_bed cannot be used with natural"]),
    ({"dem": DemSettings(motion="planar")}, ["motion = 'planar'"]),
])
def test_a_natural_case_keeps_its_own_pose_and_shape(pocket, kwargs, words):
    path, _ = pocket
    kw = {"f": 1.0, "alpha_deg": 0.0, **kwargs}
    f, alpha = kw.pop("f"), kw.pop("alpha_deg")
    with pytest.raises((SettingsError, NaturalError)) as exc:
        checked(CaseSpec(f, alpha, 1.0, natural={"bed": path, "grain": 3}, **kw))
    for w in words:
        assert w in str(exc.value), str(exc.value)


def test_a_bed_without_its_statistics_is_refused(tmp_path):
    path, _ = pocket_bed(tmp_path)
    (tmp_path / "stats.json").unlink()
    with pytest.raises(NaturalError, match="stats.json is missing"):
        checked(CaseSpec(1.0, 0.0, 1.0, natural={"bed": path, "grain": 3}))


# ------------------------------------------------------------------------------------------------ YADE
@pytest.mark.yade
@pytest.mark.skipif(not HAS_YADE, reason="YADE is not installed (make deps installs it)")
@pytest.mark.parametrize("re_star", [10.0])
def test_a_sphere_in_a_regular_pocket_passes_at_its_analytic_balance(pocket, tmp_path, re_star):
    """The sphere on three of its size rolls over the downstream pair at the pivot-angle moment balance of that
    pocket (analytic.pocket.rolling_threshold, the same drag and lift), within 2 rel_tol, and its record says so:
    the pocket the DEM read is the one the statistics measured, the threshold on D50 is the threshold."""
    path, _ = pocket
    rel = 2e-3
    code = (f"[CaseSpec(1.0, 0.0, {re_star}, dem=DemSettings(rel_tol={rel}, progress_every=0), "
            f"natural={{'bed': {path!r}, 'grain': 3, 'shelter': 'exposed'}})]")
    (rec,) = run_specs(code, tmp_path, "pocket.json")
    assert rec["status"] == "ok", rec["reason"]
    assert rec["bed_kind"] == "natural" and rec["mode"] == "R"
    nat = rec["natural"]
    pocket_tau = rec["analytic_pocket"]["tau_star_c"]
    measured = nat["analytic_measured_pocket"]
    assert rec["pocket"]["pivot_angle_deg"] == pytest.approx(19.4712, abs=0.05)
    assert measured["pivot_angle_deg"] == pytest.approx(19.4712, abs=1e-3)
    assert rec["tau_star_c"] == pytest.approx(pocket_tau, rel=2 * rel)
    assert rec["tau_star_c"] == pytest.approx(measured["tau_star_c"], rel=2 * rel)
    assert nat["tau_star_c_d50"] == pytest.approx(rec["tau_star_c"], rel=1e-12)
    assert nat["lift_over_a"] == 0.0 and rec["settled"]["moved_from_deposit_over_a"] < 1e-3
