"""The threshold protocol on YADE: one number whatever the first bracket, the same with the chunked load.

Every trial is defined from the same settled rest state and shares one history (the load rising
while the grain is still), so a trial's outcome is a function of its load alone and the threshold
cannot depend on the loads tried before. Three cells whose grains are trapped on their way (the hard
case) from first brackets 25 times apart: where the outcome is monotonic in the load over the trials of
both runs, their thresholds agree within 2 rel_tol. A trapped grain's outcome can also alternate over a
narrow band of loads (a load passes, a slightly higher one rests: the grain's path near its trap is
chaotic); there the two runs may end on different switches of the band, and each threshold must lie in
the band, which must stay narrower than BAND_MAX. (f = 0.3 at 15 deg on an AMD EPYC with AVX2: passes at
0.042807 and 0.042829, rests at 0.042826 and 0.042895, thresholds 0.04280 and 0.04291 with modes M and
S: a band of 0.21 %, which the machine that committed the results did not show.) The load held over
chunks of steps (the speed lever) gives the thresholds of the load recomputed every step.
"""

from __future__ import annotations

import json

import pytest

from tests.workflow import needs_yade, run_specs

pytestmark = needs_yade

REL_TOL = 1e-3
#: The widest band of loads over which a trapped grain's outcome may alternate (a pass below a rest): five
#: bisection tolerances, a tenth of the ensembles' 1 % tolerance.
BAND_MAX = 5 * REL_TOL


def alternation_band(*records):
    """(lo, hi) of the loads over which the pooled trials of ``records`` are not monotonic (a passing load below
    a resting one): from the lowest such pass to the highest such rest; None where every pass is above every rest."""
    rests = [t["tau_star"] for r in records for t in r["trials"] if t["outcome"] == "rest"]
    passes = [t["tau_star"] for r in records for t in r["trials"] if t["outcome"] == "passed"]
    low_passes = [p for p in passes if rests and p < max(rests)]
    if not low_passes:
        return None
    lo = min(low_passes)
    return lo, max(r for r in rests if r > lo)


def test_the_threshold_does_not_depend_on_the_first_bracket(tmp_path):
    cells = [(0.6, 0.0), (0.4, 0.0), (0.3, 15.0)]
    specs = []
    for f, alpha in cells:
        for k in (0.2, 5.0):  # brackets centred on a fifth and on five times the analytic minimum
            specs.append(f"CaseSpec({f}, {alpha}, 1.0, dem=DemSettings(progress_every=0), "
                         f"first_bracket=tuple(t * AnalyticReference.of(CaseSpec({f}, {alpha}, 1.0)).tau_star_c "
                         f"for t in ({k}, {k} * 1.001)))")
    recs = run_specs("[" + ", ".join(specs) + "]", tmp_path, "b.json")
    for (f, alpha), low, high in zip(cells, recs[0::2], recs[1::2]):
        assert low["status"] == high["status"] == "ok", (low["reason"], high["reason"])
        assert low["first_bracket"][1] * 25 == pytest.approx(high["first_bracket"][1])
        band = alternation_band(low, high)
        if band is None:  # monotonic: one switch, both bisections close on it
            assert low["tau_star_c"] == pytest.approx(high["tau_star_c"], rel=2 * REL_TOL), (f, alpha)
            assert low["mode"] == high["mode"]
        else:  # each run ends on a switch of the band: its threshold in it, the band narrow
            lo, hi = band
            assert hi / lo - 1.0 < BAND_MAX, (f, alpha, band)
            for r in (low, high):
                assert lo / (1.0 + REL_TOL) <= r["tau_star_c"] <= hi * (1.0 + REL_TOL), (f, alpha, band, r["tau_star_c"])


def test_the_alternation_band_of_pooled_trials():
    """The band is empty where every pass lies above every rest, and spans the inverted loads where not."""
    def rec(*trials):
        return {"trials": [{"tau_star": t, "outcome": o} for t, o in trials]}

    assert alternation_band(rec((1.0, "rest"), (1.1, "passed")), rec((1.05, "rest"), (1.2, "passed"))) is None
    band = alternation_band(rec((1.0, "rest"), (1.01, "passed")), rec((1.02, "rest"), (1.03, "passed")))
    assert band == (1.01, 1.02)


def test_the_chunked_load_gives_the_thresholds_of_the_load_every_step(tmp_path):
    """Rolling (f = 0.9 at 15 deg), sliding on one contact (f = 0.6 at 15 deg) and trapped on its way
    (f = 0.4 at 0 deg): within rel_tol, with the same mode; the chunks cover many steps each.

    Some trapped grains have two answers a per cent apart, and any perturbation picks one: f = 0.6 at
    0 deg gives 0.06186 or 0.0625 over four replicas (a start moved by 1e-4 a) with the load every step
    and with chunks alike (measured: range 1.0 % and 0.95 %), f = 0.5 at 0 deg moves by up to 0.7 % with
    the chunk length, either way. The chunk length is one more such perturbation there: not a test of
    the chunks' accuracy, which these three cells are."""
    cells = [(0.9, 15.0), (0.6, 15.0), (0.4, 0.0)]
    specs = []
    for f, alpha in cells:
        for chunk in (0.0, None):
            dem = "DemSettings(progress_every=0" + (", chunk_time=0.0)" if chunk == 0.0 else ")")
            specs.append(f"CaseSpec({f}, {alpha}, 1.0, dem={dem})")
    recs = run_specs("[" + ", ".join(specs) + "]", tmp_path, "c.json")
    for (f, alpha), exact, chunked in zip(cells, recs[0::2], recs[1::2]):
        assert exact["chunks"] == exact["steps"]
        assert chunked["steps"] > 10 * chunked["chunks"]
        assert chunked["tau_star_c"] == pytest.approx(exact["tau_star_c"], rel=REL_TOL), (f, alpha)
        assert chunked["mode"] == exact["mode"]
    json.dumps(recs, allow_nan=False)
