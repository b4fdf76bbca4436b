"""The natural-bed study through the workflow: its config checked before any job, its plan, and a reduced run
(a bed of ~150 spheres, three grains, two option sets) end to end through snakemake, which a second run does not
redo and a new option set extends without depositing the bed again."""

import dataclasses
import math

import pandas as pd
import pytest
import yaml

from analytic.validation import json_schema
from scripts.plan import ConfigError, Study, load_resolved
from tests.test_pipeline import planned
from tests.workflow import HAS_YADE, ROOT, snakemake, workflow_copy
from yade_scripts.natural.inplace import NaturalOptions
from yade_scripts.natural.spec import BedSpec
from yade_scripts.natural.stats import StatsOptions

TINY = {
    "natural_bed": {"plan_x": 6, "plan_z": 6, "depth": 3, "size_distribution": "uniform", "size_spread": 0.1},
    "natural_beds": {"shapes": [{"shape": "sphere"}], "seeds": [3], "small": True},
    "natural": {"re_star": [1], "n_grains": 3, "batch_size": 2, "bootstrap": 200, "reference": None,
                "options": [{"name": "default", "reach": 2.2}, {"name": "no-shelter", "shelter": "none", "reach": 2.2}],
                "dem": {"rel_tol": 2.0e-2, "tau_cap_factor": 20}},
}


def _schema():
    return yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())


@pytest.mark.parametrize("cls, where, relaxed", [
    (BedSpec, ("properties", "natural_bed"), ("plan_x", "plan_z", "depth")),
    (StatsOptions, ("properties", "natural_bed_stats"), ()),
    (NaturalOptions, ("$defs", "natural_options"), ()),
], ids=["natural_bed", "natural_bed_stats", "natural_options"])
def test_the_natural_sections_of_the_schema_are_the_codes(cls, where, relaxed):
    """Every key, type, range and allowed value is the option class's; the box's production minima are left to
    BedSpec (the schema takes any positive size, so that natural_beds.small can make a test bed)."""
    node = _schema()
    for part in where:
        node = node[part]
    props = {k: v for k, v in node["properties"].items() if k != "name"}
    declared = json_schema(cls)
    assert set(props) == {f.name for f in dataclasses.fields(cls)} == set(declared)
    for name, decl in declared.items():
        decl = {k: v for k, v in decl.items() if k != "description"}
        got = {k: v for k, v in props[name].items() if k != "description"}
        if name in relaxed:
            assert got.get("exclusiveMinimum") == 0 and decl["minimum"] > 0
            got.pop("exclusiveMinimum"), decl.pop("minimum")
        assert got == decl, f"{cls.__name__}.{name}: schema {got} != code {decl}"


def _write(tmp_path, doc):
    path = tmp_path / "nat.yaml"
    path.write_text(yaml.safe_dump({"output_dir": str(tmp_path / "out"), **doc}))
    return path


def _with(**changes):
    doc = yaml.safe_load(yaml.safe_dump(TINY))
    for where, value in changes.items():
        section, key = where.split("__")
        doc[section][key] = value
    return doc


@pytest.mark.parametrize("changes, words", [
    ({"natural__options": [{"name": "a", "datum": "top"}]}, ["natural.options.0.datum", "top"]),
    ({"natural__options": [{"name": "a", "reach": 2.2}, {"name": "a", "shelter": "none"}]},
     ["natural.options[1].name = 'a'", "repeats"]),
    ({"natural__options": [{"name": "a", "reach": 3}]}, ["natural.options[0].reach = 3 D50 is too long", "<= 2.45"]),
    ({"natural__options": [{"name": "Big Name", "reach": 2.2}]}, ["natural.options.0.name", "Big Name"]),
    ({"natural__n_grains": 0}, ["natural.n_grains", ">= 1"]),
    ({"natural_beds__shapes": []}, ["natural: needs beds"]),
    ({"natural_beds__shapes": [{"shape": "spheroid", "f": 0.3}]}, ["natural_beds.shapes[0]", "too thin for the grain"]),
    ({"natural_beds__shapes": [{"shape": "spheroid", "f": 0.8, "f_sd": 0.05, "f_min": 0.7, "depth": 3.5, "plan_x": 7,
                                "plan_z": 7}]}, ["has a shape distribution"]),
    ({"natural_beds__small": False}, ["natural_beds.shapes[0]", "plan_x = 6 is outside the allowed range [20, 400]"]),
])
def test_a_bad_natural_config_is_refused_naming_the_key(tmp_path, changes, words):
    with pytest.raises(ConfigError) as exc:
        load_resolved([str(_write(tmp_path, _with(**changes)))])
    msg = str(exc.value).replace('"', "'")
    assert len(msg.splitlines()) <= 3
    for w in words:
        assert w.replace('"', "'") in msg, msg


def test_the_plan_names_the_grains_by_bed_option_pick_and_re_star(tmp_path):
    study = Study(load_resolved([str(_write(tmp_path, _with(natural__re_star=[1, 1000])))]))
    nat = study.natural
    (bed,) = nat.beds
    cases = nat.cases()
    assert len(cases) == 2 * 3 * 2  # option sets x grains x Re*
    assert len({c.name for c in cases}) == len(cases)
    assert all(c.name.startswith(f"nat_{bed}_") for c in cases)
    by_opt = {o: sorted((c.index, c.re_star) for c in cases if c.option == o) for o in nat.options}
    assert by_opt["default"] == by_opt["no-shelter"]  # every option set on the same grains
    assert nat.keys["default"] != nat.keys["no-shelter"]
    fields = cases[0].spec_fields()["natural"]
    assert fields["bed"].endswith(f"/natural/beds/{bed}/bed.npz") and fields["pick"] == 0
    batches = study.natural_batches()
    assert sorted(len(b.cases) for b in batches.values()) == [2, 2, 4, 4]  # picks 0-1 and 2, each at 2 Re*
    assert set(batches) <= set(study.all_batches()) and all(n.startswith("nat_") for n in batches)
    more = Study(load_resolved([str(_write(tmp_path, _with(natural__re_star=[1, 1000], natural__n_grains=5)))]))
    assert {c.name for c in cases} < {c.name for c in more.natural.cases()}  # more grains: a prefix kept
    assert "natural: 1 bed(s) x 2 option set(s)" in study.plan_summary()


def test_the_observations_in_the_study_bins():
    """The flume compilation's bin around Re* = 1 has the median the README quotes (0.081, 19 points)."""
    from scripts.natural import observed_bins

    obs = observed_bins([1.0, 1000.0])
    flume = obs[(obs.kind == "study") & (obs.source == "flume")].set_index("re_star")
    assert flume.loc[1.0, "n"] == 19 and flume.loc[1.0, "median"] == pytest.approx(0.081)
    field = obs[(obs.kind == "half-decade") & (obs.source == "field")]
    assert field.n.sum() == 80  # every field point in one half-decade bin


def _group(thresholds, caps, f=1.0, re_star=1.0, option="default", bed="b", seed=1):
    rows = [{"bed": bed, "bed_seed": seed, "f": f, "re_star": re_star, "option": option, "status": "ok", "tau_star": t,
             "tau_cap": math.nan, "index": i, "mode": "R", "wall_time_s": 1.0} for i, t in enumerate(thresholds)]
    rows += [{"bed": bed, "bed_seed": seed, "f": f, "re_star": re_star, "option": option, "status": "none",
              "tau_star": math.nan, "tau_cap": c, "index": len(thresholds) + i, "mode": "none", "wall_time_s": 1.0}
             for i, c in enumerate(caps)]
    return pd.DataFrame(rows)


def test_the_censored_q95_is_a_lower_bound_of_every_completion():
    """Where q95 falls above the cap, q95_at_least (the grains above it at their own caps) is not above the q95 of
    any sample whose censored grains lie above their caps, and it reaches the one where they lie at the caps; where
    q95 has a value it is that value. The cap read from a record's reason never exceeds the printed cap."""
    import numpy as np

    from scripts.ensemble import quantile_table, quantiles
    from scripts.natural import KEYS, cap_of, with_censored_bounds

    rng = np.random.default_rng(3)
    t = list(np.exp(rng.normal(0.0, 1.0, 37)))
    caps = [30.0, 5.0, 80.0]  # one cap below some finite thresholds: the bound must still hold
    df = _group(t, caps)
    qt = with_censored_bounds(quantile_table(df, 50, 1, keys=KEYS), df)
    row = qt.iloc[0]
    assert math.isinf(row.q95) and np.isfinite(row.q95_at_least)
    for _ in range(200):  # every completion: each censored grain somewhere above its cap
        true = quantiles(np.array(t + [c * (1.0 + rng.exponential(3.0)) for c in caps]))[4]
        assert true >= row.q95_at_least
    assert quantiles(np.array(t + caps))[4] == pytest.approx(row.q95_at_least)
    assert row.q95_over_q05_at_least == pytest.approx(row.q95_at_least / row.q05)
    uncensored = _group(t + [2.0, 3.0, 4.0], [])
    q = with_censored_bounds(quantile_table(uncensored, 50, 1, keys=KEYS), uncensored).iloc[0]
    assert np.isfinite(q.q95) and q.q95_at_least == q.q95
    assert cap_of("no passage below the cap tau* = 725.4 (the open ramp still moving)") <= 725.4
    assert cap_of("no passage below the cap tau* = 725.4") == pytest.approx(725.4, rel=1e-3)
    assert cap_of("the grain did not rest even at tau* = 3") is None


def test_the_beds_taken_one_by_one_against_the_flume_median():
    """Each bed's quantiles come from its own grains only, and across the beds the table gives their median,
    range and ratio, and the median over the flume median of the same Re* (0.081 at Re* = 1, 0.056 at 1000)."""
    import numpy as np

    from scripts.natural import across_beds, bed_table, observed_bins

    beds = [_group(list(np.linspace(1.0, 2.0, 21) * k), [], re_star=r, bed=f"b{k}", seed=k)
            for k in (1, 2, 4) for r in (1.0, 1000.0)]
    bt = bed_table(pd.concat(beds, ignore_index=True), 50, 1)
    assert len(bt) == 6
    assert bt.set_index(["bed", "re_star"]).loc[("b2", 1.0), "q50"] == pytest.approx(3.0)
    ab = across_beds(bt, observed_bins([1.0, 1000.0])).set_index("re_star")
    assert (ab.n_beds == 3).all()
    assert ab.loc[1.0, "q50_median"] == pytest.approx(3.0) and ab.loc[1.0, "q50_max_over_min"] == pytest.approx(4.0)
    assert ab.loc[1.0, "q05_min"] == pytest.approx(1.05)
    assert ab.loc[1.0, "q50_median_over_flume"] == pytest.approx(3.0 / 0.081)
    assert ab.loc[1000.0, "q50_median_over_flume"] == pytest.approx(3.0 / 0.056)
    assert ab.loc[1.0, "q50_median_lo"] <= 3.0 <= ab.loc[1.0, "q50_median_hi"]
    assert ab.loc[1.0, "q50_beds_needed"] > 3  # three beds a factor 4 apart: far from a 5 % interval


@pytest.mark.slow
@pytest.mark.yade
@pytest.mark.skipif(not HAS_YADE, reason="YADE is not installed (make deps installs it)")
def test_the_reduced_natural_study_end_to_end(tmp_path):
    """The bed deposited and measured, three grains with two option sets tested in place, the tables and figures;
    every row of the tables from a rule; a rerun plans nothing; a third option set runs only its own batches."""
    wf = workflow_copy(tmp_path)
    (wf / "config" / "nat_tiny.yaml").write_text(yaml.safe_dump({"output_dir": "results/nat_tiny", **TINY}))
    p = snakemake(wf, "natural", "--cores", "2", "--configfile", "config/nat_tiny.yaml")
    assert p.returncode == 0, p.stderr[-3000:]
    out = wf / "results" / "nat_tiny"
    for rel in ("natural/beds.csv", "natural/realisations.csv", "natural/quantiles.csv", "natural/convergence.csv",
                "natural/balance.csv", "natural/observed_bins.csv", "natural/bed_quantiles.csv",
                "natural/across_beds.csv", "natural/summary.md", "figures/natural_shields.png",
                "figures/natural_balance.png"):
        assert (out / rel).stat().st_size > 0, rel
    real = pd.read_csv(out / "natural" / "realisations.csv")
    assert len(real) == 6 and set(real.option) == {"default", "no-shelter"}
    assert (real.status != "missing").all() and not real.status.isin(["failed", "unstable"]).any(), real.status
    assert real.groupby("pick").grain.nunique().eq(1).all()  # one grain per pick, whatever the options
    ok = real[real.status.isin(["ok", "repocketed"])]
    assert len(ok) >= 2
    assert (ok.tau_star / ok.tau_star_grain).to_numpy() == pytest.approx(ok.d_over_d50.to_numpy(), rel=2e-5)  # 6 digits
    assert {"shelter", "datum"} <= set(real.columns) and set(real.shelter.dropna()) == {"exposed", "none"}
    qt = pd.read_csv(out / "natural" / "quantiles.csv")
    assert len(qt) == 2 and (qt.n_planned == 3).all() and {"shelter", "datum"} <= set(qt.columns)
    bal = pd.read_csv(out / "natural" / "balance.csv")
    assert len(bal) == len(ok) and (bal.ratio_measured.dropna() > 0).all()
    md = (out / "natural" / "summary.md").read_text()
    assert "flume median 0.081" in md and "## The force balance grain by grain" in md
    p = snakemake(wf, "natural", "-n", "--cores", "2", "--configfile", "config/nat_tiny.yaml")
    assert p.returncode == 0 and "Nothing to be done" in p.stdout + p.stderr, p.stdout[-2000:]
    doc = {"output_dir": "results/nat_tiny", **TINY}
    doc["natural"] = {**TINY["natural"], "options": TINY["natural"]["options"] + [
        {"name": "datum-mean", "datum": "mean", "reach": 2.2}]}
    (wf / "config" / "nat_more.yaml").write_text(yaml.safe_dump(doc))
    p = snakemake(wf, "natural", "-n", "--cores", "2", "--configfile", "config/nat_more.yaml")
    assert p.returncode == 0, p.stderr[-2000:]
    assert planned(p.stdout, "natural_bed_deposit") == planned(p.stdout, "natural_bed_stats") == 0, p.stdout
    assert planned(p.stdout, "natural_batch") == 2  # the new option set's two batches, nothing else of the DEM


def test_the_shipped_natural_study_plans_its_beds_and_grains():
    """config/natural_bed.yaml: every shape on every seed (at least 10 beds of each shape, the issue's minimum), its grains
    under each of its option sets (the default and one per option's effect: shelter, datum, sublayer) at its 2
    Re* (no run), with the geometric ramp."""
    raw = yaml.safe_load((ROOT / "config" / "natural_bed.yaml").read_text())
    n_shapes, n_seeds = len(raw["natural_beds"]["shapes"]), len(raw["natural_beds"]["seeds"])
    n_options = len(raw["natural"]["options"])
    study = Study(load_resolved([str(ROOT / "config" / "natural_bed.yaml")]))
    nat = study.natural
    assert n_seeds >= 10 and len(nat.beds) == n_shapes * n_seeds
    assert n_options >= 4 and list(nat.options)[0] == "default"
    assert {nat.options[o].shelter for o in nat.options} == {"exposed", "none"}
    assert {nat.options[o].sublayer for o in nat.options} == {"none", "linear"}
    assert len(nat.cases()) == n_shapes * n_seeds * raw["natural"]["n_grains"] * n_options * 2
    assert study.sections == ("natural",) and not study.cases() and study.ensemble is None
    assert math.isclose(nat.dem.tau_cap_factor, 20.0) and nat.dem.ramp_shape == "geometric"


def test_the_default_target_runs_the_natural_study(tmp_path):
    """Issue 18's "Done when": snakemake --configfile config/natural_bed.yaml (the default target, all) plans the
    whole natural study (beds, statistics, every batch, the merge and the figures), not only the beds."""
    wf = workflow_copy(tmp_path)
    p = snakemake(wf, "-n", "--configfile", "config/natural_bed.yaml")
    assert p.returncode == 0, p.stderr[-2000:]
    raw = yaml.safe_load((ROOT / "config" / "natural_bed.yaml").read_text())
    n_beds = len(raw["natural_beds"]["shapes"]) * len(raw["natural_beds"]["seeds"])
    per_bed = -(-raw["natural"]["n_grains"] // raw["natural"]["batch_size"]) * len(raw["natural"]["options"])
    for rule, n in (("natural_bed_deposit", n_beds), ("natural_bed_stats", n_beds), ("natural_bed_tables", 1),
                    ("natural_batch", n_beds * per_bed), ("natural_merge", 1), ("natural_figures", 1), ("all", 1)):
        assert planned(p.stdout, rule) == n, (rule, p.stdout[-3000:])
