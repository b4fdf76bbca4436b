"""Loading protocols: a trial, the path-independent threshold by bisection, and the paper's staircase.

Engine-neutral: every protocol drives a :class:`~.driver.Driver` (any engine behind it).

**A trial** of tau* (:class:`Trial`): from the saved, settled rest state (the grain at rest under
gravity alone, its locked-in shear removed), the load rises at the case's one rate, ``scale`` (the
analytic minimum) per ``ramp_time`` sqrt(a/g), up to tau*, and is then held. The rate is the same
for every trial of a case, and the load is updated on one fixed time grid (every
:data:`RAMP_GRID` sqrt(a/g) from the rest state), so two trials share their whole history until the
lower load stops rising. The trial ends

- ``passed`` when the grain's centre is past its downstream neighbour (on the row the downstream
  cylinder's axis: beyond the crest, where drag and weight both drive it on into the next pocket),
- ``rest`` when, once the load is held, the grain has moved less than 1e-5 a over ``rest_window``
  sqrt(a/g) at a speed below ``rest_speed`` sqrt(g a); a rest farther than ``trap_distance`` from
  the start is a *trapped move* (the paper's Fig. 8): not motion,
- ``timeout`` after ``trial_time`` sqrt(a/g): still moving, counted with the loads that move it.

Why a ramp at one rate: a load applied at once (or ramped in a time of its own) overshoots, and a
grain that is trapped on its way gains momentum in its first move that depends on the load's
history; its outcome then alternates between rest and passage over a band of loads a few per cent
wide (measured: f = 0.5 at 0 deg, Re* = 1). With one slow rate (5 sqrt(a/g) to the scale, slow
against the grain's response, sqrt(a/g)) every trial repeats the same quasi-static history up to its
load, and the outcome is monotone in the load. ``ramp_shape: geometric`` keeps that rate up to the scale and
then the same relative rate (the load grows by itself per ``ramp_time``): a grain whose threshold is many
times the scale (a sheltered grain of a natural bed) is reached in ``ramp_time (1 + ln(tau / scale))``
instead of ``ramp_time tau / scale``, and the load still changes by the same fraction per sqrt(a/g).

**The threshold** (``protocol: bisection``) is the smallest load whose trial does not end at rest.
Every trial is defined from the same saved state, so its outcome depends on its load alone, not on
the loads tried before it: the bisection converges to one number whatever its first bracket (tested
on the fake engine and on YADE). The shared history is computed once: one *open* ramp from the rest
state rises (with checkpoints every :data:`CHECKPOINT_EVERY` grid intervals) as far as a trial needs
it or until the grain passes; a trial restores the last checkpoint below its load and goes on from
there, which gives the same steps as a trial from the rest state (tested), at a fraction of the cost.
The first two trials bracket the analytic value (the rolling threshold where the grain can roll,
else the analytic minimum) by (1 -/+ ``bracket_rel``). If both rest, the open ramp goes on until the
grain passes: the load it passes at is an upper bound (a trial held at that load has the same
history, so it passes the same way). If both pass, loads shrink in relative steps of
``bracket_growth``, doubled each time, until one rests. Then bisection in the geometric mean until
tau_hi / tau_lo - 1 <= ``rel_tol``; tau*_c = sqrt(tau_lo tau_hi). The mode is that of the onset of
motion of the passing trial at tau_hi (:data:`.modes.MODE_RULE`). A grain that does not pass at the
cap (``tau_cap_factor`` analytic minima, or the sphere's threshold if larger) is ``none``; one that
does not rest even at 1/64 of the first guess is ``failed`` (it has no pocket to rest in).

**The paper's staircase** (``protocol: staircase``, Section 4 of the paper): the load raised in
relative steps of ``staircase_rel_step``, each held ``staircase_hold`` sqrt(a/g) from where the last
one left the grain, until it passes; tau*_c is the geometric mean of the last two loads. A trapped
grain starts each step from its new pocket: the answer depends on the path (kept for comparison).
"""

from __future__ import annotations

import copy
import math
import time

from .modes import LABELS, classify_mode, label_contacts

__all__ = ["History", "Trial", "hold", "Ramp", "bisection", "staircase", "finish", "move_distance", "REST_SHIFT",
           "FLOOR_DIVISOR", "RAMP_GRID", "CHECKPOINT_EVERY"]

#: A held grain is at rest when it also moved less than this fraction of a over a rest window.
REST_SHIFT = 1e-5
#: The bisection gives up (status failed) when the grain passes even at first guess / FLOOR_DIVISOR.
FLOOR_DIVISOR = 64.0
#: The ramp's load is updated every RAMP_GRID sqrt(a/g) (a fixed grid from the rest state).
RAMP_GRID = 0.2
#: The open ramp keeps a checkpoint every this many grid intervals.
CHECKPOINT_EVERY = 10


class History:
    """Every trial of a case: their outcomes, trapped moves, timeouts and energy balances."""

    def __init__(self):
        self.trials = []
        self.n_trapped = 0
        self.n_timeouts = 0
        self.energy_holds = []
        self.checkpoints = 0


class Trial:
    """One trial's progress: the load rising on the fixed grid while the grain is still, then held at tau.

    The schedule: at every grid start the load rises by ``rate`` x grid (at most to tau) if the grain is
    still (its speed below :func:`still_speed`), and stays where it is while the grain moves: the load
    never changes during a move, so the moves of every trial that shares the history are the same.
    Resumable: :meth:`copy` is what a checkpoint keeps, and :meth:`run` goes on from wherever the
    progress stands (the engine's state restored to match). ``rate = 0``: the load at once.
    """

    def __init__(self, driver, flow, dem, tau_star, rate, grid, max_time, stop_at_rest=True):
        self.tau = float(tau_star)
        self.rate = float(rate)
        self.grid = int(grid)
        self.load = 0.0 if self.rate > 0.0 else self.tau  # the load of the current grid interval
        # ramp_shape geometric: above the scale (rate = scale x rel) the load grows by itself per ramp_time
        self.rel = (driver.dt / (dem.ramp_time * driver.t_g)
                    if self.rate > 0.0 and dem.ramp_shape == "geometric" and dem.ramp_time > 0.0 else 0.0)
        self.v_still = still_speed(dem, driver.a, flow.options.g)
        self.stop_at_rest = stop_at_rest
        self.s = 0  # steps since the rest state
        self.n_max = max(1, int(round(max_time * driver.t_g / driver.dt)))
        st = driver.engine.state()
        self.start = driver.pose(st)
        self.last = self.start
        self.speed = driver.speed(st)
        self.path = {"R": 0.0, "S": 0.0, "SC": 0.0, "other": 0.0}
        self.travelled = 0.0
        self.runs = []  # [label, x_start / a, x_end / a, path / a]: the contact history, run-length coded
        self.rest_t = self.rest_pos = None
        self.moved_at_load = None  # the load at which the grain first moved
        self.still_load = 0.0  # the last load at which the grain was still before a rise
        self.frozen = 0  # grid intervals in which the load stayed because the grain moved
        self.frozen_now = False
        self.stops = 0  # moves that ended with the grain still again (trapped moves on the rising load)
        self.moves = 0  # moves after the first whose onset was labelled
        self.outcome = None
        self.steps_run = 0

    def copy(self, tau=None):
        """A copy of this progress (for a checkpoint), optionally with another plateau load."""
        out = copy.copy(self)
        out.path = dict(self.path)
        out.runs = [list(r) for r in self.runs]
        if tau is not None:
            out.tau = float(tau)
        out.steps_run = 0
        return out

    @property
    def rising(self) -> bool:
        return self.load < self.tau

    def load_now(self):
        return self.load

    def run(self, driver, flow, dem, load_stop=None, on_grid=None):
        """Advance until the trial ends (returns its outcome) or, on a rising load, until the load of the
        next grid interval would exceed ``load_stop`` (returns None).

        ``on_grid(self)`` is called at every grid start while the load rises (the open ramp's checkpoints).
        """
        a = driver.a
        v_rest = dem.rest_speed * math.sqrt(flow.options.g * a)
        window = dem.rest_window * driver.t_g
        onset = dem.mode_window * a
        check = max(1, dem.check_every)
        crest_rule = dem.passage == "crest"
        bed = driver.bed
        g = self.grid
        st = driver.engine.state()
        eng = driver.engine
        while self.s < self.n_max:
            s = self.s
            rising = self.rising
            if rising:
                if s % g == 0:
                    if load_stop is not None and self.load > load_stop:
                        return None
                    if on_grid is not None:
                        on_grid(self)
                    if self.speed < self.v_still:  # still: the load rises; moving: it stays
                        if self.frozen_now:  # a move ended at rest: a trapped move
                            self.stops += 1
                            self.frozen_now = False
                        self.still_load = self.load  # the last load at which the grain was still
                        self.load = min(self.tau, self.load + max(self.rate, self.load * self.rel) * g)
                    else:
                        self.frozen += 1
                        self.frozen_now = True
                        if self.moved_at_load is None:
                            self.moved_at_load = self.load
                n = g - s % g
            else:
                n = self.n_max - s
            tau_now = self.load
            u = flow.u_star_of(tau_now) if tau_now > 0 else 0.0
            opening = self.travelled < onset
            if opening:
                n = min(n, check)  # the onset's contacts are sampled at least every check_every steps
            st, k = driver.chunk(u, n, onset=opening, st=st)
            self.s += k
            self.steps_run += k
            pos = driver.pose(st)
            if opening:  # label the onset of motion only, see MODE_RULE
                dl = driver.path(self.last, pos)
                if dl > 0.0:
                    contacts = driver.contact_states()
                    lab = label_contacts(contacts[0], contacts[1]) or "other"
                    self.path[lab] += dl
                    self.travelled += dl
                    if self.runs and self.runs[-1][0] == lab:
                        self.runs[-1][2] = pos[0] / a
                        self.runs[-1][3] += dl / a
                    else:
                        self.runs.append([lab, self.last[0] / a, pos[0] / a, dl / a])
            self.last = pos
            was_still = self.speed < self.v_still
            self.speed = driver.speed(st)
            if was_still and self.speed >= self.v_still and self.travelled >= onset:
                self.travelled = 0.0  # a new move starts (after a trapped rest): its onset is labelled too
                self.moves += 1
            if pos[0] > bed.x_pass and (crest_rule or pos[0] > bed.x_pass + bed.radius
                                        or driver.contact_states()[2][0]):
                self.outcome = "passed"
                return self.outcome
            if self.stop_at_rest and not self.rising:
                if self.speed < v_rest:
                    now = eng.time
                    if self.rest_t is None:
                        self.rest_t, self.rest_pos = now, pos
                    elif now - self.rest_t >= window:
                        if driver.path(self.rest_pos, pos) < REST_SHIFT * a:
                            self.outcome = "rest"
                            return self.outcome
                        self.rest_t, self.rest_pos = now, pos
                else:
                    self.rest_t = None
            driver.progress(pos)
        self.outcome = "timeout"
        return self.outcome

    def info(self, driver, dem, wall_s, energy=None):
        moved = driver.path(self.start, self.last) / driver.a
        return {
            "energy": energy,
            "tau_star": self.tau,
            "outcome": self.outcome,
            "trapped": self.outcome == "rest" and moved > dem.trap_distance,
            "moved": moved,
            "sim_time_tg": self.s * driver.dt / driver.t_g,
            "moved_at_load": self.moved_at_load,
            "still_load": self.still_load,
            "frozen_intervals": self.frozen,
            "stops": self.stops,
            "steps": self.steps_run,
            "wall_s": wall_s,
            "end": self.last,
            "path": dict(self.path),
            "runs": self.runs,
        }


def still_speed(dem, a, g):
    """The speed [m/s] below which a trial's load may rise: ten times ``rest_speed`` sqrt(g a) (a grain
    creeping only by the deflection of its contact springs under the rising load moves at about
    a / (kn_factor ramp_time_static sqrt(a/g)), 1e-4 sqrt(g a) at the defaults)."""
    return 10.0 * dem.rest_speed * math.sqrt(g * a)


def _grid(driver):
    return max(1, int(round(RAMP_GRID * driver.t_g / driver.dt)))


def _rate(driver, ramp_time, scale):
    """Load per step of a ramp of ``scale`` per ``ramp_time`` sqrt(a/g) (0: at once)."""
    if ramp_time <= 0.0:
        return 0.0
    return scale / (ramp_time * driver.t_g / driver.dt)





def hold(driver, flow, dem, tau_star, max_time, stop_at_rest=True, history=None, scale=None):
    """One trial from the current state: the load ramped at the case's rate (``scale`` per ramp_time;
    None: at once) up to tau*, then held until the grain passes, rests, or max_time [sqrt(a/g)] has passed.

    Returns (outcome, info) (see :meth:`Trial.info`).
    """
    wall0 = time.perf_counter()
    e0 = driver.energy_snapshot() if driver.engine.energy() is not None else None
    driver.restart()
    rate = 0.0 if scale is None or tau_star <= 0 else _rate(driver, dem.ramp_time, scale)
    tr = Trial(driver, flow, dem, tau_star, rate, _grid(driver), max_time, stop_at_rest)
    outcome = tr.run(driver, flow, dem)
    if outcome == "rest" and driver.bed.kind != "row":  # a bed of spheres: the pocket it rests in now
        driver.find_pocket()
    energy = None
    if e0 is not None:
        energy = driver.energy_balance(e0, driver.energy_snapshot())
        energy.update(tau_star=tau_star, outcome=outcome)
        if history is not None:
            history.energy_holds.append(energy)
    return outcome, tr.info(driver, dem, time.perf_counter() - wall0, energy)


class Ramp:
    """The open ramp of a case: the shared history of all its trials, computed once, with checkpoints.

    ``trial(tau)`` gives the outcome of the trial of load tau from the rest state ``rest_name``: it
    restores the last checkpoint whose load is at most tau and goes on from there (or, if the open ramp
    passed at a load at or below tau, knows the answer: that trial has the same history up to the
    passage).
    """

    def __init__(self, driver, flow, dem, scale, cap, history, rest_name="rest"):
        self.driver, self.flow, self.dem, self.history = driver, flow, dem, history
        self.rest_name = rest_name
        self.rest_bed = driver.bed.state_of()
        self.cap = float(cap)
        self.rate = _rate(driver, dem.ramp_time, scale)
        self.grid = _grid(driver)
        driver.engine.restore(rest_name)
        driver.restart()
        self.open = Trial(driver, flow, dem, self.cap, self.rate, self.grid, dem.trial_time)
        self.checkpoints = [(0.0, rest_name, self.open.copy(), driver.memory())]  # (load, state, progress, driver)
        self.passed_at = None  # the load at which the open ramp passed
        self.passed_info = None
        self._at_open = True  # the engine holds the open ramp's state

    def _checkpoint(self, tr):
        j = tr.s // tr.grid
        if j == 0 or j % CHECKPOINT_EVERY:
            return
        name = f"ramp{tr.s}"
        self.driver.engine.save(name)
        self.checkpoints.append((tr.load, name, tr.copy(), self.driver.memory()))
        self.history.checkpoints += 1

    def _resume(self, checkpoint, tau):
        load, name, progress, memory = checkpoint
        self.driver.engine.restore(name)
        self.driver.bed.set_state(self.rest_bed)
        self.driver.restart()
        self.driver.recall(memory)
        return progress.copy(tau=tau)

    def extend(self, tau):
        """Run the open ramp until its load passes tau (or the grain passes, or the load reaches the cap)."""
        if self.passed_at is not None or self.rate <= 0.0 or self.open.outcome is not None:
            return
        if self.open.load > tau:
            return
        if not self._at_open:
            self.open = self._resume(self.checkpoints[-1], self.cap)
            self._at_open = True
        wall0 = time.perf_counter()
        tr = self.open
        outcome = tr.run(self.driver, self.flow, self.dem, load_stop=tau, on_grid=self._checkpoint)
        if outcome == "passed":
            self.passed_at = tr.load_now()
            self.passed_info = tr.info(self.driver, self.dem, time.perf_counter() - wall0)
            self.passed_info.update(tau_star=self.passed_at, open_ramp=True)
            self.history.trials.append(self.passed_info)

    def trial(self, tau):
        """(outcome, info) of the trial of load tau (see the class docstring)."""
        d = self.driver
        if self.rate <= 0.0:  # the load at once: every trial from the rest state
            d.engine.restore(self.rest_name)
            d.bed.set_state(self.rest_bed)
            return self._record(*hold(d, self.flow, self.dem, tau, self.dem.trial_time, history=None))
        self.extend(tau)
        if self.passed_at is not None and tau >= self.passed_at:
            info = dict(self.passed_info, tau_star=tau, steps=0, wall_s=0.0, open_ramp=False)
            return self._record("passed", info)
        wall0 = time.perf_counter()
        tr = self._resume(max((c for c in self.checkpoints if c[0] <= tau), key=lambda c: c[0]), tau)
        self._at_open = False
        e0 = d.energy_snapshot() if d.engine.energy() is not None else None
        outcome = tr.run(d, self.flow, self.dem)
        if outcome == "rest" and d.bed.kind != "row":
            d.find_pocket()
        energy = None
        if e0 is not None:  # the balance from the checkpoint on (what came before is the open ramp's)
            energy = d.energy_balance(e0, d.energy_snapshot())
            energy.update(tau_star=tau, outcome=outcome)
            self.history.energy_holds.append(energy)
        return self._record(outcome, tr.info(d, self.dem, time.perf_counter() - wall0, energy))

    def _record(self, outcome, info):
        h = self.history
        h.trials.append(info)
        h.n_timeouts += outcome == "timeout"
        h.n_trapped += bool(info["trapped"])
        return outcome, info


def _note(driver, tau, lo, hi):
    def fmt(x):
        return "-" if x is None else f"{x:.5g}"

    driver.progress_note = f"tau*={tau:.5g} bracket=({fmt(lo)}, {fmt(hi)})"


def bisection(driver, flow, dem, scale, reference, cap, history, first=None):
    """The path-independent threshold (see the module docstring).

    ``scale``: the load scale (the analytic minimum, or the sphere's threshold when the grain cannot
    rest); ``reference``: the analytic value the first bracket is centred on (the rolling threshold
    where it exists); ``cap``: the largest load tried; ``first``: a first bracket (tau_lo, tau_hi) to
    use instead (the path-independence test starts from brackets 25 times apart).
    """
    driver.engine.save("rest")
    ramp = Ramp(driver, flow, dem, scale, cap, history)
    ref = reference or scale
    lo = hi = None
    lo_info = hi_info = None

    def run(tau):
        nonlocal lo, hi, lo_info, hi_info
        _note(driver, tau, lo, hi)
        outcome, info = ramp.trial(tau)
        if outcome == "rest":
            lo, lo_info = tau, info
        else:
            hi, hi_info = tau, info

    for tau in (list(first) if first is not None else [ref * (1.0 - dem.bracket_rel), ref * (1.0 + dem.bracket_rel)]):
        tau = min(tau, cap)
        if not ((lo is not None and tau <= lo) or (hi is not None and tau >= hi)):
            run(tau)
    growth = dem.bracket_growth
    if hi is None:  # every load so far rested: the open ramp passes at an upper bound
        ramp.extend(cap)
        if ramp.passed_at is None:
            why = "" if ramp.open.outcome != "timeout" else " (the open ramp still moving after trial_time)"
            return finish(driver, "none", f"no passage below the cap tau* = {cap:.4g}{why}", tau_lo=lo)
        hi, hi_info = ramp.passed_at, ramp.passed_info
        # the open ramp's grain was still at the load before its last rise: the trial held there shares
        # its history up to that rise, so it most likely rests: a bracket one load increment wide
        below = ramp.open.still_load
        if lo is not None and lo < below < hi:
            run(below)
        # a grain that never stopped once it moved (no trapped move on the open ramp: it was frozen in
        # one run of intervals) passes just above the load it started to move at: search up from there
        if ramp.open.stops == 0:
            while hi / lo - 1.0 > dem.rel_tol:
                tau = min(lo * (1.0 + growth), math.sqrt(lo * hi))
                run(tau)
                if hi == tau:
                    break
                growth *= 2.0
    while lo is None:  # every load so far passed: down
        tau = hi / (1.0 + growth)
        growth *= 2.0
        if tau < ref / FLOOR_DIVISOR:
            return finish(driver, "failed", f"the grain did not rest even at tau* = {hi:.4g} "
                          f"(1/{FLOOR_DIVISOR:g} of the first guess {ref:.4g}): it has no pocket to rest in", tau_hi=hi)
        run(tau)
    while hi / lo - 1.0 > dem.rel_tol:
        run(math.sqrt(lo * hi))
    return finish(driver, "ok", "", tau_lo=lo, tau_hi=hi, passing=hi_info, resting=lo_info)


def staircase(driver, flow, dem, scale, cap, history):
    """The paper's protocol: tau* raised in relative steps, each held ``staircase_hold`` sqrt(a/g)."""
    tau = dem.tau_start_factor * scale
    prev = None
    trapped_paths = []
    while tau <= cap:
        _note(driver, tau, prev, None)
        outcome, info = hold(driver, flow, dem, tau, dem.staircase_hold, stop_at_rest=False, history=history)
        history.trials.append(info)
        if outcome == "passed":
            info = dict(info)
            for p in trapped_paths:  # the onsets of the trapped moves on the way count for the mode
                for k in info["path"]:
                    info["path"][k] = info["path"][k] + p[k]
            return finish(driver, "ok", "", tau_lo=prev, tau_hi=tau, passing=info)
        if info["moved"] > dem.trap_distance:
            history.n_trapped += 1
            trapped_paths.append(info["path"])
        prev = tau
        tau *= 1.0 + dem.staircase_step
    return finish(driver, "none", f"no passage below the cap tau* = {cap:.4g}", tau_lo=prev)


def finish(driver, status, reason, tau_lo=None, tau_hi=None, passing=None, resting=None):
    """The protocol's part of the record: status, tau*_c and its bracket, the mode and its path shares."""
    a = driver.a
    mode, shares = "none", {}
    tau_c = None
    if status == "ok":
        tau_c = tau_hi if tau_lo is None else math.sqrt(tau_lo * tau_hi)
        shares = {k: passing["path"].get(k, 0.0) for k in (*LABELS, "other")}
        mode = classify_mode(shares)
    return {
        "status": status,
        "reason": reason,
        "tau_star_c": tau_c,
        "tau_star_lo": tau_lo,
        "tau_star_hi": tau_hi,
        "mode": mode,
        "labelled_path_over_a": {k: v / a for k, v in shares.items()},
        "trapped_below": None if resting is None else bool(resting["trapped"]),
        "passing_end": None if passing is None else {
            "x_over_a": passing["end"][0] / a, "y_over_a": passing["end"][1] / a,
            "inclination_deg": math.degrees(passing["end"][2])},
    }
