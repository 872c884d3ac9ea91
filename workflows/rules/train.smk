# The run folder of each configuration and seed, whichever rule writes it (config train_jobs).
RUN_FILES = {
    "policy": "results/runs/{configuration}/seed{seed}/policy.pt",
    "metrics": "results/runs/{configuration}/seed{seed}/metrics.csv",
    "run_info": "results/runs/{configuration}/seed{seed}/run.json",
}
if config["policy"] == "best":
    RUN_FILES["best_policy"] = "results/runs/{configuration}/seed{seed}/best_policy.pt"
# The actor of each run that every check after training uses (config policy).
DELIVERED_POLICY = RUN_FILES["best_policy" if config["policy"] == "best" else "policy"]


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
            options=lambda wildcards: train_options(wildcards.configuration),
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
        (mlpcpg/training/group_sac_algorithm.py): the same run folders, the same resume (every run's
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
            options=lambda wildcards: train_options(wildcards.configuration),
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


onstart:
    # One line before the first job: how many training jobs and how long they will take here
    # (mlpcpg/training_time.py: the rate of finished runs of the same learner work).
    from mlpcpg.training_time import measured_rate, start_line, steps_done, work

    steps_left = []
    for job in workflow.dag.needrun_jobs():
        if job.rule.name not in ("train", "train_group"):
            continue
        seeds = [job.wildcards.seed] if job.rule.name == "train" else config["seeds"]
        steps_left.append(sum(
            max(0, config["train"]["steps"] - steps_done(
                f"results/runs/{job.wildcards.configuration}/seed{seed}"))
            for seed in seeds))
    key = work(config["train"])
    print(start_line(steps_left, max(1, workflow.cores // (1 + helper_processes())), key,
                     measured_rate(key), cluster=not workflow.local_exec), flush=True)
