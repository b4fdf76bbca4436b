rule merge:
    message:
        "Merge DEM cases with the analytic thresholds into results/tables"
    input:
        cases=case_files(),
    output:
        thresholds=f"{OUT}/tables/thresholds.csv",
        tables=table_outputs(),
    log:
        "logs/merge.log",
    benchmark:
        "benchmarks/snakemake/merge.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    threads: 1
    params:
        python=PYTHON,
        configs=CONFIG_ARGS,
    shell:
        "{params.python} scripts/merge.py {params.configs} --cases {input.cases} --out {output.thresholds} "
        "--tables-dir $(dirname {output.thresholds}) > {log} 2>&1"
