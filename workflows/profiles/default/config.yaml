# Machine facts for one workstation (2 cores, a few GB of RAM), the machine the reference
# timings were measured on. Use with:
#   snakemake --workflow-profile workflows/profiles/default figures
# (Snakemake only finds a default profile by itself under profiles/default/; this one must be
# named. Without any profile the rules' own threads/resources apply, which equal these.)
cores: 2
printshellcmds: true
show-failed-logs: true
keep-going: true
# A killed training job leaves no outputs, only its rolling checkpoint.pt; rerunning it
# continues from there (the rule passes --resume).
rerun-incomplete: true
# Global limits the scheduler packs jobs into.
resources:
  mem_mb: 8000
# One training job per run (train_jobs: per-run, the schema's default). Grouping a
# configuration's seeds in one learner (`--config train_jobs=per-configuration`, mlpcpg train
# --seeds) gives the same run folders and bit-identical runs, but on this 2-core machine a
# group of 6 made 0.69x the environment steps/s of two single runs side by side (idle machine,
# 2026-12-16, tests/benchmarks/test_bench_group.py), so it is not the default here.
# No set-threads: the rules' own threads (one each; a train or train_group job one more per
# collector process or PPO worker) already fit; a fixed `train: 1` would undercount those
# helpers. Two 1-thread groups run side by side (their envs step in the learner's process).
set-resources:
  train:
    mem_mb: 2000  # peak ~0.5 GB at the smoke budget, ~1 GB with a 200k-step replay buffer
