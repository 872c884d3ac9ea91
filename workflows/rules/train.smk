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
        steps=config["train"]["steps"],
        learning_starts=config["train"]["learning_starts"],
        eval_interval=config["train"]["eval_interval"],
        eval_episodes=config["train"]["eval_episodes"],
        log_interval=config["train"]["log_interval"],
        checkpoint_interval=config["train"]["checkpoint_interval"],
        replay_capacity=config["train"]["replay_capacity"],
        cpg_init=config["train"]["cpg_init"],
        phase_features=config["train"]["phase_features"],
        xi_bound=config["train"]["xi_bound"],
        collector=config["train"]["collector"],
        # a process collector takes one of the job's cores; the learner's torch gets the rest
        learner_threads=lambda wildcards, threads: max(
            1, threads - (config["train"]["collector"] == "process")),
    log:
        "results/logs/train/{configuration}/seed{seed}.log",
    benchmark:
        "results/benchmarks/train/{configuration}/seed{seed}.tsv"
    threads: 1 + (config["train"]["collector"] == "process")
    resources:
        mem_mb=2000,
    shell:
        "mlpcpg train --config {wildcards.configuration} --seed {wildcards.seed}"
        " --task {params.task} --steps {params.steps} --out {params.out}"
        " --learning-starts {params.learning_starts} --eval-interval {params.eval_interval}"
        " --eval-episodes {params.eval_episodes} --log-interval {params.log_interval}"
        " --checkpoint-interval {params.checkpoint_interval}"
        " --replay-capacity {params.replay_capacity} --cpg-init {params.cpg_init}"
        " --phase-features {params.phase_features} --xi-bound {params.xi_bound}"
        " --collector {params.collector}"
        " --threads {params.learner_threads}"
        " --resume --no-progress > {log} 2>&1"
