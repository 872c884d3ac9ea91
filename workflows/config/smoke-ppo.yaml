# Smoke test of the PPO path (rsl-rl-lib): one tiny PPO run of one configuration.
#   snakemake results/runs/adaptive-curve/seed0/policy.pt --cores 2 \
#       --configfile workflows/config/smoke.yaml workflows/config/smoke-ppo.yaml
# Merged over default.yaml and, as above, over smoke.yaml. The numbers it produces mean nothing.
configurations: [adaptive-curve]
seeds: [0]
train:
  algo: ppo
  steps: 384
  log_interval: 128
  eval_interval: 384
  checkpoint_interval: 384
  ppo:
    num_envs: 4
    workers: 1
    num_steps_per_env: 16
    num_mini_batches: 2
snapshots:
  configuration: adaptive-curve
