"""Each lever of the DEM's step count, in steps and in threshold change (issue 19, "fewer steps").

    python -m yade_scripts.studies.levers run --config config/levers.yaml --out results/levers/runs.jsonl
    python -m yade_scripts.studies.levers report --config config/levers.yaml \
        --runs results/levers/runs.jsonl --out-dir results/levers

``run`` runs every cell of the ``levers:`` section (a handful of Table 1 cells at one Re*: rolling,
sliding and trapped grains) under every variant: ``default`` (the study's own DEM settings) and each
lever undone or changed on its own (a few ``dem`` settings over the study's, config/levers.yaml says
why each variant is the lever it stands for). Every case settles itself (no settled state reused from
another case of the worker), so its steps are those of the cell run alone, settling included, as the
step budgets count them (tests/budgets.yaml). Steps and thresholds are deterministic on one machine (the
same code and settings give the same steps and numbers; on another CPU the maths libraries differ in the
last bit, and steps differ by a few per cent and thresholds within the bisection tolerance: see
tests/budgets.yaml), so this is a reproducible study, not a timing benchmark: wall times stay in the records (runs.jsonl) and are compared nowhere. ``report``
writes

- ``levers.csv``: per variant and cell the status, mode, tau*_c, trials, trapped moves, steps (and the
  settling's part of them), and against the reference variant: the steps ratio, the relative threshold
  change and whether the mode is the same;
- ``summary.md``: one table, per variant its median steps, median steps ratio, the median and the
  largest |threshold change| over the cells, the modes changed, the cells not ok, and a one-line
  reading; then the levers that have no setting to undo;
- ``levers.png``: median steps against the largest |threshold change|, one marker per variant.

Config (``levers:`` section; the variants' ``dem`` mappings are DemSettings fields over the study's
``dem`` section)::

    levers:
      re_star: 1
      reference: default
      shapes: [{f: 1.0, alpha_deg: 0}, {f: 0.9, alpha_deg: 15}, ...]
      variants:
        - {name: default, lever: "today's settings", dem: {}}
        - {name: wide-bracket, lever: "...", dem: {bracket_rel: 0.05}}
"""

from __future__ import annotations

import csv
import os
import statistics
import sys

from yade_scripts.studies.pool import fmt_cell, fmt_pct, study_main

__all__ = ["settings", "check_section", "jobs_of", "rows_of", "variant_summary", "reading", "report", "COLUMNS",
           "NO_SETTING"]

COLUMNS = ["variant", "f", "alpha_deg", "re_star", "status", "mode", "tau_star_c", "n_trials", "n_trapped", "steps",
           "settle_steps", "steps_ratio", "tau_rel_change", "mode_same", "reason"]

#: Statuses that carry a threshold (a rotated grain's is that of its settled pose, still a threshold).
WITH_THRESHOLD = ("ok", "rotated")

#: The levers of issue 19 that no setting undoes, and why (written into summary.md).
NO_SETTING = [
    ("reuse of the settled state",
     "every trial starts from the one saved, settled rest state, and the open ramp's checkpoints are reused "
     "by every trial above them (yade_scripts/engine/protocols.py, Ramp): the protocol is defined that way "
     "(a trial from anywhere else would be another protocol, path-dependent), so there is nothing to undo "
     "here; the cases of this study do not reuse a settled state across cases, so the settling is counted "
     "in every cell's steps (settle_steps)"),
    ("a better root finder",
     "the search is one bisection in the geometric mean after the first bracket; no other root finder is "
     "implemented, so there is no setting to compare (the first bracket's width, bracket_rel, and the climb "
     "from the last rest, bracket_growth, are the search's settings)"),
]


def _name_ok(name):
    return isinstance(name, str) and name != "" and all(c.isalnum() and c.isascii() or c in "-_" for c in name)


def check_section(sec, dem_base=None):
    """The checks of a ``levers:`` section that the schema cannot make; raises ValueError with one line
    naming the key: the variant names are unique and usable in file names, the reference is one of them
    and changes no setting, every variant's ``dem`` over the study's ``dem`` is a valid DemSettings, and
    the shapes are not repeated. Returns the section with its defaults filled in."""
    from yade_scripts.engine.settings import DemSettings, SettingsError

    sec = dict(sec or {})
    for key in ("shapes", "variants"):
        if not sec.get(key):
            raise ValueError(f"levers.{key}: missing or empty (config/levers.yaml has it)")
    sec.setdefault("re_star", 1.0)
    sec.setdefault("reference", "default")
    if not (isinstance(sec["re_star"], (int, float)) and not isinstance(sec["re_star"], bool) and sec["re_star"] > 0):
        raise ValueError(f"levers.re_star = {sec['re_star']!r} is not allowed: must be a number > 0")
    names = []
    for i, v in enumerate(sec["variants"]):
        if not isinstance(v, dict):
            raise ValueError(f"levers.variants[{i}] = {v!r} is not allowed: must be a mapping with name, lever, dem")
        name = v.get("name")
        if not _name_ok(name):
            raise ValueError(f"levers.variants[{i}].name = {name!r} is not allowed: must be letters, digits, '-' or "
                             "'_' (it names the variant's rows and jobs)")
        if name in names:
            raise ValueError(f"levers.variants[{i}].name = {name!r} repeats levers.variants[{names.index(name)}]: "
                             "each variant name may be used once")
        names.append(name)
        dem = v.get("dem") or {}
        if not isinstance(dem, dict):
            raise ValueError(f"levers.variants[{i}].dem = {dem!r} is not allowed: must be a mapping of dem settings")
        try:
            DemSettings.from_mapping({**(dem_base or {}), **dem})
        except SettingsError as exc:
            raise ValueError(f"levers.variants[{i}].dem ({name}): {exc}") from None
    ref = sec["reference"]
    if ref not in names:
        raise ValueError(f"levers.reference = {ref!r} is not one of the variants ({', '.join(names)})")
    if sec["variants"][names.index(ref)].get("dem"):
        raise ValueError(f"levers.reference = {ref!r}: the reference variant must change no dem setting "
                         f"(its dem is {sec['variants'][names.index(ref)]['dem']!r}); every change is measured against it")
    seen = []
    for i, s in enumerate(sec["shapes"]):
        cell = _shape(s)
        if cell in seen:
            raise ValueError(f"levers.shapes[{i}] = {s!r} repeats levers.shapes[{seen.index(cell)}]")
        seen.append(cell)
    return sec


def settings(config):
    """The checked ``levers:`` section of a study config (ValueError naming the key)."""
    if not config.get("levers"):
        raise ValueError("levers: missing section (config/levers.yaml has it)")
    return check_section(config["levers"], config.get("dem") or {})


def _shape(s):
    f = float(s["f"])
    return f, (0.0 if f == 1.0 else float(s.get("alpha_deg", 0.0)))


def _jid(variant, f, alpha, re_star):
    return f"{variant}/f{f:g}_a{alpha:g}_re{float(re_star):g}"


def jobs_of(config):
    """One job per variant and cell; every case settles itself (``reuse_rest`` False, see the docstring)."""
    sec = settings(config)
    re_star = float(sec["re_star"])
    out = []
    for v in sec["variants"]:
        dem = dict(v.get("dem") or {})
        slow = 10.0 if dem.get("protocol") == "staircase" else 1.0
        for s in sec["shapes"]:
            f, alpha = _shape(s)
            out.append({"id": _jid(v["name"], f, alpha, re_star), "variant": v["name"], "f": f, "alpha_deg": alpha,
                        "re_star": re_star, "dem": dem, "reuse_rest": False,
                        "cost": slow * (1.0 + 3.0 * (f < 0.7))})
    return out


def _settle_steps(r):
    t = r.get("timing") or {}
    return t.get("settle_steps")


def rows_of(config, records):
    """levers.csv's rows: every variant and cell (a cell without a record is ``missing``), in config order."""
    sec = settings(config)
    re_star = float(sec["re_star"])
    recs = {r["job"]["id"]: r for r in records if isinstance(r.get("job"), dict) and "id" in r["job"]}
    ref_name = sec["reference"]
    rows = []
    for v in sec["variants"]:
        for s in sec["shapes"]:
            f, alpha = _shape(s)
            r = recs.get(_jid(v["name"], f, alpha, re_star)) or {}
            ref = recs.get(_jid(ref_name, f, alpha, re_star)) or {}
            status = r.get("status", "missing")
            tau = r.get("tau_star_c") if status in WITH_THRESHOLD else None
            tau_ref = ref.get("tau_star_c") if ref.get("status") in WITH_THRESHOLD else None
            steps, steps_ref = r.get("steps"), ref.get("steps")
            mode = r.get("mode") if r else None
            rows.append({
                "variant": v["name"], "f": f, "alpha_deg": alpha, "re_star": re_star, "status": status,
                "mode": mode, "tau_star_c": tau, "n_trials": r.get("n_trials"), "n_trapped": r.get("n_trapped"),
                "steps": steps, "settle_steps": _settle_steps(r),
                "steps_ratio": steps / steps_ref if steps and steps_ref else None,
                "tau_rel_change": tau / tau_ref - 1.0 if tau is not None and tau_ref else None,
                "mode_same": (mode == ref.get("mode")) if tau is not None and tau_ref is not None else None,
                "reason": r.get("reason") or ("no record" if not r else None),
            })
    return rows


def _median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def _cell_name(row):
    return f"({row['f']:g}, {row['alpha_deg']:g})"


def variant_summary(config, rows):
    """Per variant (config order): median steps and steps ratio, median and largest |threshold change| (and
    its cell), the cells whose mode changed, and those not ok."""
    sec = settings(config)
    out = []
    for v in sec["variants"]:
        mine = [r for r in rows if r["variant"] == v["name"]]
        changes = [r for r in mine if r["tau_rel_change"] is not None]
        worst = max(changes, key=lambda r: abs(r["tau_rel_change"])) if changes else None
        out.append({
            "variant": v["name"], "lever": v.get("lever", ""), "dem": dict(v.get("dem") or {}),
            "reference": v["name"] == sec["reference"], "cells": len(mine),
            "median_steps": _median([r["steps"] for r in mine]),
            "median_ratio": _median([r["steps_ratio"] for r in mine]),
            "median_abs_change": _median([abs(r["tau_rel_change"]) for r in changes]),
            "max_abs_change": abs(worst["tau_rel_change"]) if worst else None,
            "max_change_cell": _cell_name(worst) if worst else None,
            "compared": len(changes),
            "modes_changed": [_cell_name(r) for r in mine if r["mode_same"] is False],
            "not_ok": [f"{_cell_name(r)} {r['status']}" for r in mine if r["status"] not in WITH_THRESHOLD],
        })
    return out


def reading(s, rel_tol, reference="default"):
    """One line on what a variant's numbers say (the reference: its steps against issue 19's goal)."""
    if s["reference"]:
        ms = s["median_steps"]
        goal = "" if ms is None else (" (the speed goal: at most 8,000 a Table 1 cell: met)" if ms <= 8000
                                      else " (the speed goal: at most 8,000 a Table 1 cell: not met)")
        return f"the reference: median {ms:,.0f} steps{goal}" if ms is not None else "the reference: no steps"
    parts = []
    r = s["median_ratio"]
    if r is not None:
        parts.append(f"{r:.3g} x the steps of {reference}" if r >= 1.0 else f"{1.0 / r:.3g} x fewer steps than {reference}")
    big = s["max_abs_change"]
    if big is None:
        parts.append("no threshold to compare")
    elif big <= rel_tol:
        parts.append("every threshold within rel_tol (the search's tolerance): the same thresholds")
    elif big <= 2.0 * rel_tol:
        parts.append("every threshold within 2 rel_tol (the path-independence test's tolerance): the same thresholds")
    else:
        parts.append(f"thresholds move by up to {100 * big:.3g} % at {s['max_change_cell']}: beyond 2 rel_tol, "
                     "a different answer")
    if s["compared"] < s["cells"] and big is not None:
        parts.append(f"{s['cells'] - s['compared']} cell(s) not compared")
    if s["modes_changed"]:
        parts.append(f"mode changed at {', '.join(s['modes_changed'])}")
    if s["not_ok"]:
        parts.append(f"not ok: {', '.join(s['not_ok'])}")
    return "; ".join(parts)


def _setting(dem):
    return ", ".join(f"{k} = {fmt_cell(v) if not isinstance(v, str) else v}" for k, v in dem.items()) or "(none)"


def summary(config, rows, stats, rel_tol):
    sec = settings(config)
    ref = sec["reference"]
    cells = ", ".join(f"({_shape(s)[0]:g}, {_shape(s)[1]:g})" for s in sec["shapes"])
    lines = ["# The levers of the DEM's step count, each in steps and in threshold change", "",
             "Generated by `snakemake levers --configfile config/levers.yaml` (yade_scripts/studies/levers.py); "
             "per cell in levers.csv.", "",
             f"Cells (f, alpha [deg]) at Re* = {float(sec['re_star']):g}: {cells}. Every variant changes the "
             f"settings named below over those of `{ref}` and nothing else; steps are those of the cell run alone, "
             "settling included; threshold change = tau*_c / tau*_c of "
             f"`{ref}` - 1, on the cells where both have a threshold (rel_tol = {rel_tol:g}).", "",
             f"| variant | lever | setting | median steps | steps / {ref} (median) | median abs threshold change | "
             "largest (cell) | modes changed | reading |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s in stats:
        largest = "" if s["max_abs_change"] is None else f"{fmt_pct(s['max_abs_change'], signed=False)} {s['max_change_cell']}"
        steps = "" if s["median_steps"] is None else f"{s['median_steps']:.0f}"
        ratio = "" if s["median_ratio"] is None else f"{s['median_ratio']:.3f}"
        lines.append(f"| {s['variant']} | {s['lever']} | {_setting(s['dem'])} | {steps} | {ratio} | "
                     f"{fmt_pct(s['median_abs_change'], signed=False)} | {largest} | "
                     f"{len(s['modes_changed'])} of {s['compared']} | {reading(s, rel_tol, ref)} |")
    lines += ["", "Levers with no setting to undo:", ""]
    lines += [f"- **{name}**: {why}." for name, why in NO_SETTING]
    lines += ["", "Wall times are in runs.jsonl only: the machine that ran the study was shared, and the steps are "
              "the deterministic measure of the work (the per-step load, chunk_time = 0, changes the cost of a step "
              "rather than their number; benchmarks/bench_dem.py measures that)."]
    return "\n".join(lines) + "\n"


def figure(stats, path, rel_tol):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    pts = [s for s in stats if s["median_steps"] and s["max_abs_change"] is not None]
    for i, s in enumerate(sorted(pts, key=lambda s: s["median_steps"])):
        y_max, y_med = 100 * s["max_abs_change"], 100 * (s["median_abs_change"] or 0.0)
        marker, color = ("*", "k") if s["reference"] else ("o", "tab:blue")
        ax.plot([s["median_steps"]] * 2, [y_med, y_max], "-", color=color, lw=0.8)
        ax.plot(s["median_steps"], y_max, marker, color=color, ms=9 if s["reference"] else 6)
        ax.plot(s["median_steps"], y_med, "_", color=color, ms=8)
        ax.annotate(s["variant"], (s["median_steps"], y_max), textcoords="offset points", xytext=(4, 4 - 11 * (i % 3)),
                    fontsize=7)  # staggered: variants of nearly the same steps do not print over each other
    ax.axhline(100 * rel_tol, color="tab:green", ls="--", lw=0.8, label="rel_tol")
    ax.axhline(200 * rel_tol, color="tab:orange", ls=":", lw=0.8, label="2 rel_tol")
    ax.axvline(8000, color="tab:red", ls="-.", lw=0.8, label="8,000 steps a Table 1 cell (the speed goal)")
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=100 * rel_tol)  # linear within rel_tol, logarithmic beyond
    top = max([100 * s["max_abs_change"] for s in pts] + [200 * rel_tol])
    ax.set_ylim(-0.05 * rel_tol * 100, top * 4)  # headroom for the labels of the largest changes
    ax.set_xlabel("median steps a cell (settling included)")
    ax.set_ylabel(r"largest $|\Delta\tau^*_c|$ over the cells [%] (tick: median)")
    ax.set_title("Each lever: steps against threshold change")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120, metadata={"Software": None})
    plt.close(fig)


def report(config, records, out_dir):
    sec = settings(config)
    rel_tol = float((config.get("dem") or {}).get("rel_tol", 1e-3))
    rows = rows_of(config, records)
    stats = variant_summary(config, rows)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "levers.csv"), "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, COLUMNS, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: fmt_cell(r.get(k)) for k in COLUMNS})
    with open(os.path.join(out_dir, "summary.md"), "w", encoding="utf-8") as fh:
        fh.write(summary(config, rows, stats, rel_tol))
    figure(stats, os.path.join(out_dir, "levers.png"), rel_tol)
    ref = next(s for s in stats if s["reference"])
    return (f"levers: {len(stats)} variant(s) x {len(sec['shapes'])} cell(s); {sec['reference']}: median "
            f"{fmt_cell(ref['median_steps'])} steps -> {out_dir}")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    return study_main(argv, "yade_scripts.studies.levers", __doc__.split("\n")[0], jobs_of, report,
                      "levers.csv, summary.md and levers.png")


if __name__ == "__main__":
    sys.exit(main())
