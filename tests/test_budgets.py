"""Step budgets and the regression sample: a few committed cases rerun, their steps and their numbers kept.

A case's steps are deterministic on one machine (the same code and settings take the same steps), so a
change that makes the DEM slower shows here as a number, not as a wall time: every cell of
tests/budgets.yaml must take at most its budget, with the file's cross-machine margin (on another CPU the
maths libraries differ in the last bit and a trajectory drifts by a trial or two: a few per cent of steps). Raising a budget is allowed in the commit that needs it, with its reason in
the file. The same cells are cases of the committed results (the default study's tables and the
ensemble's realisations): their threshold must equal the committed record's within the case's rel_tol,
with the same mode and status. A refactor that changes no result passes; a change that moves a number
fails until the numerics version goes up (yade_scripts/engine/settings.py: NUMERICS_VERSION) and the
studies are rerun.
"""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest
import yaml

from scripts.dem_batch import spec_dict
from scripts.plan import study_of
from tests.workflow import ROOT, needs_yade, yade_run

pytestmark = needs_yade

BUDGETS = yaml.safe_load((ROOT / "tests" / "budgets.yaml").read_text())


def planned(entry):
    """(case, spec dict) of a budget cell: the committed study's own case (same settings, same name)."""
    configs = [str(ROOT / c) for c in entry.get("configfiles", [])]
    study = study_of(configs)
    cases = list(study.cases().values()) if "index" not in entry["case"] else study.ensemble.cases()
    keys = ("f", "alpha_deg", "re_star", "replica", "index", "ensemble", "yaw_deg")
    match = [c for c in cases if all(getattr(c, k) == entry["case"][k] for k in entry["case"] if k in keys)]
    assert len(match) == 1, (entry["name"], len(match))
    return match[0], spec_dict(study, match[0])


def committed(entry, case):
    """The committed record of the case (a row of the table or of the ensemble's realisations)."""
    if "index" in entry["case"]:
        d = pd.read_csv(ROOT / entry["committed"])
        row = d[(d.case == case.name)]
    else:
        d = pd.read_csv(ROOT / entry["committed"])
        row = d[(d.method == "dem") & (d.case == case.name)]
    assert len(row) == 1, (entry["name"], case.name)
    return row.iloc[0]


@pytest.fixture(scope="module")
def reruns(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("budgets")
    specs = [planned(e)[1] for e in BUDGETS["cells"]]
    (tmp / "specs.json").write_text(json.dumps(specs))
    code = ("import sys, json; sys.path.insert(0, '.')\n"
            "from yade_scripts.engine import CaseSpec\n"
            "from yade_scripts.engine.worker import run_jobs\n"
            f"specs = [CaseSpec.from_dict(d) for d in json.load(open({str(tmp / 'specs.json')!r}))]\n"
            "recs = run_jobs([(s, None, {}) for s in specs], retry=False, log=lambda s: None)\n"
            f"json.dump(recs, open({str(tmp / 'recs.json')!r}, 'w'))\n")
    p = yade_run(["-c", code], timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads((tmp / "recs.json").read_text())


@pytest.mark.parametrize("i", range(len(BUDGETS["cells"])), ids=[e["name"] for e in BUDGETS["cells"]])
def test_a_cell_takes_at_most_its_step_budget(reruns, i):
    entry, rec = BUDGETS["cells"][i], reruns[i]
    assert rec["status"] in ("ok", "rotated"), rec.get("reason")
    margin = float(BUDGETS["cross_machine_margin"])
    assert 0.0 <= margin <= 0.1, "the cross-machine margin hides no slowdown of more than 10 %"
    assert rec["steps"] <= entry["steps"] * (1.0 + margin), (
        f"{entry['name']}: {rec['steps']} steps, budget {entry['steps']} (+{margin:.0%} between machines): raise it "
        "in tests/budgets.yaml with the reason, or find the steps")


@pytest.mark.parametrize("i", range(len(BUDGETS["cells"])), ids=[e["name"] for e in BUDGETS["cells"]])
def test_a_cell_gives_its_committed_record(reruns, i):
    entry, rec = BUDGETS["cells"][i], reruns[i]
    case, spec = planned(entry)
    row = committed(entry, case)
    tau = row["tau_star"] if "tau_star" in row else row["tau_star_c"]
    assert rec["status"] == row["status"] and rec["mode"] == row["mode"], (entry["name"], rec["status"], rec["mode"])
    assert math.isfinite(float(tau))
    assert rec["tau_star_c"] == pytest.approx(float(tau), rel=spec["dem"]["rel_tol"]), entry["name"]
