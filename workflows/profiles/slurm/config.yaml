# Machine facts for a SLURM cluster, read by snakemake-executor-plugin-slurm:
#   pip install -c constraints.txt -e ".[slurm]"    # the pinned plugin (setup.sh: dev extra)
#   snakemake --workflow-profile workflows/profiles/slurm figures
# Run it on the login node, with the project venv on a file system the nodes share. Each job
# is one sbatch submission; the head process only schedules. On a cluster without accounting
# (no slurmdbd) add --slurm-status-command squeue. Tested end to end on a one-node cluster
# (.ci/slurm-cluster, tests/test_slurm.py): see workflows/README.md.
executor: slurm
jobs: 30  # jobs queued or running at once (15 training runs at the default config)
latency-wait: 60  # [s] shared file systems may show outputs late
printshellcmds: true
show-failed-logs: true
keep-going: true
rerun-incomplete: true
# A training job hit by its time limit or preempted is resubmitted and resumes from its
# checkpoint.pt (the rule passes --resume), so a retry loses at most one checkpoint interval
# (checkpoint_interval steps or checkpoint_seconds, 300 s by default).
retries: 2
default-resources:
  # slurm_account: my_account    # the plugin guesses the account when not set
  # slurm_partition: cpu         # default: the cluster's default partition
  runtime: 30  # [min] snapshots, tables and figures take seconds to minutes
  # mem_mb: the rules declare their own (1-2 GB); raise one with set-resources below
# One run per job (config train_jobs: per-run, the schema's default): the cluster runs the 15
# jobs side by side. `--config train_jobs=per-configuration` makes one job per configuration
# instead (mlpcpg train --seeds).
# No set-threads: the rules' own threads are right (one core per job; a train job takes one
# more per collector process or PPO worker, `1 + helper_processes()` in train.smk), and a
# fixed `train: 2` here would override that and undercount PPO's workers.
set-resources:
  train:
    mem_mb: 4000  # replay buffer (1M transitions, allocated lazily) plus the checkpoint copy
    runtime: 480  # [min] 200k steps at ~25 steps/s is ~2.2 h; headroom for slower nodes
    # Training runs on the CPU (pybullet dominates); a GPU would sit idle. If a later
    # version trains on CUDA, request one here:
    # gpu: 1
    # gpu_model: a100
  evaluate:
    runtime: 120
