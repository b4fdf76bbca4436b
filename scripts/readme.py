"""The numbers in README.md, written from the committed results (never typed by hand).

    .venv/bin/python -m scripts.readme --check     # exit 1 and one line per block that differs
    .venv/bin/python -m scripts.readme --write     # rewrite the blocks (make readme; make study runs it)

README.md holds generated blocks between two markers::

    <!-- BEGIN generated: NAME (python -m scripts.readme) -->
    ...
    <!-- END generated: NAME -->

Each NAME is a function of :data:`BLOCKS` that reads committed files under ``results/`` (and the
study's config) and returns the block's text. ``tests/test_readme_numbers.py`` fails when a block
differs from what its function writes today, so a rerun that changes a number changes the README in
the same commit, or the test says which block is stale.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

import pandas as pd

from scripts.plan import ROOT, study_of

__all__ = ["BLOCKS", "render", "blocks_in", "rewrite", "main"]

README = ROOT / "README.md"
RESULTS = ROOT / "results"
BEGIN = "<!-- BEGIN generated: {name} (python -m scripts.readme) -->"
END = "<!-- END generated: {name} -->"
_BLOCK = re.compile(r"<!-- BEGIN generated: (?P<name>[\w-]+) \(python -m scripts\.readme\) -->\n"
                    r"(?P<body>.*?)<!-- END generated: (?P=name) -->", re.S)


def _pct(x, digits=2):
    return f"{100 * x:+.{digits}f} %"


def _num(x, sig=3):
    """A number with ``sig`` significant digits, as the tables print it."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return ""
    if x == 0:
        return "0"
    if abs(x) < 1e-3:
        return f"{x:.1e}".replace("e-0", "e-")
    return f"{x:.{sig}g}" if abs(x) >= 1 else f"{x:.{max(sig, 1) + int(-math.floor(math.log10(abs(x)))) - 1}f}"


def _wall_times(tables):
    """The DEM cases' wall times [s] with their replica numbers: tables/timings.csv (or, for tables merged
    before it existed, the wall_time_s column of thresholds.csv)."""
    path = tables / "timings.csv"
    df = pd.read_csv(path) if path.exists() else pd.read_csv(tables / "thresholds.csv")
    if "method" in df:
        df = df[df.method == "dem"]
    return df[["replica", "wall_time_s"]].astype(float)


def block_study_size():
    """How big the default study is and what it costs, from its config and tables/timings.csv."""
    study = study_of([])
    cases = study.cases()
    replicas = sum(1 for c in cases.values() if c.replica)
    t = _wall_times(RESULTS / "tables")
    total = t.wall_time_s.sum() / 60
    rep = t[t.replica > 0].wall_time_s.sum() / 60
    return (f"{len(cases)} DEM cases in {len(study.batches())} batches, {replicas} of them the replicas. The run "
            f"times of the cases add up to {total:.1f} core-minutes (`results/tables/timings.csv`), about "
            f"{total / 2:.0f} minutes on this project's 2 cores; the replicas are {100 * rep / total:.0f} % of it "
            f"({rep:.1f} of {total:.1f} core-minutes), so `make study SNAKEMAKE_ARGS='--config \"replicas={{k: 1}}\"'` "
            f"runs each cell once in about {(total - rep) / 2:.0f} minutes (estimated from the case times; into its "
            "own folder, see *Configs*).\n")


def block_sphere_table():
    """The sphere over the whole range: results/tables/shields_comparison.csv."""
    t = pd.read_csv(RESULTS / "tables" / "shields_comparison.csv")
    s = t[(t.f == 1.0) & (t.alpha_deg == 0.0)].sort_values("re_star")
    dem = (s.dem / s.model - 1).abs()
    lam = s[s.re_star <= 1]
    lam_err = (lam.paper_laminar / lam.model - 1).abs().max()
    log = s[s.re_star >= 500]
    log_err = (log.paper_turbulent / log.model - 1).abs().max()
    low = s.loc[s.model.idxmin()]
    lines = [f"- **The sphere across the whole range** (`results/tables/shields_comparison.md`): the DEM equals the "
             f"analytic rolling threshold within {100 * dem.max():.2g} % at every Re*; the continuous profile follows "
             f"the paper's laminar branch to Re* = {lam.re_star.max():g} (within {100 * lam_err:.2g} %) and its log "
             f"law from Re* = {log.re_star.min():g} on (within {100 * log_err:.2g} %), and has its minimum "
             f"{low.model:.2g} at Re* = {low.re_star:g}, where the paper has none:", "",
             "  | Re* | this model | DEM | paper laminar | paper log law | Soulsby-Whitehouse 1997 | Paphitis 2001 | "
             "Cao et al. 2006 | model / S-W | flume points | flume median (5-95 %) |",
             "  |---|---|---|---|---|---|---|---|---|---|---|"]
    for r in s.itertuples():
        flume = f"{r.flume_median:.3f} ({r.flume_q05:.3f}-{r.flume_q95:.3f})" if r.flume_n else ""
        lines.append(f"  | {r.re_star:g} | {r.model:.4f} | {r.dem:.4f} | {_num(r.paper_laminar)} | "
                     f"{_num(r.paper_turbulent)} | {r.soulsby_whitehouse_1997:.3f} | {r.paphitis_2001:.3f} | "
                     f"{r.cao_pender_meng_2006:.3f} | {r.model / r.soulsby_whitehouse_1997:.2f} | {r.flume_n} | "
                     f"{flume} |")
    return "\n".join(lines) + "\n"


def block_replica_spread():
    """The spread of the replicas by shape group: results/tables/replicas.csv."""
    t = pd.read_csv(RESULTS / "tables" / "replicas.csv")
    t = t[t.n > 1]
    groups = [("f = 0.9 and 0.8", t.f >= 0.8), ("f = 0.7 and 0.6", (t.f >= 0.6) & (t.f < 0.8)),
              ("f = 0.5 to 0.25", t.f < 0.6)]
    lines = []
    for label, sel in groups:
        g = t[sel]
        if g.empty:
            lines.append(f"- {label}: one run each (f >= `near_sphere_f`: their spread is below the bisection "
                         "tolerance);")
            continue
        per_re = "; ".join(f"up to {100 * g[g.re_star == r].rel_range.max():.2g} % at Re* = {r:g}"
                           for r in sorted(g.re_star.unique()))
        worst = g.loc[g.rel_range.idxmax()]
        lines.append(f"- {label}: {per_re} (largest: f = {worst.f:g} at {worst.alpha_deg:g} deg, Re* = "
                     f"{worst.re_star:g});")
    return "\n".join(lines) + "\n"


def _capped(v):
    """A quantile as the tables print it: ``> cap`` where it lies above the load cap (inf)."""
    return "> cap" if not math.isfinite(v) else _num(v)


def block_ensemble_table():
    """The ensembles: results/ensemble/ensemble/quantiles.csv."""
    q = pd.read_csv(RESULTS / "ensemble" / "ensemble" / "quantiles.csv")
    q = q.sort_values(["re_star", "bed", "f"], ascending=[True, True, False], kind="stable")

    val = _capped

    lines = ["| bed | f | Re* | realisations (in the sample) | above the cap | no pocket / failed | 5 % | 25 % | "
             "median (95 % interval) | 75 % | 95 % | q95/q05 | modes R / S / SC / M |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in q.itertuples():
        med = val(r.q50)
        if math.isfinite(r.q50) and r.n_planned > 1:
            med += f" ({val(r.q50_lo)}-{val(r.q50_hi)})"
        lines.append(f"| {r.bed} | {r.f:g} | {r.re_star:g} | {r.n_planned} ({r.n_sample}) | {r.n_above_cap} | "
                     f"{r.n_no_pocket} / {r.n_failed} | {val(r.q05)} | {val(r.q25)} | {med} | {val(r.q75)} | "
                     f"{val(r.q95)} | {val(r.q95_over_q05)} | {r.share_R:.2f} / {r.share_S:.2f} / {r.share_SC:.2f} / "
                     f"{r.share_M:.2f} |")
    return "\n".join(lines) + "\n"


def block_natural_table():
    """The natural beds: results/natural_bed/natural/{quantiles,balance,observed_bins}.csv (config/natural_bed.yaml);
    until that study has run, the command that runs it."""
    d = RESULTS / "natural_bed" / "natural"
    if not (d / "quantiles.csv").exists():
        return ("Not run yet: `snakemake natural --configfile config/natural_bed.yaml` (`make results` runs it with the "
                "other shipped studies) writes `results/natural_bed/` and this block (`make readme`).\n")
    q = pd.read_csv(d / "quantiles.csv").sort_values(["re_star", "f", "option"], ascending=[True, False, True],
                                                       kind="stable")
    obs = pd.read_csv(d / "observed_bins.csv")
    flume = obs[(obs.kind == "study") & (obs.source == "flume")].set_index("re_star")
    bal = pd.read_csv(d / "balance.csv")

    val = _capped

    beds = pd.read_csv(d / "beds.csv")
    per = beds.groupby("f").size()
    grains = q.groupby(["f", "re_star", "option"]).n_planned.first()
    def span(x, fmt="{:.0f}"):
        lo, hi = fmt.format(x.min()), fmt.format(x.max())
        return lo if lo == hi else f"{lo}-{hi}"

    wall = beds.deposit_wall_s / 60.0
    lines = [f"{len(beds)} beds ({', '.join(f'{n} of f = {f:g}' for f, n in per.sort_index(ascending=False).items())}; "
             f"{span(beds.n_grains)} grains and {span(beds.n_surface)} surface grains each, porosity "
             f"{span(beds.porosity, '{:.3f}')}), {span(grains)} test grains per shape, Re* and option set; deposit wall "
             f"time per bed (one core, beside other jobs) median {wall.median():.1f} min, {span(wall, '{:.1f}')} min; "
             f"peak memory {beds.peak_rss_mb.max():.0f} MB.", "",
             "| f | Re* | options | grains (no flow; in the sample) | above the cap | cannot rest / failed | 5 % | median (95 % "
             "interval) | 95 % | q95/q05 | flume median, q95/q05 | bed by bed: 5 %, median of the beds (range) | "
             "DEM / balance, median (n) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    across = (pd.read_csv(d / "across_beds.csv").set_index(["f", "re_star", "option"])
              if (d / "across_beds.csv").exists() else None)

    def at_least(v, bound):  # above the cap: the lower bound from each grain's own cap
        return val(v) if math.isfinite(v) or not math.isfinite(bound) else f">= {_num(bound)}"

    for r in q.itertuples():
        fb = flume.loc[r.re_star] if r.re_star in flume.index else None
        b = bal[(bal.f == r.f) & (bal.re_star == r.re_star) & (bal.option == r.option)].ratio_measured.dropna()
        a = across.loc[(r.f, r.re_star, r.option)] if across is not None and (r.f, r.re_star, r.option) in across.index \
            else None
        lines.append(f"| {r.f:g} | {r.re_star:g} | {r.option} | {r.n_planned} ({getattr(r, 'n_no_flow', 0)}; {r.n_sample}) | "
                     f"{r.n_above_cap} | "
                     f"{r.n_no_pocket} / {r.n_failed} | {val(r.q05)} | {val(r.q50)} ({val(r.q50_lo)}-{val(r.q50_hi)}) | "
                     f"{at_least(r.q95, getattr(r, 'q95_at_least', math.nan))} | "
                     f"{at_least(r.q95_over_q05, getattr(r, 'q95_over_q05_at_least', math.nan))} | "
                     + (f"{_num(fb['median'])}, {_num(fb.q95_over_q05)}" if fb is not None else "") + " | "
                     + (f"{_num(a.q05_median)} ({_num(a.q05_min)}-{_num(a.q05_max)})" if a is not None else "") + " | "
                     + (f"{_num(float(b.median()))} ({len(b)})" if len(b) else "") + " |")
    return "\n".join(lines) + "\n"


KIND = {"analytic_rolling": "analytic rolling", "clump_finest": "finest clump",
        "clump_richardson": "clump extrapolated in N"}


def block_convergence_table():
    """What the default DEM settings buy: results/convergence/error_vs_runtime.csv."""
    t = pd.read_csv(RESULTS / "convergence" / "error_vs_runtime.csv")
    d = t[t.is_default].drop_duplicates("case")
    lines = ["| case | error of the defaults | reference | wall time, one core |", "|---|---|---|---|"]
    for r in d.itertuples():
        label = f"f = {r.f:g}" if r.f == 1 else f"f = {r.f:g}, alpha = {r.alpha_deg:g} deg"
        if r.status == "rotated":
            label += " (settles elsewhere)"
        ref = KIND.get(r.reference_kind, r.reference_kind)
        if isinstance(r.reference_uncertainty, float) and math.isfinite(r.reference_uncertainty) and r.reference:
            ref += f" (+-{100 * r.reference_uncertainty / r.reference:.2g} %)"
        lines.append(f"| {label} | {_pct(r.rel_error)} | {ref} | {r.wall_time_s:.2g} s |")
    return "\n".join(lines) + "\n"


def block_speed_table():
    """The DEM speed goals: the goals table of results/dem/bench_dem.md (make bench, benchmarks/bench_dem.py)."""
    path = RESULTS / "dem" / "bench_dem.md"
    if not path.exists():
        return "Not measured yet: `make bench` (`snakemake bench`) writes `results/dem/bench_dem.md` and this block.\n"
    text = path.read_text()
    rows = [line for line in text.splitlines() if line.startswith("|")]
    goals = rows[:rows.index(next(r for r in rows[2:] if r.startswith("| engine")))] if any(
        r.startswith("| engine") for r in rows) else rows
    return "\n".join(goals) + "\n"


def block_levers():
    """Each lever of the step count undone on its own: the variants table of results/levers/summary.md
    (snakemake levers --configfile config/levers.yaml, yade_scripts/studies/levers.py), its reading left out."""
    rows = [line for line in (RESULTS / "levers" / "summary.md").read_text().splitlines() if line.startswith("|")]
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows[:next(
        (i for i, r in enumerate(rows) if i > 1 and not r.startswith("| ")), len(rows))]]
    keep = [i for i, name in enumerate(cells[0]) if name != "reading"]
    return "\n".join("| " + " | ".join(c[i] for i in keep) + " |" for c in cells) + "\n"


def _dem_cells(tables, re_star):
    """The DEM table cells at re_star (replica 0) of a thresholds.csv, one row per (f, alpha)."""
    d = pd.read_csv(tables / "thresholds.csv")
    d = d[(d.method == "dem") & (d.replica == 0) & (d.re_star == re_star) & (d.yaw_deg == 0)]
    return d


def block_table1_summary():
    """The DEM against the paper's Table 1 (Re* = 1), from results/tables/thresholds.csv."""
    from analytic.paper_data import compare_with_table1

    d = _dem_cells(RESULTS / "tables", 1.0)
    agree = differ = rotated = 0
    ratios = []
    for r in d.itertuples():
        c = compare_with_table1(r.f, r.alpha_deg, None if pd.isna(r.tau_star) else float(r.tau_star), r.mode)
        if c is None:
            continue
        if r.status == "rotated":
            rotated += 1
            continue
        if r.status != "ok":
            continue
        agree += bool(c["mode_agrees"])
        differ += not c["mode_agrees"]
        if not c["paper_ocr_damaged"]:
            ratios.append(1.0 + c["rel_diff"])
    an = pd.read_csv(RESULTS / "tables" / "thresholds.csv")
    an = an[(an.method == "analytic") & (an.re_star == 1.0)].set_index(["f", "alpha_deg"]).tau_rolling
    rolling = d[(d["mode"] == "R") & (d.status == "ok") & (d.n_trapped == 0)]
    dev = (rolling.tau_star.to_numpy() / an.loc[list(zip(rolling.f, rolling.alpha_deg))].to_numpy() - 1.0)
    dev = pd.Series(dev).abs()
    ratios.sort()
    med = ratios[len(ratios) // 2]
    return (f"Against the paper cell by cell (`results/figures/parity_table1.png`): {agree} cells agree in mode and "
            f"{differ} differ; {rotated} flat grains at 25-35 deg settle at another inclination under their own weight "
            f"(their thresholds are those of the settled grain, shown as `@ x deg` and counted apart). The DEM "
            f"threshold over the paper's has median {med:.3f} and range {ratios[0]:.3f}-{ratios[-1]:.3f} over the "
            f"{len(ratios)} cells the OCR left readable; the {len(rolling)} cells that roll out without a trapped move "
            f"equal the analytic rolling threshold within {100 * dev.max():.2f} %.\n")


def block_crosscheck():
    """YADE against LIGGGHTS on the same cells: results/crosscheck/crosscheck.csv (snakemake crosscheck)."""
    d = pd.read_csv(RESULTS / "crosscheck" / "crosscheck.csv")
    both = d.dropna(subset=["yade_tau", "liggghts_tau"])
    ratio = both.liggghts_over_yade
    rolling = both[both.goal.str.startswith("rolling")]
    lines = ["| f | alpha [deg] | YADE tau*_c | mode | LIGGGHTS tau*_c | mode | LIGGGHTS / YADE | goal met |",
             "|---|---|---|---|---|---|---|---|"]
    for r in d.itertuples():
        def t(v, status):
            return _num(float(v), 4) if not pd.isna(v) else status
        lines.append(f"| {r.f:g} | {r.alpha_deg:g} | {t(r.yade_tau, r.yade_status)} | {r.yade_mode} | "
                     f"{t(r.liggghts_tau, r.liggghts_status)} | {r.liggghts_mode} | "
                     f"{'' if pd.isna(r.liggghts_over_yade) else f'{r.liggghts_over_yade:.4f}'} | "
                     f"{'yes' if r.agree is True or r.agree == 'true' else 'no'} |")
    us_y, us_l = d.yade_us_per_step.median(), d.liggghts_us_per_step.median()
    return ("\n".join(lines) + "\n\n" +
            f"{int((d.agree.astype(str) == 'True').sum() + (d.agree.astype(str) == 'true').sum())} of {len(d)} cells meet "
            f"their goal (rolling cells within 2 rel_tol, the others within their replica spread, with the same mode); "
            f"LIGGGHTS / YADE has median {ratio.median():.4f} (range {ratio.min():.4f}-{ratio.max():.4f}); the "
            f"{len(rolling)} rolling cells differ by at most {100 * (rolling.liggghts_over_yade - 1).abs().max():.3f} %. "
            f"A step of the protocol costs {us_y:.1f} us in YADE and {us_l:.1f} us in LIGGGHTS (medians over the cells).\n")


def block_fluids_summary():
    """Air against water on the Table 1 grid: results/fluids/air_water.csv (snakemake fluids)."""
    d = pd.read_csv(RESULTS / "fluids" / "air_water.csv")
    lines = []
    for re_star, g in d.groupby("re_star"):
        r = g.water_over_air.dropna()
        same = int((g.air_mode == g.water_mode).sum())
        lines.append(f"  - Re* = {re_star:g}: water / air median {r.median():.4f}, range {r.min():.4f}-{r.max():.4f} "
                     f"over {len(r)} cells with a threshold in both; the same mode in {same} of {len(g)};")
    return "\n".join(lines) + "\n"


def block_water_summary():
    """The default study in water against air, case by case (results/water/tables against results/tables)."""
    air = pd.read_csv(RESULTS / "tables" / "thresholds.csv")
    water = pd.read_csv(RESULTS / "water" / "tables" / "thresholds.csv")
    key = ["f", "alpha_deg", "yaw_deg", "re_star", "replica"]
    a = air[air.method == "dem"]
    w = water[water.method == "dem"]
    j = a.merge(w, on=key, suffixes=("_air", "_water"), how="inner").set_index(key)
    ok = j[j.status_air.isin(["ok", "rotated"]) & j.status_water.isin(["ok", "rotated"])]
    ratio = ok.tau_star_water / ok.tau_star_air
    sphere = ratio[ok.index.get_level_values("f") == 1.0]
    low = ratio[ok.index.get_level_values("re_star") == 0.01]
    rest = ratio[ok.index.get_level_values("re_star") > 0.01]
    flat = ok[(ok.index.get_level_values("re_star") == 0.01) & (ok.index.get_level_values("f") <= 0.5)]
    moved = int((flat.mode_air != flat.mode_water).sum())
    bad = w[~w.status.isin(["ok", "rotated"])]
    out = (f"  from Re* = 0.1 to 1e4 the DEM's water/air ratio lies in {rest.min():.3f}-{rest.max():.3f} (median "
           f"{rest.median():.3f}; the sphere {sphere.min():.4f}-{sphere.max():.4f}); at Re* = 0.01 in "
           f"{low.min():.2f}-{low.max():.2f}, where {moved} of the {len(flat)} flat-grain cases (f <= 0.5) move in "
           f"another mode in water: a grain that small is overdamped in water (its response time "
           f"(rho_s + rho_f/2) d^2 / (18 mu) is a small fraction of sqrt(a/g)), creeps along the static balance and "
           f"never gains the momentum that seats an air grain in a new position. ")
    if len(bad):
        out += (f"{len(bad)} water cases ended without a threshold, each recorded with its status "
                f"({', '.join(f'{k} {v}' for k, v in bad.status.value_counts().items())}).")
    else:
        out += "Every water case found a threshold."
    return out + "\n"


def block_stability_summary():
    """The stiff and extreme cases: results/stability/report.csv (snakemake stability)."""
    d = pd.read_csv(RESULTS / "stability" / "report.csv")
    fin = d[d.finished.astype(str).str.lower() == "true"]
    stopped = d[d.finished.astype(str).str.lower() != "true"]
    out = [f"{len(fin)} of the {len(d)} cases finish;"]
    for r in stopped.itertuples():
        out.append(f" {r.case} at {r.kn_multiplier:g}x stiffness ended `{r.status}`: {str(r.reason).split(':')[0]};")
    spread = d.dropna(subset=["spread_across_stiffness"]).groupby("case").spread_across_stiffness.first()
    out.append(" the threshold moves by " + ", ".join(f"{100 * v:.2f} % ({k})" for k, v in spread.items())
               + " over the stiffness decades;")
    out.append(f" the largest overlap is {d.max_overlap_ratio.max():.3g} of the smallest member radius; a grain held "
               f"at rest drifts by at most {d.rest_drift_over_a.max():.2g} a;")
    small = d[d.group == "small_grain"]
    if len(small) and small.rel_diff_reference.notna().any():
        out.append(f" the smallest grain (a = {small.a.min():g} m) gives the thresholds of a = 1e-3 m within "
                   f"{100 * small.rel_diff_reference.abs().max():.2g} %.")
    return "".join(out) + "\n"


def _ensemble():
    return RESULTS / "ensemble" / "ensemble"


def block_ensemble_run():
    """What the shipped ensemble ran and what it cost: realisations.csv."""
    d = pd.read_csv(_ensemble() / "realisations.csv")
    per = d.groupby(["bed"]).wall_time_s.mean()
    total = d.wall_time_s.sum() / 3600
    n = d.groupby(["bed", "f", "re_star"]).size()
    return (f"{len(d)} DEM cases ({int(n.max())} realisations per shape, Re* and bed; the sphere on the row has one), "
            f"{total:.2f} core-hours by the realisations' own wall times (on average "
            + ", ".join(f"{v:.2f} s a case on the {k}" for k, v in per.items())
            + f"), about {60 * total / 2:.0f} minutes on 2 cores.\n")


def block_ensemble_notes():
    """What the ensemble says: quantiles.csv, flume_bins.csv, pocket.csv, convergence.csv, realisations.csv."""
    q = pd.read_csv(_ensemble() / "quantiles.csv")
    fl = pd.read_csv(_ensemble() / "flume_bins.csv")
    pk = pd.read_csv(_ensemble() / "pocket.csv")
    conv = pd.read_csv(_ensemble() / "convergence.csv")
    real = pd.read_csv(_ensemble() / "realisations.csv")
    out = []
    rnd = q[q.bed == "random"]

    def span(s):
        v = pd.to_numeric(s, errors="coerce")
        return "> cap" if (v.isna() | v.abs().eq(float("inf"))).any() else f"{_num(v.min())}-{_num(v.max())}"

    spread = ", ".join(f"f = {f:g}: {span(g.q95_over_q05)}" for f, g in rnd.groupby("f", sort=False))
    flume = ", ".join(f"{_num(r.q95_over_q05)} (Re* = {r.re_star:g}, {int(r.n)} points)" for r in fl.itertuples()
                      if "q95_over_q05" in fl and pd.notna(r.q95_over_q05))
    out.append(f"- **Scatter on the random bed**: q95/q05 is {spread}, against {flume} for the flume compilation in the "
               f"same bins.")
    sph = rnd[rnd.f == 1.0]
    med = ", ".join(f"{_num(r.q50)} (Re* = {r.re_star:g})" for r in sph.itertuples())
    fmed = ", ".join(f"{_num(r.median)} (Re* = {r.re_star:g})" for r in fl.itertuples())
    out.append(f"- **The sphere's median** on the random bed is {med}; the flume medians in those bins are {fmed}.")
    if "spearman_pivot_angle_deg" in pk:
        r = pk[pk.bed == "random"]
        out.append(f"- **The pocket explains much of it**: on the random bed tau*_c rises with the pivot angle (Spearman "
                   f"{_num(r.spearman_pivot_angle_deg.min(), 2)} to {_num(r.spearman_pivot_angle_deg.max(), 2)}) and "
                   f"falls with the protrusion above the mean bed top ({_num(r.spearman_protrusion_over_a.min(), 2)} to "
                   f"{_num(r.spearman_protrusion_over_a.max(), 2)}): the grain-scale picture of Kirchner et al. (1990), "
                   "from pockets the grain found (`pocket.csv`, `figures/ensemble_pocket.png`).")
    cap = q[q.n_above_cap > 0]
    if len(cap):
        out.append("- **Above the cap**: " + ", ".join(f"{int(r.n_above_cap)} of {int(r.n_planned)} ({r.bed}, f = "
                                                        f"{r.f:g}, Re* = {r.re_star:g})" for r in cap.itertuples())
                   + " did not pass below the cap; they stay in the sample as censored.")
    counts = real.status.value_counts()
    others = {k: int(v) for k, v in counts.items() if k not in ("ok", "rotated")}
    out.append("- **Counted, not dropped**: " + (", ".join(f"{v} `{k}`" for k, v in others.items()) if others
                                                 else "every realisation found a threshold")
               + f" of {len(real)}; each quantile says on how many realisations it rests.")
    last = conv.sort_values("n").groupby(["bed", "f", "re_star"]).tail(1)
    judged = [c for c in ("q05", "q50", "q95") if f"{c}_converged" in last]
    if judged:
        ok = sum(int(last[f"{c}_converged"].astype(str).str.lower().eq("true").sum()) for c in judged)
        miss = pd.concat([last.loc[~last[f"{c}_converged"].astype(str).str.lower().eq("true"), f"{c}_n_needed"]
                          for c in judged]).dropna()
        miss = miss[miss > 0]
        out.append(f"- **Convergence with N** (`convergence.csv`, `figures/ensemble_convergence.png`): {ok} of "
                   f"{len(judged) * len(last)} judged quantiles meet the rule (less than 2 % from N/2 to N, bootstrap "
                   f"95 % interval narrower than 5 %)"
                   + (f"; by their intervals' 1/sqrt(N) the others would need N = {int(miss.min())} to "
                      f"{int(miss.max())} (median {int(miss.median())}) realisations per shape, Re* and bed."
                      if len(miss) else "."))
    return "\n".join(out) + "\n"


#: The generated blocks, by name.
BLOCKS = {"study-size": block_study_size, "sphere-table": block_sphere_table, "replica-spread": block_replica_spread,
          "ensemble-table": block_ensemble_table, "natural-table": block_natural_table,
          "convergence-table": block_convergence_table,
          "speed-table": block_speed_table, "levers": block_levers, "table1-summary": block_table1_summary, "crosscheck": block_crosscheck,
          "fluids-summary": block_fluids_summary, "water-summary": block_water_summary,
          "stability-summary": block_stability_summary, "ensemble-run": block_ensemble_run,
          "ensemble-notes": block_ensemble_notes}


def blocks_in(text) -> dict:
    """``{name: body}`` of the generated blocks of a text."""
    return {m["name"]: m["body"] for m in _BLOCK.finditer(text)}


def render(text, blocks=None) -> str:
    """The text with every generated block rewritten by its function (an unknown name is an error)."""
    blocks = BLOCKS if blocks is None else blocks

    def sub(m):
        name = m["name"]
        if name not in blocks:
            raise KeyError(f"README.md: generated block {name!r} has no function in scripts/readme.py")
        return f"{BEGIN.format(name=name)}\n{blocks[name]()}{END.format(name=name)}"

    return _BLOCK.sub(sub, text)


def rewrite(path=README, check=False):
    """Rewrite (or, ``check``, compare) the generated blocks of ``path``; returns the names that differ."""
    text = Path(path).read_text(encoding="utf-8")
    new = render(text)
    old_blocks, new_blocks = blocks_in(text), blocks_in(new)
    stale = [n for n in new_blocks if old_blocks.get(n) != new_blocks[n]]
    if not check and new != text:
        Path(path).write_text(new, encoding="utf-8")
    return stale


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scripts.readme", description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--check", action="store_true", help="exit 1 if a generated block differs from the results")
    g.add_argument("--write", action="store_true", help="rewrite the generated blocks from the results")
    args = p.parse_args(argv)
    stale = rewrite(check=args.check)
    for name in stale:
        print(f"README.md: generated block {name!r} {'differs from' if args.check else 'rewritten from'} the "
              "committed results (python -m scripts.readme --write)", file=sys.stderr)
    return 1 if (args.check and stale) else 0


if __name__ == "__main__":
    sys.exit(main())
