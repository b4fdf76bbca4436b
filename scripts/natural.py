"""The grains of deposited beds tested in place: realisations, quantiles with bootstrap intervals, convergence,
the per-grain force balance, and the figures.

    .venv/bin/python -m scripts.natural merge --config CFG --batches B1.jsonl ... --beds DIR/beds.csv --out-dir DIR
    .venv/bin/python -m scripts.natural figures --config CFG --out-dir DIR --figures-dir FIGS [--reference Q.csv]

``merge`` writes

- ``realisations.csv``: one row per planned test grain, option set and Re*, whatever happened to it: the bed,
  the pick and the grain, the status, tau*_c on the bed's D50 (``tau_star``, the basis of the flume data) and on
  the grain's own d_eq, the mode, the pocket (the statistics' pivot angle, protrusion and exposed fraction
  above the datum; the DEM's settled pivot), the analytic balance of the measured pocket and of the settled
  one, how far the grain moved while it settled, the cost;
- ``quantiles.csv``: per shape, Re* and option set, the counts (planned, with a threshold, above the cap,
  cannot rest, failed), the 5, 25, 50, 75 and 95 % quantiles of tau*_c (D50) with bootstrap 95 % intervals,
  q95/q05 (and, where q95 is above the cap, the lower bounds ``q95_at_least`` and ``q95_over_q05_at_least``:
  :func:`with_censored_bounds`) and the mode shares (the rules of :mod:`scripts.ensemble`: a grain above the cap stays in the
  sample as censored, one that cannot rest or failed is counted but has no threshold);
- ``bed_quantiles.csv``: the 5, 25 and 50 % quantiles of each bed's own test grains (each bed as one flume bed),
  with bootstrap intervals; ``across_beds.csv``: each of these across the beds (median, smallest, largest, their
  ratio, the median over the flume median of its Re*);
- ``convergence.csv``: the same quantiles over the first N test grains (the beds taken in turn: pick 0 of
  every bed, then pick 1, ...), with the convergence rule at the full N (:mod:`scripts.ensemble`);
- ``balance.csv``: per grain with a threshold, the DEM's tau*_c beside the analytic pivot-angle balance
  (:func:`analytic.pocket.rolling_threshold`, the same drag, lift, datum and shelter) of the pocket the bed's
  statistics measured and of the one the DEM grain settled in, and their ratios;
- ``observed_bins.csv``: the flume and field compilations (data/observations) in half-decade bins of Re*
  and in the bin Re*/sqrt(3) to Re* sqrt(3) of each Re* of the study: counts, quantiles, medians;
- ``summary.md``: all of it in words and tables.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from scripts.ensemble import (ABOVE_CAP, JUDGED, MODES, NO_POCKET, QNAMES, _fmt, _md, convergence_table,
                              quantile_table)
from scripts.plan import study_of
from yade_scripts.engine.record import WITH_THRESHOLD, read_jsonl

KEYS = ("f", "re_star", "option")
#: A grain in place on which the flow exerts no force at any load (all of it below the profile's start or in the
#: shelter): not a test of the flow's threshold. The exposure rule keeps the surface grains the flow reaches;
#: these are counted (``n_no_flow``) and left out of the sample, as a grain without a pocket is.
NO_FLOW = ("no-flow",)


def shape_label(f) -> str:
    return "sphere" if f == 1.0 else f"f = {f:g}"


def realisations(study, batch_files) -> pd.DataFrame:
    """One row per planned test grain, option set and Re* (a missing record: status ``missing``)."""
    records = {}
    for path in batch_files:
        for rec in read_jsonl(path):
            records[rec.get("case")] = rec
    nat = study.natural
    beds = sorted(nat.beds)
    rank = {b: sorted(x for x in beds if nat.bed_f(x) == nat.bed_f(b)).index(b) for b in beds}
    n_of = {f: sum(1 for b in beds if nat.bed_f(b) == f) for f in {nat.bed_f(b) for b in beds}}
    rows = []
    for c in nat.cases():
        row = {"case": c.name, "bed": c.bed, "bed_seed": c.bed_seed, "f": c.f, "shape": shape_label(c.f),
               "option": c.option, "pick": c.index, "re_star": c.re_star,
               "index": c.index * n_of[c.f] + rank[c.bed]}  # the beds in turn: the order of the convergence in N
        rec = records.get(c.name)
        if rec is None:
            rows.append({**row, "status": "missing", "reason": "no record"})
            continue
        n = rec.get("natural") or {}
        d = n.get("d_over_d50") or math.nan
        st = n.get("stats") or {}
        datum = (n.get("options") or {}).get("datum", "")
        meas = (n.get("analytic_measured_pocket") or {}).get("tau_star_c")
        settled = (rec.get("analytic_pocket") or {}).get("tau_star_c")
        pocket = rec.get("pocket") or {}
        tau = rec.get("tau_star_c")

        def d50(x):
            return math.nan if x is None else float(x) * d

        rows.append({**row, "status": rec.get("status", "failed"), "reason": rec.get("reason") or "",
                     "grain": n.get("grain"), "d_over_d50": d, "tau_star": d50(tau) if rec.get("status") in WITH_THRESHOLD
                     else math.nan, "tau_star_grain": math.nan if tau is None else float(tau),
                     "tau_lower_bound": d50(rec.get("tau_star_lo")),
                     "tau_cap": d50(cap_of(rec.get("reason"))) if rec.get("status") in ABOVE_CAP else math.nan,
                     "mode": rec.get("mode") or "none",
                     "datum": datum, "shelter": (n.get("options") or {}).get("shelter", ""),
                     "members": (n.get("options") or {}).get("members", ""),
                     "pivot_angle_deg": st.get("pivot_angle_deg"), "pivot_angle_x_deg": st.get("pivot_angle_x_deg"),
                     "support": st.get("support"), "protrusion_over_d": st.get(f"protrusion_{datum}_over_d"),
                     "exposed_fraction": st.get(f"exposed_fraction_{datum}"),
                     "dem_pivot_angle_deg": pocket.get("pivot_angle_deg"), "n_contacts": pocket.get("n_contacts"),
                     "analytic_measured": d50(meas), "analytic_settled": d50(settled),
                     "moved_from_deposit_over_a": (rec.get("settled") or {}).get("moved_from_deposit_over_a"),
                     "lift_over_a": n.get("lift_over_a"), "n_trapped": rec.get("n_trapped"), "steps": rec.get("steps"),
                     "wall_time_s": rec.get("total_wall_time_s", rec.get("wall_time_s"))})
    return pd.DataFrame(rows)


_CAP_REASON = re.compile(r"below the cap tau\* = ([0-9.eE+-]+)")
#: The cap in a record's reason is printed to 4 significant digits: read as a lower bound, it is taken this much
#: lower (half a unit of the 4th digit, relative), so it never exceeds the load the grain withstood.
CAP_PRINT_REL = 5e-4


def cap_of(reason) -> float | None:
    """The load cap of a grain that did not pass below it, from its record's reason (``no passage below the cap
    tau* = X``, on the grain's own d_eq as the record's tau*), lowered by the print precision: a lower bound of
    its threshold. None for any other reason.

    >>> round(cap_of("no passage below the cap tau* = 725.4"), 2), cap_of("passed")
    (725.04, None)
    """
    m = _CAP_REASON.search(reason or "")
    return float(m.group(1)) * (1.0 - CAP_PRINT_REL) if m else None


def with_censored_bounds(qt, reached) -> pd.DataFrame:
    """``qt`` with ``q95_at_least`` and ``q95_over_q05_at_least``: where q95 is above the cap, the q95 of the sample
    with each grain above it at its own cap (``tau_cap``, the load it withstood), which no true q95 is below (a
    censored value is replaced by a lower bound of it, and a quantile does not fall when values rise); where q95
    has a value, the same value. So the spread of a group with grains above the cap is at least the ratio given."""
    if qt.empty:
        return qt
    from scripts.ensemble import quantiles

    rows = []
    for key, g in reached.groupby(list(KEYS), sort=True):
        t = g.tau_star[g.status.isin(WITH_THRESHOLD)].astype(float).to_numpy()
        caps = g.tau_cap[g.status.isin(ABOVE_CAP)].astype(float).to_numpy()
        caps = np.where(np.isfinite(caps), caps, np.inf)  # a cap that could not be read: no bound from it
        q = quantiles(np.concatenate([t, caps]))
        rows.append({**dict(zip(KEYS, key)), "q95_bound": q[4]})
    b = pd.DataFrame(rows)
    qt = qt.merge(b, on=list(KEYS), how="left")
    q95 = qt.q95.astype(float)
    bound = np.where(np.isfinite(q95), q95, qt.pop("q95_bound").astype(float))
    at = qt.columns.get_loc("q95_over_q05") + 1
    qt.insert(at, "q95_at_least", bound)
    with np.errstate(divide="ignore", invalid="ignore"):
        qt.insert(at + 1, "q95_over_q05_at_least", np.where(qt.q05.astype(float) > 0, bound / qt.q05.astype(float),
                                                            np.nan))
    return qt


#: The per-bed quantiles: each bed's surface grains as one flume bed, its quantiles its thresholds at which that
#: share of its grains the flow reaches has passed.
BED_QUANTILES = ("q05", "q25", "q50")


def bed_table(reached, n_boot, seed) -> pd.DataFrame:
    """Per bed, shape, Re* and option set: the quantiles of tau*_c over the bed's own test grains the flow reaches
    (the rules of the quantile table: a grain above the cap censored), with bootstrap intervals."""
    keys = ("bed", "bed_seed") + KEYS
    t = quantile_table(reached, n_boot, seed, keys=keys)
    cols = list(keys) + ["n_planned", "n_sample", "n_above_cap"] + [f"{q}{s}" for q in BED_QUANTILES
                                                                     for s in ("", "_lo", "_hi")]
    return t[[c for c in cols if c in t]]


def across_beds(bt, obs, n_boot=1000, seed=1) -> pd.DataFrame:
    """Per shape, Re* and option set, each per-bed quantile across the beds: the median over the beds with its
    bootstrap 95 % interval over the beds (``_median_lo``, ``_median_hi``) and the beds that interval's width says
    the convergence rule's 5 % needs (``_beds_needed``, the width falling as 1/sqrt(n)), the smallest and largest,
    their ratio (the spread of the beds, as the flume data's spread is over experiments, each one bed), and the
    median over the flume median of the bin of that Re*."""
    from scripts.ensemble import CONVERGED_WIDTH

    rows = []
    rng = np.random.default_rng(seed)
    flume = obs[(obs.kind == "study") & (obs.source == "flume")] if len(obs) else obs
    for key, g in bt.groupby(list(KEYS), sort=True):
        row = {**dict(zip(KEYS, key)), "n_beds": int(len(g))}
        fb = flume[flume.re_star == key[1]] if len(flume) else flume
        fmed = float(fb["median"].iloc[0]) if len(fb) else math.nan
        for q in BED_QUANTILES:
            v = g[q].astype(float).to_numpy()
            med = float(np.median(v)) if len(v) else math.nan  # +inf where more than half the beds are above it
            lo, hi = (float(v.min()), float(v.max())) if len(v) else (math.nan, math.nan)
            if len(v) >= 2:
                boot = np.median(v[rng.integers(0, len(v), size=(n_boot, len(v)))], axis=1)
                b_lo, b_hi = np.percentile(boot, [2.5, 97.5], method="inverted_cdf")
            else:
                b_lo = b_hi = math.nan
            width = (b_hi - b_lo) / med if np.isfinite(med) and med > 0 and np.isfinite(b_hi) else math.nan
            row[f"{q}_median"], row[f"{q}_median_lo"], row[f"{q}_median_hi"] = med, float(b_lo), float(b_hi)
            row[f"{q}_beds_needed"] = (int(np.ceil(len(v) * (width / CONVERGED_WIDTH) ** 2)) if np.isfinite(width)
                                       else math.nan)
            row[f"{q}_min"], row[f"{q}_max"] = lo, hi
            row[f"{q}_max_over_min"] = hi / lo if lo > 0 and np.isfinite(hi) else (math.inf if lo > 0 else math.nan)
            row[f"{q}_median_over_flume"] = med / fmed if fmed > 0 else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def with_no_flow(qt, real) -> pd.DataFrame:
    """The quantile table of the grains the flow reaches, with ``n_planned`` of all the group's grains and
    ``n_no_flow`` beside it (the grains it does not reach)."""
    if qt.empty:
        return qt
    counts = real.groupby(list(KEYS)).agg(n_all=("status", "size"),
                                          n_no_flow=("status", lambda x: int(x.isin(NO_FLOW).sum()))).reset_index()
    qt = qt.merge(counts, on=list(KEYS), how="left")
    qt["n_planned"] = qt.pop("n_all").astype(int)
    at = qt.columns.get_loc("n_planned") + 1
    qt.insert(at, "n_no_flow", qt.pop("n_no_flow").astype(int))
    return qt


def with_options(df, nat) -> pd.DataFrame:
    """``df`` (one row per option set and group) with the option set's shelter, datum, roughness and members
    as columns beside its name, so every row says which it used."""
    if df.empty:
        return df
    df = df.copy()
    at = df.columns.get_loc("option") + 1
    for k, name in enumerate(("shelter", "datum", "ks_basis", "ks_factor", "members", "reach")):
        df.insert(at + k, name, [getattr(nat.options[o], name) for o in df.option])
    return df


def balance_table(real) -> pd.DataFrame:
    """Per grain with a threshold: DEM against the analytic balance of the measured and of the settled pocket."""
    ok = real[real.status.isin(WITH_THRESHOLD)].copy()
    cols = ["case", "bed", "f", "shape", "re_star", "option", "shelter", "datum", "pick", "grain", "status", "mode",
            "tau_star",
            "analytic_measured", "analytic_settled", "pivot_angle_deg", "dem_pivot_angle_deg", "protrusion_over_d",
            "exposed_fraction", "n_trapped", "moved_from_deposit_over_a"]
    for c in cols:
        if c not in ok:
            ok[c] = np.nan
    ok = ok[cols]
    with np.errstate(divide="ignore", invalid="ignore"):
        m = ok.analytic_measured.astype(float).where(ok.analytic_measured.astype(float) > 0)
        s = ok.analytic_settled.astype(float).where(ok.analytic_settled.astype(float) > 0)
        ok["ratio_measured"] = ok.tau_star.astype(float) / m
        ok["ratio_settled"] = ok.tau_star.astype(float) / s
    return ok.reset_index(drop=True)


def option_effects(real, options) -> pd.DataFrame:
    """Each option set against the first (the default), grain by grain: per shape and Re*, over the grains with a
    threshold under both, the quantiles of the ratio tau*_c(option) / tau*_c(first), and how the statuses move
    (the sample of each set differs: a grain the flow does not reach under one can be reached under another)."""
    first = options[0]
    rows = []
    key = ["bed", "pick", "re_star"]
    for (f, r), g in real.groupby(["f", "re_star"], sort=True):
        base = g[g.option == first].set_index(key)
        for o in options[1:]:
            h = g[g.option == o].set_index(key)
            j = base.join(h, lsuffix="_base", rsuffix="_opt", how="inner")
            both = j[j.status_base.isin(WITH_THRESHOLD) & j.status_opt.isin(WITH_THRESHOLD)]
            ratio = (both.tau_star_opt / both.tau_star_base).replace([np.inf, -np.inf], np.nan).dropna()
            q = ratio.quantile([0.05, 0.5, 0.95]) if len(ratio) else pd.Series([np.nan] * 3)
            rows.append({"f": f, "re_star": r, "option": o, "against": first, "n_paired": int(len(ratio)),
                         "ratio_q05": float(q.iloc[0]), "ratio_q50": float(q.iloc[1]), "ratio_q95": float(q.iloc[2]),
                         "share_lower": float((ratio < 1.0).mean()) if len(ratio) else np.nan,
                         "no_flow_base": int((j.status_base == "no-flow").sum()),
                         "no_flow_opt": int((j.status_opt == "no-flow").sum()),
                         "reached_by_opt_only": int(((j.status_base == "no-flow") & (j.status_opt != "no-flow")).sum())})
    return pd.DataFrame(rows)


def balance_summary(bal) -> pd.DataFrame:
    """Quantiles of the DEM / analytic ratio (measured pocket) per shape, Re* and option set."""
    rows = []
    for key, g in bal.groupby(list(KEYS), sort=True):
        r = g.ratio_measured.replace([np.inf, -np.inf], np.nan).dropna()
        q = r.quantile([0.05, 0.25, 0.5, 0.75, 0.95]) if len(r) else pd.Series([np.nan] * 5)
        rows.append({**dict(zip(KEYS, key)), "n": int(len(g)), "n_ratio": int(len(r)),
                     **{f"ratio_{k}": float(v) for k, v in zip(QNAMES, q)},
                     "within_10pc": float(((r - 1.0).abs() <= 0.1).mean()) if len(r) else np.nan,
                     "above_1": float((r > 1.0).mean()) if len(r) else np.nan,
                     "no_balance": int(len(g) - len(r))})
    return pd.DataFrame(rows)


#: Half-decade bins of Re* for the observations on the figure.
BIN_EDGES = 10.0 ** np.arange(-1.0, 5.5 + 1e-9, 0.5)


def observed_bins(re_stars) -> pd.DataFrame:
    """The flume and field compilations binned by Re* (half decades), and in the bin Re*/sqrt(3) to Re* sqrt(3)
    of each Re* of the study (``kind`` ``study``)."""
    from scripts.observations import binned, field_points, flume_points

    out = []
    for source, pts in (("flume", flume_points()), ("field", field_points())):
        b = binned(pts, BIN_EDGES)
        b.insert(0, "kind", "half-decade")
        b.insert(0, "source", source)
        out.append(b[b.n > 0])
        for r in re_stars:
            s = binned(pts, [r / math.sqrt(3.0), r * math.sqrt(3.0)])
            s.insert(0, "kind", "study")
            s.insert(0, "source", source)
            s["re_star"] = r
            out.append(s)
    return pd.concat(out, ignore_index=True)


def summary(study, real, qt, conv, bal, bsum, obs, beds, ab=None) -> str:
    nat = study.natural
    opts = "; ".join(f"`{k}`: " + ", ".join(f"{a} {v}" for a, v in o.as_dict().items()) for k, o in nat.options.items())
    lines = [
        "# Surface grains of deposited beds tested in place",
        "",
        f"Generated by `scripts/natural.py merge` from the study config: {len(nat.beds)} deposited beds "
        f"({', '.join(sorted({b.rsplit('_s', 1)[0] for b in nat.beds}))}), the first {nat.n_grains} test grains of "
        f"each bed's pick order (surface grains spread over the surface and the exposure), each at Re* = "
        f"{', '.join(f'{r:g}' for r in nat.re_star)} (u* D50 / nu), with every option set on the same grains: {opts}.",
        "",
        "tau*_c is on the bed's D50 (by mass), as the flume and field data give theirs (`tau_star_grain` in "
        "realisations.csv is on the grain's own d_eq). Counts: `n_no_flow` of the `n_planned` surface grains are not "
        "reached by the flow (no drag or lift on them at any load: all of each below the profile's start or in the "
        "shelter) and are left out of the sample (the exposure rule: the surface grains the flow reaches); of the "
        "others, `n_threshold` passed their downstream neighbour below "
        "the cap; `n_above_cap` did not (kept in the sample as above the cap: a quantile there reads `> cap`); "
        "`n_no_pocket` could not rest in their pocket in the DEM and `n_failed` failed numerically: neither has a "
        "threshold. A grain that settled into another pocket than its deposited one (`repocketed`) keeps the "
        "threshold of the pocket it settled in. Intervals: bootstrap 95 % (percentile) of each quantile.",
        "",
        "## The beds",
        "",
        _md(beds, [c for c in ("bed", "n_grains", "n_surface", "porosity", "depth_over_d50", "roughness_over_d50",
                               "datum_mean_over_d50", "datum_displacement_over_d50", "datum_crest_over_d50",
                               "pivot_angle_x_deg_q50") if c in beds]),
        "",
        "## Quantiles of tau*_c (on D50)",
        "",
        _md(qt, ["f", "re_star", "option", "shelter", "datum", "n_planned", "n_no_flow", "n_sample", "n_above_cap", "n_no_pocket", "n_failed", "q05",
                 "q25", "q50", "q75", "q95", "q50_lo", "q50_hi", "q95_over_q05", "q95_at_least",
                 "q95_over_q05_at_least", "share_R", "share_S", "share_SC", "share_M"]),
        "",
        "Where q95 is above the cap, `q95_at_least` is the q95 with each grain above the cap at its own cap (the "
        "load it withstood): the true q95 is not below it, nor the spread q95/q05 below `q95_over_q05_at_least`.",
        "",
        "## Against the flume and field data",
        "",
        "The compilations (data/observations, natural beds in water; Re* with nu = 1e-6 m^2/s) in the bin "
        "Re*/sqrt(3) to Re* sqrt(3) of each Re*:",
        "",
        _md(obs[obs.kind == "study"], ["source", "re_star", "n", "q05", "q25", "median", "q75", "q95", "q95_over_q05"]),
        "",
    ]
    flume = obs[(obs.kind == "study") & (obs.source == "flume")]
    for r in nat.re_star:
        fb = flume[flume.re_star == r]
        if fb.empty:
            continue
        fb = fb.iloc[0]
        parts = []
        for row in qt[qt.re_star == r].itertuples():
            where = ("" if not (np.isfinite(row.q50) and np.isfinite(fb["median"])) else
                     f", {row.q50 / fb['median']:.2g} times the flume median")
            spread = (_fmt(row.q95_over_q05, 3) if np.isfinite(row.q95_over_q05) else
                      f"at least {_fmt(row.q95_over_q05_at_least, 3)}")
            parts.append(f"{shape_label(row.f)} `{row.option}`: median {_fmt(row.q50, 3)}{where}, q95/q05 {spread}")
        lines.append(f"- Re* = {r:g}: flume median {_fmt(fb['median'], 3)}, q95/q05 {_fmt(fb.q95_over_q05, 3)} "
                     f"(n = {int(fb.n)}); " + "; ".join(parts))
    if ab is not None and len(ab):
        lines += ["", "## Bed by bed", "",
                  "A flume experiment gives one threshold for one bed, and the flume data's spread is over "
                  "experiments. So each bed's test grains are also taken as one bed: its quantiles of tau*_c "
                  "(bed_quantiles.csv, with bootstrap intervals; q05: the load at which 5 % of the bed's grains the "
                  "flow reaches have passed), and across the beds their median, smallest, largest and the ratio of "
                  "these (the range of n beds spans about their (1/(n+1), n/(n+1)) quantiles: for 10 beds about "
                  "q09 to q91, a little narrower than the flume's q05 to q95), the median over the flume "
                  "median of that Re*, and the median's bootstrap 95 % interval over the beds with the beds its "
                  "width says the convergence rule (an interval narrower than 5 %) needs:", "",
                  _md(ab, ["f", "re_star", "option", "n_beds"] + [f"{q}_{s}" for q in BED_QUANTILES
                                                                  for s in ("median", "median_lo", "median_hi",
                                                                            "beds_needed", "min", "max",
                                                                            "max_over_min", "median_over_flume")]), ""]
    lines += ["", "## How the quantiles converge with N", "",
              "Quantiles over the first N test grains (the beds in turn); at the full N the rule of the ensembles "
              "(a judged quantile moves less than 2 % from N/2 to N and its bootstrap interval is narrower than 5 % of "
              "it) and the N its interval says it needs:", ""]
    last = conv.groupby(list(KEYS)).tail(1)
    cols = ["f", "re_star", "option", "n", "n_sample"] + [f"{q}{s}" for q in JUDGED
                                                          for s in ("", "_converged", "_n_needed")]
    lines += [_md(last, [c for c in cols if c in last]), ""]
    eff = option_effects(real, list(nat.options))
    if len(eff):
        lines += ["## Each option's effect, grain by grain", "",
                  f"Every option set tests the same grains: over the grains with a threshold under both, the ratio "
                  f"tau*_c(option) / tau*_c(`{eff.against.iloc[0]}`) (quantiles, the share below 1), and the grains "
                  "the flow does not reach under each (`no_flow_*`; `reached_by_opt_only`: not reached under the "
                  "first, reached under the option, so they enter that option's sample; the quantile tables above "
                  "compare the samples, this one the same grains):", "",
                  _md(eff, ["f", "re_star", "option", "n_paired", "ratio_q05", "ratio_q50", "ratio_q95", "share_lower",
                            "no_flow_base", "no_flow_opt", "reached_by_opt_only"]), ""]
    lines += ["## The force balance grain by grain", "",
              "For every grain with a threshold, the DEM's tau*_c over the analytic pivot-angle balance of the pocket "
              "the bed's statistics measured at the deposited pose (the two downstream support contacts; "
              "analytic.pocket.rolling_threshold with the same drag, lift, datum and shelter): quantiles of the "
              "ratio, the share within 10 % and above 1 (balance.csv has every grain and the ratio to the DEM's "
              "settled pocket too):", "",
              _md(bsum, ["f", "re_star", "option", "n", "n_ratio", "ratio_q05", "ratio_q25", "ratio_q50", "ratio_q75",
                         "ratio_q95", "within_10pc", "above_1", "no_balance"]), "", "## Cost", ""]
    done = real[real.status != "missing"]
    if len(done):
        lines.append(f"{len(done)} of {len(real)} planned cases have a record; DEM wall time per case: median "
                     f"{done.wall_time_s.median():.2f} s, mean {done.wall_time_s.mean():.2f} s, total "
                     f"{done.wall_time_s.sum() / 3600:.2f} core-hours.")
    status = real.groupby(["option", "status"]).size().rename("n").reset_index()
    lines += ["", "Statuses: " + ", ".join(f"{r.option} {r.status} {r.n}" for r in status.itertuples()), ""]
    return "\n".join(lines) + "\n"


def cmd_merge(args):
    study = study_of(args.config)
    if study.natural is None:
        sys.exit("error: the config has no natural section")
    nat = study.natural
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    real = realisations(study, args.batches)
    real.to_csv(out / "realisations.csv", index=False, float_format="%.6g")
    reached = real[~real.status.isin(NO_FLOW)]
    qt = with_no_flow(quantile_table(reached, nat.bootstrap, nat.seed, keys=KEYS), real)
    qt = with_options(with_censored_bounds(qt, reached), nat)
    qt.to_csv(out / "quantiles.csv", index=False, float_format="%.6g")
    bt = with_options(bed_table(reached, min(500, nat.bootstrap), nat.seed), nat)
    bt.to_csv(out / "bed_quantiles.csv", index=False, float_format="%.6g")
    conv = convergence_table(reached, min(1000, nat.bootstrap), nat.seed, keys=KEYS)
    conv.to_csv(out / "convergence.csv", index=False, float_format="%.6g")
    bal = balance_table(real)
    bal.to_csv(out / "balance.csv", index=False, float_format="%.6g")
    bsum = with_options(balance_summary(bal), nat)
    obs = observed_bins(nat.re_star)
    obs.to_csv(out / "observed_bins.csv", index=False, float_format="%.6g")
    ab = with_options(across_beds(bt, obs, min(1000, nat.bootstrap), nat.seed), nat)
    ab.to_csv(out / "across_beds.csv", index=False, float_format="%.6g")
    beds = pd.read_csv(args.beds) if args.beds else pd.DataFrame()
    (out / "summary.md").write_text(summary(study, real, qt, conv, bal, bsum, obs, beds, ab))
    print(f"wrote {out}: {len(real)} realisations, {int((real.status == 'missing').sum())} missing", file=sys.stderr)
    return 0


# ------------------------------------------------------------------------------------------------ figures
def cmd_figures(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scripts.figures import DPI, describe, save

    from analytic.thresholds import shields_thresholds

    study = study_of(args.config)
    nat = study.natural
    d = Path(args.out_dir)
    qt = pd.read_csv(d / "quantiles.csv")
    bal = pd.read_csv(d / "balance.csv")
    obs = pd.read_csv(d / "observed_bins.csv")
    figs = Path(args.figures_dir)
    figs.mkdir(parents=True, exist_ok=True)
    caption = describe(study) + f"; natural beds: {len(nat.beds)} beds, {nat.n_grains} test grains each"
    shapes = sorted(qt.f.unique(), reverse=True)
    options = list(nat.options)
    colours = dict(zip(shapes, plt.cm.viridis(np.linspace(0.0, 0.8, max(1, len(shapes))))))
    markers = dict(zip(options, "osD^v<>ph*"))

    # 1. the quantile bands on the Shields diagram, the observations binned, the monolayer ensemble; beside it the
    # beds taken one by one (each bed's own q05 and median, across the beds: their median and range)
    across = pd.read_csv(d / "across_beds.csv") if (d / "across_beds.csv").exists() else pd.DataFrame()
    if len(across):
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(14.0, 5.8), gridspec_kw={"width_ratios": [1.45, 1.0]})
    else:
        fig, ax = plt.subplots(figsize=(8.4, 5.8))
        bx = None
    rs = np.logspace(-1, 4, 200)
    sph = [float(shields_thresholds(1.0, 0.0, r, None, study.model).tau_star_c[0]) for r in rs]
    for a_ in (ax, bx) if bx is not None else (ax,):
        for source, m, c in (("flume", "s", "0.45"), ("field", "^", "0.65")):
            b = obs[(obs.source == source) & (obs.kind == "half-decade")]
            x = np.sqrt(b.re_star_lo * b.re_star_hi)
            a_.errorbar(x, b["median"], yerr=[b["median"] - b.q25, b.q75 - b["median"]], fmt=m, color=c, ms=6,
                        capsize=3, lw=1.2, mfc="white", label=f"{source} data: median and 25-75 % per half decade of Re*")
        a_.plot(rs, sph, color="k", lw=1.0, ls=":", label="analytic sphere on the row (this model)")
    groups = [(f, o) for f in shapes for o in options]
    # the top of the axes ten times above every finite median (a median far above the flume data is drawn, not
    # cut off, and the spread of the flume data stays readable); a bar above the top or the cap reaches the top
    finite = qt["q50"].to_numpy(float)
    finite = finite[np.isfinite(finite)]
    top = max(6.0, 10.0 * float(finite.max())) if finite.size else 6.0
    for j, (f, o) in enumerate(groups):
        g = qt[(qt.f == f) & (qt.option == o)]
        if g.empty:
            continue
        shift = 1.10 ** (j - (len(groups) - 1) / 2)
        x = g.re_star.to_numpy() * shift
        q05, q25, q50, q75, q95 = (g[c].to_numpy(float) for c in QNAMES)
        cap = top / 1.2
        ax.vlines(x, q05, np.minimum(q95, cap), color=colours[f], lw=1)
        ax.vlines(x, q25, np.minimum(q75, cap), color=colours[f], lw=4, alpha=0.7)
        ax.scatter(x, np.where(np.isinf(q50), cap, q50), color=colours[f], marker=markers[o], s=34, zorder=5,
                   edgecolor="k", lw=0.5, label=f"natural bed, {shape_label(f)}, {o}: median, 25-75 %, 5-95 %")
    if args.reference and Path(args.reference).exists():
        ref = pd.read_csv(args.reference)
        ref = ref[ref.bed == "random"] if "bed" in ref else ref
        for f, g in ref.groupby("f"):
            x = g.re_star.to_numpy() * 0.75
            ax.vlines(x, g.q05, np.where(np.isinf(g.q95), top / 1.2, g.q95), color=colours.get(f, "0.3"), lw=1,
                      ls="--")
            ax.scatter(x, g.q50, facecolor="white", edgecolor=colours.get(f, "0.3"), marker="o", s=30, zorder=5,
                       label=f"monolayer random bed (results/ensemble), {shape_label(f)}: median, 5-95 %")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(0.1, 2e5)
    ax.set_ylim(0.005, top)
    ax.set_xlabel("friction Reynolds number Re* (on D50)")
    ax.set_ylabel("critical Shields stress tau*_c (on D50)")
    title = ("Surface grains of deposited beds tested in place, beside the flume and field data "
             "(bars reaching the top: above it or above the load cap)")
    if bx is None:
        ax.set_title(title + "\n" + caption, fontsize=8)
    else:
        ax.set_title("Every grain: median, 25-75 %, 5-95 %", fontsize=8)
        fig.suptitle(title + "\n" + caption, fontsize=8, y=1.03)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    if bx is not None:
        for j, (f, o) in enumerate(groups):
            g = across[(across.f == f) & (across.option == o)]
            if g.empty:
                continue
            x = g.re_star.to_numpy() * 1.10 ** (j - (len(groups) - 1) / 2)
            for q, filled in (("q05", True), ("q50", False)):
                med, lo, hi = (g[f"{q}_{k}"].to_numpy(float) for k in ("median", "min", "max"))
                cap = top / 1.2
                bx.vlines(x, lo, np.minimum(hi, cap), color=colours[f], lw=2.5 if filled else 1.0,
                          alpha=0.8 if filled else 0.6)
                bx.scatter(x, np.where(np.isinf(med), cap, med), marker=markers[o], s=30, zorder=5, lw=0.6,
                           facecolor=colours[f] if filled else "white", edgecolor="k" if filled else colours[f],
                           label=(f"{shape_label(f)}, {o}" if filled else None))
        bx.set_xscale("log")
        bx.set_yscale("log")
        bx.set_xlim(0.1, 2e5)
        bx.set_ylim(0.005, top)
        bx.set_xlabel("friction Reynolds number Re* (on D50)")
        bx.set_title(f"Bed by bed ({int(across.n_beds.max())} beds per shape): each bed's 5 % quantile (filled) and "
                     "median (open),\nthe median over the beds and their range", fontsize=8)
        bx.grid(True, which="both", alpha=0.3)
        bx.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    save(fig, figs / "natural_shields.png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)

    # 2. the balance grain by grain
    res = sorted(bal.re_star.unique()) if len(bal) else nat.re_star
    fig, axes = plt.subplots(2, len(res), figsize=(5.0 * len(res), 8.4), squeeze=False)
    for i, r in enumerate(res):
        ax, hx = axes[0][i], axes[1][i]
        g = bal[bal.re_star == r]
        # the axes span the DEM's thresholds (capped, so finite); a balance far outside them (a pocket whose
        # analytic balance is near-infinite, a grain almost wholly hidden) is counted in the title, not drawn
        dem = g.tau_star[np.isfinite(g.tau_star) & (g.tau_star > 0)]
        lim = [dem.min() / 3.0, dem.max() * 3.0] if len(dem) else [1e-3, 1e3]
        span = np.log10(lim[1] / lim[0])
        outside = 0
        for f in shapes:
            for o in options:
                h = g[(g.f == f) & (g.option == o)]
                h = h[(h.analytic_measured > 0) & np.isfinite(h.tau_star)]
                if h.empty:
                    continue
                inside = h[(h.analytic_measured >= lim[0]) & (h.analytic_measured <= lim[1])]
                outside += len(h) - len(inside)
                ax.scatter(inside.analytic_measured, inside.tau_star, s=10, color=colours[f], marker=markers[o],
                           alpha=0.7, lw=0, label=f"{shape_label(f)}, {o} (n = {len(h)})")
                hx.hist(np.clip(np.log10(h.ratio_measured), -span, span), bins=30, range=(-span, span),
                        histtype="step", color=colours[f], ls="-" if o == options[0] else "--",
                        label=f"{shape_label(f)}, {o}")
        ax.plot(lim, lim, color="k", lw=0.8, label="DEM = analytic")
        ax.set_xlim(lim)
        ax.set_ylim(lim)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("analytic pivot-angle balance of the measured pocket, tau*_c (D50)")
        ax.set_ylabel("DEM tau*_c (D50)")
        ax.set_title(f"Re* = {r:g}: every grain" + (f" ({outside} with a balance beyond the axes, not drawn)"
                                                     if outside else ""), fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
        hx.axvline(0.0, color="k", lw=0.8)
        hx.set_xlabel("log10(DEM / analytic balance), clipped to the axes' span")
        hx.set_ylabel("grains")
        hx.set_title(f"Re* = {r:g}: the ratio", fontsize=9)
        hx.legend(fontsize=6)
    fig.suptitle("The force balance checked by the DEM, grain by grain\n" + caption, fontsize=8)
    fig.tight_layout()
    save(fig, figs / "natural_balance.png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote natural-bed figures to {figs}", file=sys.stderr)
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m scripts.natural", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("merge", help="the tables from the natural batches' records")
    m.add_argument("--config", action="append", required=True)
    m.add_argument("--batches", nargs="*", default=[])
    m.add_argument("--beds", default=None, help="beds.csv of yade_scripts.natural.tables")
    m.add_argument("--out-dir", required=True)
    fg = sub.add_parser("figures", help="the figures from the merged tables")
    fg.add_argument("--config", action="append", required=True)
    fg.add_argument("--out-dir", required=True)
    fg.add_argument("--figures-dir", required=True)
    fg.add_argument("--reference", default=None, help="the monolayer ensemble's quantiles.csv")
    args = p.parse_args(argv)
    return cmd_merge(args) if args.cmd == "merge" else cmd_figures(args)


__all__ = ["realisations", "cap_of", "with_censored_bounds", "bed_table", "across_beds", "option_effects", "balance_table", "balance_summary", "observed_bins", "summary", "main", "ABOVE_CAP",
           "NO_POCKET", "NO_FLOW", "MODES"]

if __name__ == "__main__":
    sys.exit(main())
