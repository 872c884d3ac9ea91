rule snapshots:
    """Frames of one policy in one scene (Fig. 1: flat; Fig. 10: uneven terrain, perturbation,
    stairs, load), rendered headless on the CPU."""
    input:
        policy=snapshot_policy(),
    output:
        "results/snapshots/{scenario}.npz",
    params:
        out=lambda wildcards, output: os.path.dirname(output[0]),
        options=cli_options(
            {k: v for k, v in config["snapshots"].items() if k not in ("configuration", "run_seed")}
        ),
    log:
        "results/logs/snapshots/{scenario}.log",
    benchmark:
        "results/benchmarks/snapshots/{scenario}.tsv"
    wildcard_constraints:
        scenario="|".join(SNAPSHOT_SCENARIOS),
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "mlpcpg snapshots --checkpoint {input.policy} --scenario {wildcards.scenario}"
        " --out {params.out} {params.options} > {log} 2>&1"
