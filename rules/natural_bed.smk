# Natural beds (config sections natural_bed, natural_bed_stats, natural_beds; config/natural_bed.yaml): one
# deposited bed per shape and seed, made once (its name ends in the first 8 hex digits of its input hash, so a
# bed whose inputs changed is a new bed and a finished one is never made again), its statistics, the tables of
# all beds; and (config section natural) surface grains of every bed tested in place, in batches like the
# ensembles (one YADE process, one Slurm job each), merged into quantile tables, the per-grain force balance
# and the figures (scripts/natural.py). The beds and the grains' batches are planned by scripts.plan.natural.
import dataclasses
import hashlib
import json
import os
import shlex

from scripts.plan.natural import bed_names
from yade_scripts.natural.stats import StatsOptions
from yade_scripts.engine.yade_env import YADE_PYTHON

NATURAL_BEDS = STUDY.natural.beds if STUDY.natural is not None else (
    bed_names(RESOLVED) if (RESOLVED.get("natural_beds") or {}).get("shapes") else {})


def natural_bed_outputs():
    if not NATURAL_BEDS:
        return []
    return [f"{OUT}/natural/beds.csv", f"{OUT}/natural/distributions.csv", f"{OUT}/natural/distributions.md"]


def natural_outputs():
    out = natural_bed_outputs()
    if STUDY.natural is not None:
        out += [f"{OUT}/natural/summary.md", f"{OUT}/figures/natural_shields.png", f"{OUT}/figures/natural_balance.png"]
    return out


def natural_batch_files():
    return [f"{OUT}/dem/batches/{BATCH_STEMS[b]}.jsonl" for b in sorted(NATURAL_BATCHES)]


def _batch_bed(wildcards):
    """The bed files a natural batch reads: its bed, its statistics and its surface grains."""
    from scripts.plan.batching import split_retry

    name, _ = split_retry(wildcards.batch)
    bed = NATURAL_BATCHES[name].cases[0].bed
    # ancient: a batch waits for its bed, but a bed's files made again later never rerun a finished batch
    return {"bed": ancient(f"{OUT}/natural/beds/{bed}/bed.npz"), "stats": ancient(f"{OUT}/natural/beds/{bed}/stats.json"),
            "grains": ancient(f"{OUT}/natural/beds/{bed}/surface_grains.csv")}


def _reference(wildcards):
    """The monolayer ensemble's quantiles, drawn for reference when the file is there."""
    ref = (STUDY.natural.reference if STUDY.natural is not None else None) or ""
    return [ref] if ref and os.path.exists(ref) else []


def _bed_spec(wildcards):
    """The bed's natural_bed fields as JSON: the bed depends on these alone (its name carries their hash), not on
    the rest of the config, so another study config never makes a finished bed again."""
    return shlex.quote(json.dumps(NATURAL_BEDS[wildcards.bed][2].as_dict(), sort_keys=True))


rule natural_bed_deposit:
    message:
        "Natural bed {wildcards.bed}: rain and settle (YADE, periodic cell, one thread)"
    output:
        bed=protected(f"{OUT}/natural/beds/{{bed}}/bed.npz"),
        meta=f"{OUT}/natural/beds/{{bed}}/bed.json",
    log:
        f"{OUT}/logs/natural/{{bed}}_deposit.log",
    benchmark:
        f"{OUT}/benchmarks/natural/{{bed}}_deposit.tsv"
    wildcard_constraints:
        bed=r"[^/]+",
    resources:
        runtime=30,
        mem_mb=1000,
    threads: 1
    params:
        python=YADE_PYTHON,
        spec=_bed_spec,
        small="--small" if (RESOLVED.get("natural_beds") or {}).get("small") else "",
        dir=lambda wc, output: os.path.dirname(output.bed),
    shell:
        "OMP_NUM_THREADS=1 {params.python} -m yade_scripts.natural.deposit --spec {params.spec} {params.small} "
        "--out {params.dir} --quiet > {log} 2>&1"


#: The statistics' options (natural_bed_stats, every field spelled out) and their hash: the statistics of every
#: bed are made again when these change (their file is an input; params alone trigger no rerun here).
NATURAL_STATS_OPTIONS = json.dumps(dataclasses.asdict(StatsOptions.from_mapping(RESOLVED.get("natural_bed_stats") or {})),
                                   sort_keys=True)
NATURAL_STATS_HASH = hashlib.sha1(NATURAL_STATS_OPTIONS.encode()).hexdigest()[:8]


rule natural_stats_options:
    message:
        "Natural beds: the statistics' options {output}"
    output:
        f"{OUT}/natural/stats_options_{NATURAL_STATS_HASH}.json",
    localrule: True
    params:
        options=shlex.quote(NATURAL_STATS_OPTIONS),
    shell:
        "echo {params.options} > {output}"


rule natural_bed_stats:
    message:
        "Natural bed {wildcards.bed}: porosity, surface, pivot angles, protrusion, exposed area"
    input:
        bed=ancient(f"{OUT}/natural/beds/{{bed}}/bed.npz"),
        options=f"{OUT}/natural/stats_options_{NATURAL_STATS_HASH}.json",
    output:
        stats=f"{OUT}/natural/beds/{{bed}}/stats.json",
        grains=f"{OUT}/natural/beds/{{bed}}/surface_grains.csv",
    log:
        f"{OUT}/logs/natural/{{bed}}_stats.log",
    benchmark:
        f"{OUT}/benchmarks/natural/{{bed}}_stats.tsv"
    wildcard_constraints:
        bed=r"[^/]+",
    resources:
        runtime=10,
        mem_mb=1000,
    threads: 1
    params:
        python=PYTHON,
        dir=lambda wc, output: os.path.dirname(output.stats),
    shell:
        "{params.python} -m yade_scripts.natural.stats --bed {input.bed} --options \"$(cat {input.options})\" "
        "--out {params.dir} > {log} 2>&1"


rule natural_bed_tables:
    message:
        "Natural beds: one row per bed, pooled distributions per shape"
    input:
        stats=expand(f"{OUT}/natural/beds/{{bed}}/stats.json", bed=sorted(NATURAL_BEDS)),
    output:
        beds=f"{OUT}/natural/beds.csv",
        dist=f"{OUT}/natural/distributions.csv",
        md=f"{OUT}/natural/distributions.md",
    log:
        f"{OUT}/logs/natural/tables.log",
    benchmark:
        f"{OUT}/benchmarks/natural/tables.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    threads: 1
    params:
        python=PYTHON,
        dirs=lambda wc, input: " ".join(os.path.dirname(p) for p in input.stats),
        dir=lambda wc, output: os.path.dirname(output.beds),
    shell:
        "{params.python} -m yade_scripts.natural.tables --beds {params.dirs} --out {params.dir} > {log} 2>&1"


rule natural_batch:
    message:
        "Natural-bed batch {wildcards.batch}: surface grains tested in place (one YADE process)"
    input:
        unpack(_batch_bed),
    output:
        protected(f"{OUT}/dem/batches/{{batch}}.jsonl"),
    log:
        f"{OUT}/logs/dem/{{batch}}.log",
    benchmark:
        f"{OUT}/benchmarks/dem/{{batch}}.tsv"
    wildcard_constraints:
        batch=r"nat_[^/]+",
    resources:
        runtime=batch_runtime,
        mem_mb=800,
    threads: 1
    params:
        python=PYTHON,
        config_args=CONFIG_ARGS,
    shell:
        "{params.python} -m scripts.dem_batch {params.config_args} --batch {wildcards.batch} --out {output} "
        "> {log} 2>&1"


rule natural_merge:
    message:
        "Natural beds: the grains in place, quantiles with bootstrap intervals, convergence, the per-grain balance"
    input:
        batches=natural_batch_files(),
        config=RESOLVED_CONFIG,
        beds=f"{OUT}/natural/beds.csv",
        flume="data/observations/shields_compilation_flume.csv",
        field="data/observations/shields_compilation_field.csv",
    output:
        real=f"{OUT}/natural/realisations.csv",
        quantiles=f"{OUT}/natural/quantiles.csv",
        convergence=f"{OUT}/natural/convergence.csv",
        balance=f"{OUT}/natural/balance.csv",
        observed=f"{OUT}/natural/observed_bins.csv",
        beds=f"{OUT}/natural/bed_quantiles.csv",
        across=f"{OUT}/natural/across_beds.csv",
        md=f"{OUT}/natural/summary.md",
    log:
        f"{OUT}/logs/natural/merge.log",
    benchmark:
        f"{OUT}/benchmarks/natural/merge.tsv"
    resources:
        runtime=15,
        mem_mb=2000,
    threads: 1
    params:
        python=PYTHON,
    shell:
        "{params.python} -m scripts.natural merge --config {input.config} --batches {input.batches} "
        "--beds {input.beds} --out-dir $(dirname {output.md}) > {log} 2>&1"


rule natural_figures:
    message:
        "Natural beds: quantile bands on the Shields diagram beside the observations, the per-grain balance"
    input:
        real=f"{OUT}/natural/realisations.csv",
        quantiles=f"{OUT}/natural/quantiles.csv",
        balance=f"{OUT}/natural/balance.csv",
        observed=f"{OUT}/natural/observed_bins.csv",
        across=f"{OUT}/natural/across_beds.csv",
        config=RESOLVED_CONFIG,
        reference=_reference,
    output:
        shields=f"{OUT}/figures/natural_shields.png",
        balance=f"{OUT}/figures/natural_balance.png",
    log:
        f"{OUT}/logs/natural/figures.log",
    benchmark:
        f"{OUT}/benchmarks/natural/figures.tsv"
    resources:
        runtime=10,
        mem_mb=1500,
    threads: 1
    params:
        python=PYTHON,
        reference=lambda wc, input: f"--reference {input.reference[0]}" if input.reference else "",
    shell:
        "{params.python} -m scripts.natural figures --config {input.config} --out-dir $(dirname {input.real}) "
        "--figures-dir $(dirname {output.shields}) {params.reference} > {log} 2>&1"


rule natural:
    message:
        "Natural-bed study done"
    input:
        natural_outputs(),
    localrule: True
