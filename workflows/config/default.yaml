# The pipeline's default run: the paper's five configurations, trained with the walking recipe
# (validated by workflows/schemas/config.schema.yaml; machine facts such as threads, memory and
# the executor are in workflows/profiles/):
#   snakemake --cores 2 figures
# The recipe departs from the paper's Table III where the campaign found it must to walk at
# this budget (results/reference/CAMPAIGN.md); each departure is marked "not from the paper"
# below, and workflows/config/paper.yaml restores the paper's settings (a faithful run that does
# not walk at this budget). Each `train` key is the `mlpcpg train` option of the same name
# (those under `sac:` too: `--updates-per-step`).
# Measured: the reference set (these settings, 5 configurations x 2 seeds, results/reference/)
# took 587 min of training, about 5 hours on 2 cores at 65-90 environment steps/s per run, two
# runs side by side (52-72 min per 250k-step run).
# Every configuration walks and steers with it (heading hold 9-10/10 on both seeds, walk checks
# in results/reference/README.md), but adaptive-free's f falls to its lower bound in the first
# 10k steps (its oscillators stand still).
configurations: [fixed-1.5hz, fixed-3hz, adaptive-curve, adaptive-free, baseline-phase-mlp]
seeds: [0, 1]  # the reference set's; --config 'seeds=[0, 1, 2]' for a third
task: steer  # not from the paper: commands drawn per episode (v_x 0-2 m/s, v_y +-0.5 m/s, yaw
             # rate +-1 rad/s); the paper's reduced task is `forward`, its section III-H `paper`
train:
  steps: 250000
  learning_starts: 5000
  eval_interval: 10000
  eval_episodes: 5
  eval_yaw_rate: 0.5  # the in-training evaluation also turns at +-0.5 rad/s, and best_policy.pt
                      # is chosen on walking and turning (changes no training number)
  log_interval: 1000
  checkpoint_interval: 10000
  checkpoint_seconds: 120  # a machine fact: a session's end loses at most 2 min of a run
  replay_capacity: 1000000
  cpg_init: mirror-trot  # not from the paper: coupling and phase bias start from a trot prior
                         # that is its own mirror image (the right hip rolls half a cycle on)
  cpg_start: locked  # not from the paper: episodes start with the phases on that trot pattern
  learn_coupling: false  # not from the paper: coupling and phase bias held at the prior; learned,
                         # they drove the oscillators 3.4 Hz faster than f, so f would not set
                         # the step frequency the configurations compare
  filters: false  # not from the paper: no Butterworth filters (Fig. 4 has them)
  xi_bound: 6.283185307179586  # [rad/s] MLP-CPG phase feedback bound (2 pi)
  collector: inline  # inline, or process: collect beside the learner on a second core
  sac:
    next_cpg_state: recomputed  # not from the paper: the critic target's c' from the current actor
    updates_per_step: 1  # not from the paper (4): about 3x the environment steps per hour
    mirror_probability: 0.5  # not from the paper: each sampled transition replaced by its
                             # left-right mirror image with probability 1/2
    mirror_loss_weight: 1.0  # not from the paper: the actor's mirror symmetry loss (Yu et al.
                             # 2018), the lever that made the policy turn both ways
    temporal_weight: 0.1  # not from the paper: lambda_T of eq. 4 at 100x Table III's 1e-3; with
                          # it the oscillators, not the setpoint chi, move the joints
evaluate:  # section IV protocol (mlpcpg.settings.evaluation_settings)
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
