"""The paper's Table 1 (Re* = 1, 36 cells) by the DEM, beside the paper and the analytic model.

    /usr/bin/python3 yade_scripts/table1.py [--config FILE] [--out results/dem/table1_comparison.csv]
        [--cases-dir results/dem/cases] [--cells 1.0:0,0.9:15] [--set KEY=VALUE ...]

One process, cells run one after another (one core); each cell's full JSON
goes to ``--cases-dir`` and one row to the CSV, rewritten after every cell.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time

os.environ["OMP_NUM_THREADS"] = "1"
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from analytic.paper_data import TABLE1, TABLE1_ALPHA_DEG, TABLE1_F  # noqa: E402
from yade_scripts.settings import load_config  # noqa: E402

COLUMNS = ["f", "alpha_deg", "paper_mode", "paper_tau", "dem_mode", "dem_tau", "analytic_rolling",
           "analytic_min", "analytic_mode", "rel_diff_paper", "wall_time_s", "status",
           "n_trapped", "steps", "reason"]
#: analytic mode names -> the paper's letters
MODE_LETTER = {"rolling": "R", "sliding": "S", "sc": "SC"}


def row_of(res, f, alpha):
    paper_mode, paper_tau = TABLE1[(f, alpha)]
    an = res.get("analytic") or {}
    tau = res.get("tau_star_c")
    return {
        "f": f,
        "alpha_deg": alpha,
        "paper_mode": paper_mode,
        "paper_tau": paper_tau,
        "dem_mode": res.get("mode"),
        "dem_tau": _r(tau),
        "analytic_rolling": _r((an.get("tau_star") or {}).get("rolling")),
        "analytic_min": _r(an.get("tau_star_c")),
        "analytic_mode": MODE_LETTER.get(an.get("mode"), ""),
        "rel_diff_paper": _r(tau / paper_tau - 1.0) if tau else "",
        "wall_time_s": _r(res.get("wall_time_s"), 3),
        "status": res.get("status"),
        "n_trapped": res.get("n_trapped"),
        "steps": res.get("steps"),
        "reason": res.get("reason", ""),
    }


def _r(x, digits=5):
    return "" if x is None else float(f"{x:.{digits}g}")


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--config")
    p.add_argument("--out", default=os.path.join(_ROOT, "results", "dem", "table1_comparison.csv"))
    p.add_argument("--cases-dir", default=os.path.join(_ROOT, "results", "dem", "cases"))
    p.add_argument("--cells", help="comma list of f:alpha (default: all 36)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = p.parse_args(argv)
    import yaml

    model, dem = load_config(args.config)
    if args.set:
        over = {k: yaml.safe_load(v) for k, v in (s.split("=", 1) for s in args.set)}
        dem = type(dem).from_mapping({**dem.as_dict(), **over})
    if args.cells:
        cells = [tuple(float(x) for x in c.split(":")) for c in args.cells.split(",")]
    else:
        cells = [(f, al) for f in TABLE1_F for al in TABLE1_ALPHA_DEG]
    os.makedirs(args.cases_dir, exist_ok=True)
    from yade_scripts.dem import ThresholdCase

    rows = []
    for f, alpha in cells:
        t0 = time.time()
        try:
            res = ThresholdCase(f, alpha, 1.0, model, dem).run()
        except Exception as exc:  # noqa: BLE001
            res = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}", "wall_time_s": time.time() - t0}
        with open(os.path.join(args.cases_dir, f"table1_f{f:g}_a{alpha:g}.json"), "w") as fh:
            json.dump(res, fh, indent=1, default=str)
        rows.append(row_of(res, f, alpha))
        print(" ".join(f"{k}={rows[-1][k]}" for k in COLUMNS[:12]), flush=True)
        with open(args.out, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
