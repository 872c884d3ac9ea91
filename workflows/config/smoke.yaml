# Smoke test: every rule runs on a tiny budget, the whole DAG in minutes on 2 cores.
#   snakemake --cores 2 figures --configfile workflows/config/smoke.yaml
# Snakemake merges this file over default.yaml (the Snakefile's configfile): keys not given
# here keep their default value. The numbers it produces mean nothing.
seeds: [0, 1]
train:
  steps: 300
  learning_starts: 100
  eval_interval: 300
  eval_episodes: 1
  log_interval: 100
  checkpoint_interval: 300
  replay_capacity: 1000
evaluate:
  speed_step: 2.0  # sweep 0, 2, 4 m/s
  sweep_seconds: 2.0
  warmup_seconds: 0.1  # untrained policies fall within ~0.3 s: keep steady-state rows
  frequency_window_seconds: 1.0
  ramp_seconds: 2.0
  ramp_hold_seconds: 1.0
  sliding_window_seconds: 1.0
  trajectory_seconds: 2.0
  robustness_seconds: 2.0
  trials: 2
  robustness_scenes: paper  # the graded terrains are covered by tests/test_evaluation_cli.py
snapshots:
  frames: 2
  width: 160
  height: 120
videos:
  seconds: 2.0
  width: 64
  height: 48
walk_check:
  episodes: 1
