# The run folder of each configuration and seed, whichever rule writes it (config train_jobs).
RUN_FILES = {
    "policy": "results/runs/{configuration}/seed{seed}/policy.pt",
    "metrics": "results/runs/{configuration}/seed{seed}/metrics.csv",
    "run_info": "results/runs/{configuration}/seed{seed}/run.json",
}


if not grouped_training():

    rule train:
        """SAC training of one configuration and seed (section III-G).

        `--resume` continues from the rolling results/runs/.../checkpoint.pt after a kill; that
        checkpoint is deliberately not an output, so Snakemake keeps it when a job fails.
        """
        output:
            **RUN_FILES,
        params:
            out=lambda wildcards, output: os.path.dirname(output.policy),
            task=config["task"],
            options=train_options(),
            # collector or PPO worker processes take some of the job's cores; torch the rest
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

else:

    rule train_group:
        """SAC training of every seed of one configuration as one group in one learner
        (mlpcpg/training/group.py): the same run folders, the same resume (every run's
        checkpoint.pt, written together, none of them an output), one job.

        The process collector's work (stepping the group's environments) goes to one worker
        process, which takes one of the job's cores.
        """
        output:
            **{name: expand(path, configuration="{configuration}", seed=config["seeds"])
               for name, path in RUN_FILES.items()},
        params:
            # a template: mlpcpg fills in each seed
            out=lambda wildcards: f"results/runs/{wildcards.configuration}/seed{{seed}}",
            seeds=" ".join(map(str, config["seeds"])),
            task=config["task"],
            options=train_options(),
            env_workers=helper_processes(),
            learner_threads=lambda wildcards, threads: max(1, threads - helper_processes()),
        log:
            "results/logs/train/{configuration}/group.log",
        benchmark:
            "results/benchmarks/train/{configuration}/group.tsv"
        threads: 1 + helper_processes()
        resources:
            mem_mb=1000 * (1 + len(config["seeds"])),
        shell:
            "mlpcpg train --configuration {wildcards.configuration} --seeds {params.seeds}"
            " --task {params.task} --out '{params.out}' {params.options}"
            " --env-workers {params.env_workers} --threads {params.learner_threads}"
            " --resume --no-progress > {log} 2>&1"
