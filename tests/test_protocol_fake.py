"""The deciders on the fake engine: bisection, trapped moves, the mode rule, the statuses, checkpoints.

The fake engine (yade_scripts/engine/fake.py) is a toy with a known answer behind the same engine
interface as YADE: the grain moves along x against a resistance landscape, under the real flow force
of the analytic package at its height. Its quasi-static threshold is the landscape's largest
resistance, so every number below is checked against a value known in closed form. No YADE.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from yade_scripts.engine.case import AnalyticReference, CaseRun, CaseSpec, check, run
from yade_scripts.engine.fake import ROLLING, TRAPPED, FakeEngine, FakeLandscape, Segment, in_load_units
from yade_scripts.engine.modes import MODE_DOMINANCE, classify_mode
from yade_scripts.engine.protocols import Ramp, Trial, _grid, _rate
from yade_scripts.engine.settings import DemSettings

SPHERE = CaseSpec(1.0, 0.0, 1.0)
SCALE = AnalyticReference.of(SPHERE).scale  # the analytic minimum of the sphere at Re* = 1
REL_TOL = DemSettings().rel_tol


def fake_run(landscape, spec=SPHERE, **spec_fields):
    """Run a case on the fake engine whose landscape is given in units of the case's analytic minimum."""
    spec = dataclasses.replace(spec, **spec_fields)
    flow, _, _ = check(spec)
    scaled = in_load_units(landscape, flow, spec.re_star, AnalyticReference.of(spec).scale)
    return run(spec, log=lambda s: None, engine=FakeEngine(scaled))


@pytest.mark.parametrize("bracket", [None, (0.2, 0.2 * 1.001), (5.0, 5.0 * 1.001)])
def test_the_bisection_finds_the_trapped_threshold_whatever_its_first_bracket(bracket):
    """TRAPPED's quasi-static threshold is exactly 1.5: brackets 25 times apart find it within rel_tol
    (plus 2e-4, the momentum the toy keeps from its first move: measured +1.6e-4)."""
    first = None if bracket is None else tuple(b * SCALE for b in bracket)
    r = fake_run(TRAPPED, first_bracket=first)
    assert r["status"] == "ok"
    assert r["tau_star_c"] / SCALE == pytest.approx(1.5, rel=REL_TOL + 2e-4)
    assert r["mode"] == "S"  # both contacts at the Coulomb limit over the whole onset
    assert r["tau_star_hi"] / r["tau_star_lo"] - 1.0 <= REL_TOL


@pytest.mark.parametrize("bracket", [None, (0.2, 0.2 * 1.001), (5.0, 5.0 * 1.001)])
def test_the_geometric_ramp_finds_the_same_threshold_whatever_its_first_bracket(bracket):
    """ramp_shape geometric: the rate of the linear ramp up to the scale, then the same relative rate; the
    trials still share one history, so TRAPPED's 1.5 is found from brackets 25 times apart (the same tolerance
    as the linear ramp's test)."""
    first = None if bracket is None else tuple(b * SCALE for b in bracket)
    r = fake_run(TRAPPED, first_bracket=first, dem=DemSettings(ramp_shape="geometric"))
    assert r["status"] == "ok" and r["mode"] == "S"
    assert r["tau_star_c"] / SCALE == pytest.approx(1.5, rel=REL_TOL + 2e-4)


def test_the_geometric_ramp_reaches_a_high_threshold_and_the_cap_in_fewer_steps():
    """A resistance 12 times the first guess is found within rel_tol by both ramps; one of 30, above the cap of
    20 guesses, is none for both, and the geometric ramp gets there in 1 + ln 20 = 4.0 ramp_times instead of 20
    (measured on the toy: 0.31 of the linear ramp's steps to the cap, 0.26 of its open ramp to 12)."""
    dem = DemSettings(tau_cap_factor=20.0)
    runs = {}
    for height in (12.0, 30.0):
        land = FakeLandscape(segments=(Segment(0.0, 0.3, height),), y_over_a=3.0)
        runs[height] = [fake_run(land, dem=dataclasses.replace(dem, ramp_shape=s)) for s in ("linear", "geometric")]
    for r in runs[12.0]:
        assert r["status"] == "ok"
        assert r["tau_star_c"] / SCALE == pytest.approx(12.0, rel=REL_TOL + 2e-4)
    open_ramps = [max(t["steps"] for t in r["trials"]) for r in runs[12.0]]
    assert open_ramps[1] < 0.35 * open_ramps[0]
    lin, geo = runs[30.0]
    assert lin["status"] == geo["status"] == "none"
    assert geo["steps"] < 0.35 * lin["steps"]


def test_a_move_into_a_new_rest_is_not_motion():
    """Held at 1.2 (past the pocket's 1.1, below the ramp's top 1.5) the toy slides into a new rest where
    the resistance equals its load: the trial ends at rest, a trapped move, far from where it started."""
    r = fake_run(TRAPPED, kind="hold", hold_tau=1.2 * SCALE)
    hold = r["hold"]
    assert hold["outcome"] == "rest" and hold["trapped"]
    assert hold["moved"] > DemSettings().trap_distance
    # where the ramp's resistance 0.9 + 0.6 (x - 0.02) / 0.48 equals 1.2: x = 0.26 a (momentum carries it a bit on)
    assert 0.26 <= r["final"]["x_over_a"] - r["settled"]["x_over_a"] <= 0.30
    r = fake_run(TRAPPED)
    resting = [t for t in r["trials"] if t["outcome"] == "rest" and 1.1 * SCALE < t["tau_star"] < 1.5 * SCALE]
    assert resting and all(t["trapped"] for t in resting)


def test_a_rolling_grain_passes_at_its_pocket_resistance():
    r = fake_run(ROLLING)
    assert r["status"] == "ok" and r["mode"] == "R"
    assert r["tau_star_c"] / SCALE == pytest.approx(1.3, rel=REL_TOL)
    assert r["n_trapped"] == 0


def test_the_chunked_load_gives_the_threshold_of_the_load_every_step():
    shallow = FakeLandscape(segments=(Segment(0.0, 0.01, 1.3, None, (False, False), (True, False)),), y_over_a=3.0)
    exact = fake_run(shallow, dem=DemSettings(chunk_time=0.0, ramp_time=1.0))
    chunked = fake_run(shallow, dem=DemSettings(ramp_time=1.0))
    assert chunked["chunks"] < chunked["steps"] / 5 and exact["chunks"] == exact["steps"]
    assert chunked["tau_star_c"] == pytest.approx(exact["tau_star_c"], rel=REL_TOL)


def test_noise_moves_the_threshold_within_its_amplitude():
    for seed in (1, 2, 3):
        noisy = dataclasses.replace(TRAPPED, noise=0.02, seed=seed)
        r = fake_run(noisy)
        assert 1.5 * (1 - 0.02 - REL_TOL) <= r["tau_star_c"] / SCALE <= 1.5 * (1 + 0.02 + REL_TOL)


@pytest.mark.parametrize("b, d, mode", [((False, False), (True, False), "R"), ((True, True), (True, True), "S"),
                                        ((False, False), (True, True), "SC")])
def test_the_mode_of_a_toy_whose_contacts_say_one_thing(b, d, mode):
    land = FakeLandscape(segments=(Segment(0.0, 0.3, 1.3, None, b, d),), y_over_a=3.0)
    assert fake_run(land)["mode"] == mode


def test_half_rolling_half_sliding_is_mixed():
    land = FakeLandscape(segments=(Segment(0.0, 0.05, 1.3, None, (False, False), (True, False)),
                                   Segment(0.05, 0.3, 1.3, None, (False, False), (True, True))), y_over_a=3.0)
    r = fake_run(land)
    shares = r["labelled_path_over_a"]
    assert shares["R"] == pytest.approx(shares["SC"], rel=0.25)
    assert r["mode"] == "M"


def test_the_mode_rule_at_its_threshold():
    d = MODE_DOMINANCE
    assert classify_mode({"R": d + 0.01, "SC": 1 - d - 0.01, "S": 0.0}) == "R"
    assert classify_mode({"R": d - 0.01, "SC": 1 - d + 0.01, "S": 0.0}) == "M"
    assert classify_mode({"S": d, "SC": 1 - d, "R": 0.0}) == "S"  # exactly the dominance share names it
    assert classify_mode({"R": 0.0, "S": 0.0, "SC": 0.0, "other": 1.0}) == "M"  # nothing labelled


def test_a_threshold_above_the_cap_is_none():
    r = fake_run(FakeLandscape(segments=(Segment(0.0, 0.3, 4.0),), y_over_a=3.0))
    cap = AnalyticReference.of(SPHERE).cap(DemSettings())
    assert r["status"] == "none" and r["tau_star_c"] is None
    assert f"{cap:.4g}" in r["reason"]


def test_a_grain_that_passes_at_any_load_has_no_pocket_and_fails():
    r = fake_run(FakeLandscape(segments=(Segment(0.0, 0.3, 1e-3),), y_over_a=3.0))
    assert r["status"] == "failed" and "no pocket" in r["reason"]


@pytest.mark.parametrize("injection, kind", [({"nan_at": 0.05}, "nan"), ({"throw_at": 0.05}, "thrown_off")])
def test_a_blow_up_is_unstable_at_the_step_it_happens(injection, kind):
    r = fake_run(dataclasses.replace(ROLLING, **injection))
    assert r["status"] == "unstable" and r["failure"]["kind"] == kind
    assert r["tau_star_c"] is None


def test_an_error_inside_the_engine_is_failed_with_its_traceback():
    r = fake_run(dataclasses.replace(ROLLING, crash_at_step=3000))
    assert r["status"] == "failed" and "fake engine crashed" in r["reason"] and "Traceback" in r["traceback"]


def test_a_yawed_grain_that_never_rests_cannot_rest():
    spec = CaseSpec(0.5, 0.0, 1.0, yaw_deg=40.0)
    r = fake_run(dataclasses.replace(ROLLING, tilt=3.0), spec=spec)  # 3 W: more than any resistance
    assert r["status"] == "cannot-rest" and r["tau_star_c"] is None


def test_a_grain_that_settles_at_another_inclination_is_rotated():
    spec = CaseSpec(0.7, 25.0, 1.0)
    r = fake_run(dataclasses.replace(ROLLING, settled_inclination_deg=10.0), spec=spec)
    assert r["status"] == "rotated" and r["settled_alpha_deg"] == pytest.approx(10.0)
    assert r["tau_star_c"] is not None and "settled at 10.0 deg" in r["reason"]


def test_failed_and_unstable_are_never_rewritten_into_cannot_rest():
    """f = 0.25 at 35 deg cannot rest on both cylinders (the analytic model): a numerical failure there
    stays a numerical failure, with the analytic model's word in the reason."""
    spec = CaseSpec(0.25, 35.0, 1.0)
    assert not AnalyticReference.of(spec).rests
    r = fake_run(dataclasses.replace(ROLLING, crash_at_step=10), spec=spec)
    assert r["status"] == "failed" and "cannot rest" in r["reason"]


def test_a_trial_from_a_checkpoint_is_the_trial_from_rest():
    """The open ramp's checkpoints change the cost of a trial, not its steps: the same outcome, the same
    step count from the rest state and the same end state, bit for bit."""
    landscape = in_load_units(TRAPPED, check(SPHERE)[0], 1.0, SCALE)
    case = CaseRun(SPHERE, lambda s: None, engine=FakeEngine(landscape))
    case.prepare()
    dr, dem = case.driver, SPHERE.dem
    case.engine.save("rest")
    ramp = Ramp(dr, case.flow, dem, SCALE, 3 * SCALE, case.history)
    ramp.extend(2.0 * SCALE)
    assert len(ramp.checkpoints) > 3
    for tau in (1.05 * SCALE, 1.3 * SCALE, 1.49 * SCALE):
        outcome, info = ramp.trial(tau)
        end = (case.engine.x, case.engine.v)
        case.engine.restore("rest")
        dr.restart()
        fresh = Trial(dr, case.flow, dem, tau, _rate(dr, dem.ramp_time, SCALE), _grid(dr), dem.trial_time)
        assert fresh.run(dr, case.flow, dem) == outcome
        assert (case.engine.x, case.engine.v) == end
        assert fresh.s * dr.dt / dr.t_g == pytest.approx(info["sim_time_tg"], abs=1e-12)
        assert info["steps"] < fresh.steps_run  # the checkpoint saved steps


def test_the_fake_runs_the_protocol_without_yade():
    import sys

    fake_run(ROLLING)
    assert "yade" not in sys.modules
    assert math.isfinite(SCALE)
