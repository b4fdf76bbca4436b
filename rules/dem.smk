# One DEM threshold case per job, one core each: `--cores N` runs N cases at once.
# Outputs are protected (read-only once written) so a rerun never overwrites a finished
# case; a case whose settings or DEM code change gets a new name (hash) instead.


rule dem_case:
    message:
        "DEM threshold of {wildcards.case}"
    input:
        "yade_scripts/run_case.py",
    output:
        protected("results/dem/cases/{case}.json"),
    log:
        "logs/dem/{case}.log",
    benchmark:
        "benchmarks/snakemake/dem/{case}.tsv"
    resources:
        runtime=30,
        mem_mb=800,
    threads: 1
    params:
        python=PYTHON,
        configs=CONFIG_ARGS,
    shell:
        "{params.python} scripts/dem_case.py {params.configs} --case {wildcards.case} --out {output} > {log} 2>&1"
