rule train:
    """SAC training of one configuration and seed (section III-G).

    `--resume` continues from the rolling results/runs/.../checkpoint.pt after a kill; that
    checkpoint is deliberately not an output, so Snakemake keeps it when a job fails.
    """
    output:
        policy="results/runs/{configuration}/seed{seed}/policy.pt",
        metrics="results/runs/{configuration}/seed{seed}/metrics.csv",
        run_info="results/runs/{configuration}/seed{seed}/run.json",
    params:
        out=lambda wildcards, output: os.path.dirname(output.policy),
        task=config["task"],
        # every key of the config's train block, as the `mlpcpg train` option of its name (the
        # PPO settings only for a PPO run)
        options=cli_options({key: value for key, value in config["train"].items()
                             if key != "ppo" or config["train"]["algo"] == "ppo"}),
        # collector or PPO worker processes take some of the job's cores; torch gets the rest
        learner_threads=lambda wildcards, threads: max(1, threads - helper_processes()),
    log:
        "results/logs/train/{configuration}/seed{seed}.log",
    benchmark:
        "results/benchmarks/train/{configuration}/seed{seed}.tsv"
    threads: 1 + helper_processes()
    resources:
        mem_mb=2000,
    shell:
        "mlpcpg train --configuration {wildcards.configuration} --seed {wildcards.seed}"
        " --task {params.task} --out {params.out} {params.options}"
        " --threads {params.learner_threads} --resume --no-progress > {log} 2>&1"
