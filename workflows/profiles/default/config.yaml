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
# Each configuration's seeds train as one group in one learner (mlpcpg train --seeds): the
# same run folders, bit-identical runs (one learner thread), less learner time per run.
config:
  - train_jobs=per-configuration
# No set-threads: the rules' own threads (one each; a train or train_group job one more per
# collector process or PPO worker) already fit; a fixed `train: 1` would undercount those
# helpers. Two 1-thread groups run side by side (their envs step in the learner's process).
set-resources:
  train:
    mem_mb: 2000  # peak ~0.5 GB at the smoke budget, ~1 GB with a 200k-step replay buffer
