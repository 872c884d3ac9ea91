# Experiment facts of the full replication (validated by workflows/schemas/config.schema.yaml).
# Machine facts (threads, memory, executor) are in workflows/profiles/.
configurations: [fixed-1.5hz, fixed-3hz, adaptive-curve, adaptive-free, baseline-phase-mlp]
seeds: [0, 1, 2]
task: forward
train:
  steps: 200000
  learning_starts: 5000
  eval_interval: 10000
  eval_episodes: 5
  log_interval: 1000
  checkpoint_interval: 10000
  replay_capacity: 1000000
  cpg_init: zero  # MLP-CPG initial coupling and phase bias: zero or trot (mlpcpg train --cpg-init)
  phase_features: wrapped  # MLP-CPG phase inputs: wrapped (theta mod 2 pi, the paper) or sincos
  xi_bound: 6.283185307179586  # [rad/s] MLP-CPG phase feedback bound (2 pi)
  collector: inline  # inline, or process: collect beside the learner on a second core
evaluate:  # section IV protocol (mlpcpg.settings.evaluation)
  seed: 0
  speed_step: 0.5  # [m/s] sweep 0, 0.5, ..., max_speed
  max_speed: 4.0  # [m/s]
  sweep_seconds: 10.0
  warmup_seconds: 3.0
  frequency_window_seconds: 4.0
  ramp_seconds: 20.0
  ramp_hold_seconds: 5.0
  sliding_window_seconds: 3.0
  trajectory_seconds: 35.0
  target_speed: 0.6  # [m/s]
  robustness_seconds: 10.0
  robustness_speed: 1.0  # [m/s]
  trials: 20  # per robustness scenario: 20 of 20 successes read as a rate of 0.84-1 (Wilson 95 %)
  robustness_scenes: all  # the paper's four tests and the graded terrains (paper | graded | all)
  progress_fraction: 0.7  # success: no fall and 70 % of the commanded distance
snapshots:  # Fig. 1 and 10
  configuration: adaptive-curve
  run_seed: 0
  frames: 6
  width: 320
  height: 240
  speed: 1.0  # [m/s]
  seed: 0
videos:  # rollout GIFs of every trained policy, one per scene (mlpcpg video)
  seconds: 10.0
  fps: 12.5  # 25 Hz / k
  width: 640  # [px] the camera 2 m from the robot: about 140 px from feet to trunk top
  height: 360
  speed: 1.0  # [m/s]
  seed: 0
walk_check:  # does each policy walk, hold its heading and turn (mlpcpg walk-check)
  episodes: 20  # of 10 s, per mode (rates with Wilson 95 % intervals: 20/20 reads 0.84-1)
  speed: 1.0  # [m/s]
figures:
  seed: null  # one-run panels: lowest seed
