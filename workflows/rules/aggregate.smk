rule aggregate:
    """Across-seed statistics (IQM with confidence intervals) and the claims table."""
    input:
        eval_tables(),
    output:
        **table_outputs(),
    params:
        evals=eval_dirs(),
        out=lambda wildcards, output: os.path.dirname(output[0]),
    log:
        "results/logs/aggregate.log",
    benchmark:
        "results/benchmarks/aggregate.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "mlpcpg aggregate --evals {params.evals} --out {params.out} > {log} 2>&1"
