# DEM error against run time (issue 5): every cost/accuracy knob over a range, against the
# analytic rolling threshold or an extrapolated finest clump. `snakemake convergence`.
# The YADE part re-executes itself under Debian's python3 (library mode; SHIELDS_YADE_PYTHON
# overrides it), its worker processes one core each.


rule convergence_runs:
    message:
        "DEM convergence runs (every knob of the convergence section, {threads} worker processes)"
    input:
        "yade_scripts/convergence.py",
        "yade_scripts/dem.py",
    output:
        f"{OUT}/convergence/runs.jsonl",
    log:
        "logs/convergence/runs.log",
    benchmark:
        "benchmarks/snakemake/convergence_runs.tsv"
    resources:
        runtime=60,
        mem_mb=1600,
    threads: 2
    params:
        python=PYTHON,
        configs=CONFIG_ARGS,
    shell:
        "OMP_NUM_THREADS=1 {params.python} yade_scripts/convergence.py run {params.configs} "
        "--out {output} --jobs {threads} > {log} 2>&1"


rule convergence_table:
    message:
        "DEM error against run time: table, figure and summary"
    input:
        f"{OUT}/convergence/runs.jsonl",
    output:
        csv=f"{OUT}/convergence/error_vs_runtime.csv",
        png=report(f"{OUT}/convergence/error_vs_runtime.png", caption="../report/convergence.rst", category="Numerics"),
        md=f"{OUT}/convergence/summary.md",
    log:
        "logs/convergence/table.log",
    benchmark:
        "benchmarks/snakemake/convergence_table.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    threads: 1
    params:
        python=PYTHON,
        configs=CONFIG_ARGS,
    shell:
        "MPLBACKEND=Agg {params.python} yade_scripts/convergence.py table {params.configs} --runs {input} "
        "--out-dir $(dirname {output.csv}) > {log} 2>&1"


rule convergence:
    message:
        "DEM convergence study done"
    input:
        rules.convergence_table.output,
    localrule: True
