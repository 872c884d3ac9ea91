rule evaluate:
    """Section IV evaluations of one trained policy: velocity sweep and ramp, gait,
    trajectory following, robustness (the paper's four tests and the graded terrains,
    config evaluate.robustness_scenes; success: no fall and progress_fraction of the
    commanded distance), learned CPG parameters (tables: columns.py TABLES)."""
    input:
        policy=DELIVERED_POLICY,
    output:
        **eval_outputs("results/eval/{configuration}/seed{seed}"),
    params:
        out=lambda wildcards, output: os.path.dirname(output.velocity_sweep),
        options=cli_options(config["evaluate"]),
    log:
        "results/logs/evaluate/{configuration}/seed{seed}.log",
    benchmark:
        "results/benchmarks/evaluate/{configuration}/seed{seed}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "mlpcpg evaluate --checkpoint {input.policy} --config {wildcards.configuration}"
        " --out {params.out} {params.options}"
        " > {log} 2>&1"
