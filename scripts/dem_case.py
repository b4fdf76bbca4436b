"""Run one DEM case of a study, retrying once with a smaller time step if it fails.

Called by ``rules/dem.smk`` (one core per case); also runs alone::

    .venv/bin/python scripts/dem_case.py --config config/config.yaml \
        --case f0.9_a15_re1_<hash> --out results/dem/cases/f0.9_a15_re1_<hash>.json

The case's (f, alpha, Re*) and settings come from the study config, so the
case name alone decides what runs. The YADE process is Debian's
``/usr/bin/python3 yade_scripts/run_case.py`` (library mode, no network port).

Whatever happens the output JSON is written, atomically, with ``status``
(``ok``, ``none``, ``failed`` or ``unstable``) and the ``attempts`` made, so the
merge runs and marks a failed case instead of dropping it. A retry halves
``dem.dt_safety``. Only an interrupted run (killed) leaves no output, and
Snakemake then reruns just that case.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import yaml  # noqa: E402

from studylib import ROOT, Study, load_configs  # noqa: E402

YADE_PYTHON = os.environ.get("SHIELDS_YADE_PYTHON", "/usr/bin/python3")
RETRY_STATUSES = ("failed", "unstable")


def run_attempt(case, case_config, out_json, log):
    """One run of run_case.py; returns its JSON (or a failed record if it wrote none)."""
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as fh:
        yaml.safe_dump(case_config, fh)
        cfg_path = fh.name
    cmd = [
        YADE_PYTHON, str(ROOT / "yade_scripts" / "run_case.py"),
        "--f", repr(case.f), "--alpha", repr(case.alpha_deg), "--re-star", repr(case.re_star),
        "--regime", case.regime, "--config", cfg_path, "--out", str(out_json),
    ]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.time()
    log.write("$ " + " ".join(cmd) + "\n")
    log.flush()
    try:
        proc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, check=False)
        rc = proc.returncode
    finally:
        os.unlink(cfg_path)
    try:
        with open(out_json) as fh:
            rec = json.load(fh)
    except (OSError, ValueError):
        rec = {"status": "failed", "reason": f"run_case.py exited {rc} without a result JSON"}
    rec.setdefault("exit_code", rc)
    rec.setdefault("wall_time_s", time.time() - t0)
    return rec


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--config", action="append", required=True,
                   help="study config(s); later files update earlier ones, as snakemake --configfile")
    p.add_argument("--case", required=True, help="case name (see scripts/studylib.py)")
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)

    study = Study(load_configs(args.config))
    cases = study.cases()
    if args.case not in cases:
        sys.exit(f"error: case {args.case!r} is not in the study of {args.config}")
    case = cases[args.case]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    attempts = []
    case_config = study.case_config()
    with tempfile.TemporaryDirectory() as tmp:
        for attempt in (1, 2):
            tmp_json = Path(tmp) / f"attempt{attempt}.json"
            rec = run_attempt(case, case_config, tmp_json, sys.stderr)
            attempts.append({k: rec.get(k) for k in ("status", "reason", "tau_star_c", "mode", "dt", "wall_time_s")})
            if rec.get("status") not in RETRY_STATUSES:
                break
            print(f"attempt {attempt} ended {rec.get('status')}: {rec.get('reason')}; "
                  "retrying with half the time step", file=sys.stderr)
            case_config = {"model": case_config["model"],
                           "dem": dict(case_config["dem"], dt_safety=case_config["dem"]["dt_safety"] / 2)}
    rec.update(case=case.name, f=case.f, sphericity=case.sphericity, alpha_deg=case.alpha_deg,
               re_star=case.re_star, regime=case.regime, settings_hash=case.key, attempts=attempts,
               total_wall_time_s=sum((a.get("wall_time_s") or 0.0) for a in attempts))
    tmp_out = out.with_suffix(".json.part")
    with open(tmp_out, "w") as fh:
        json.dump(rec, fh, indent=1, default=str)
    os.replace(tmp_out, out)
    print(f"{case.name}: {rec.get('status')} tau*_c = {rec.get('tau_star_c')} mode {rec.get('mode')}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
