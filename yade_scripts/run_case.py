"""Run one DEM threshold case and write its JSON result.

    /usr/bin/python3 yade_scripts/run_case.py --f 0.9 --alpha 15 --re-star 1 --out case.json \
        [--config config.yaml] [--protocol staircase] [--hold-tau 0.03 --hold-time 50]

YADE library mode only (no launcher, no network port). Bad input is refused
before the scene is built: exit code 2 and a message naming the option. Any
later failure still writes the JSON, with ``status`` failed / unstable and the
reason (exit code 0: the result file is the record). ``--hold-tau`` holds one
load from the settled state instead of searching the threshold (the outcome is
passed / rest / timeout, and whether a rest is a trapped move).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

os.environ["OMP_NUM_THREADS"] = "1"  # before yade or numpy start threads
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from yade_scripts.settings import SettingsError, load_config  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--f", type=float, required=True, help="aspect ratio b/a in (0, 1]")
    p.add_argument("--alpha", type=float, required=True, help="inclination [deg] in [0, 90)")
    p.add_argument("--re-star", type=float, required=True, help="friction Reynolds number, > 0")
    p.add_argument("--out", required=True, help="JSON result path")
    p.add_argument("--config", help="YAML config with sections model: and dem:")
    p.add_argument("--regime", choices=("laminar", "turbulent"), help="default: from Re*")
    p.add_argument("--protocol", help="override dem.protocol")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one dem setting (YAML value), repeatable")
    p.add_argument("--hold-tau", type=float, help="hold this tau* from rest instead of searching")
    p.add_argument("--hold-time", type=float, default=None, help="hold duration [sqrt(a/g)]")
    p.add_argument("--no-stop-at-rest", action="store_true", help="with --hold-tau: hold the full --hold-time")
    p.add_argument("--track-energy", action="store_true", help="energy balance of every hold (O.trackEnergy)")
    p.add_argument("--allow-unstable-dt", action="store_true",
                   help="TEST ONLY: accept dem.dt above the stability limit (to check a blow-up is caught)")
    return p.parse_args(argv)


def validate(args):
    """Everything checked before YADE is touched; raises SettingsError / OptionError naming the option."""
    import yaml

    from analytic.geometry import check_alpha
    from analytic.options import OptionError
    from analytic.shape import check_f

    check_f(args.f, "--f")
    check_alpha(args.alpha, "--alpha")
    if not (math.isfinite(args.re_star) and args.re_star > 0):
        raise OptionError(f"--re-star = {args.re_star!r} is outside the allowed range (0, inf)")
    if args.config is not None and not os.path.isfile(args.config):
        raise SettingsError(f"--config {args.config!r}: no such file")
    model, dem = load_config(args.config)
    overrides = {}
    for item in args.set:
        if "=" not in item:
            raise SettingsError(f"--set {item!r}: expected KEY=VALUE")
        k, v = item.split("=", 1)
        overrides[k.strip()] = yaml.safe_load(v)
    if args.protocol is not None:
        overrides["protocol"] = args.protocol
    if overrides:
        dem = type(dem).from_mapping({**dem.as_dict(), **overrides})
    if args.hold_tau is not None and not (math.isfinite(args.hold_tau) and args.hold_tau >= 0):
        raise SettingsError(f"--hold-tau = {args.hold_tau!r} must be >= 0")
    if args.hold_time is not None and not (math.isfinite(args.hold_time) and args.hold_time > 0):
        raise SettingsError(f"--hold-time = {args.hold_time!r} must be > 0")
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        raise SettingsError(f"--out {args.out!r}: directory {out_dir} does not exist")
    return model, dem


def run(args, model, dem):
    from yade_scripts.dem import ThresholdCase, Unstable

    case = ThresholdCase(args.f, args.alpha, args.re_star, model, dem, regime=args.regime,
                         track_energy=args.track_energy, allow_unstable_dt=args.allow_unstable_dt)
    if args.hold_tau is None:
        return case.run()
    import time

    t0 = time.time()
    try:
        case.build()
        case.settle()
        outcome, info = case.hold(args.hold_tau, args.hold_time or dem.trial_time, stop_at_rest=not args.no_stop_at_rest)
        res = {"status": "ok", "reason": "", "hold": {k: v for k, v in info.items() if k != "path"},
               "hold_path_over_a": {k: v / case.a for k, v in info["path"].items()},
               "tau_star_c": None, "mode": "none"}
    except Unstable as exc:
        res = {"status": "unstable", "reason": str(exc), "tau_star_c": None, "mode": "none"}
    res["wall_time_s"] = time.time() - t0
    res.update(case.summary())
    return res


def main(argv=None):
    args = parse_args(argv)
    try:
        model, dem = validate(args)
        # case-dependent checks (the step above the stability limit) also before the scene
        from yade_scripts.dem import ThresholdCase

        ThresholdCase(args.f, args.alpha, args.re_star, model, dem, regime=args.regime, log=lambda s: None,
                      allow_unstable_dt=args.allow_unstable_dt)
    except ValueError as exc:  # SettingsError, OptionError
        print(f"run_case.py: error: {exc}", file=sys.stderr)
        return 2
    try:
        res = run(args, model, dem)
    except Exception as exc:  # noqa: BLE001 - the JSON is always written
        res = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}", "tau_star_c": None,
               "mode": "none", "f": args.f, "alpha_deg": args.alpha, "re_star": args.re_star}
    from yade_scripts.studies import clean  # no NaN in the record: a non-finite number is null

    with open(args.out, "w", encoding="utf-8") as fh:
        json.dump(clean(res), fh, indent=1, default=_jsonable)
    print(f"{res.get('status')}: tau*_c = {res.get('tau_star_c')} mode {res.get('mode')} "
          f"({res.get('wall_time_s', 0):.2f} s, {res.get('steps')} steps) -> {args.out}", file=sys.stderr)
    return 0


def _jsonable(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return str(x)


if __name__ == "__main__":
    sys.exit(main())
