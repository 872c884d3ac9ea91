$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Experiment facts of the MLP-CPG replication pipeline (workflows/config/*.yaml).
  Machine facts (threads, memory, executor) belong in workflows/profiles/, not here.
  Every object forbids unknown keys, so a typo fails at parse time instead of being ignored.
type: object
additionalProperties: false
properties:
  configurations:
    description: Policy configurations to train and compare (section IV-A of the paper).
    type: array
    minItems: 1
    uniqueItems: true
    items:
      type: string
      # Must equal mlpcpg.configurations.CONFIGURATIONS (checked by tests/test_pipeline.py).
      enum: [fixed-1.5hz, fixed-3hz, fixed-2hz, adaptive-curve, adaptive-free,
             baseline-phase-mlp]
    default: [fixed-1.5hz, fixed-3hz, adaptive-curve, adaptive-free, baseline-phase-mlp]
  seeds:
    description: Training seeds; every configuration is trained once per seed.
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 0}
    default: [0, 1, 2]
  train_jobs:
    description: >
      How the runs are trained: `per-run`, one `train` job per configuration and seed, or
      `per-configuration`, one `train_group` job per configuration training all its seeds in
      one learner (`mlpcpg train --seeds`, mlpcpg/group_train.py), each run into its own
      folder as `per-run` writes it (SAC only: PPO runs train one per job). On the CPU with
      one learner thread a run of a group is bit-identical to the run trained alone, so this
      is a machine fact: profiles set it (the workstation profile groups, the SLURM profile
      keeps one run per job).
    type: string
    enum: [per-run, per-configuration]
    default: per-run
  task:
    description: >
      Initial-state and goal distribution of training: `paper` (section III-H), `forward`
      (1 m/s straight ahead, the reduced task for short budgets) or `steer` (commands drawn
      per episode from v_x in [0, 2] m/s, v_y in [-0.5, 0.5] m/s, yaw rate in [-1, 1] rad/s)
      or `turn` (`steer` with v_y = 0).
    type: string
    enum: [forward, steer, turn, paper]
    default: forward
  train:
    description: >
      One training run's settings: every TrainConfig and SACConfig field (mlpcpg/train_config.py,
      mlpcpg/rl/sac.py) but the configuration and seed (the wildcards), the task (above) and
      torch threads (a machine fact, from the job's threads). Each key is the `mlpcpg train`
      option of the same name; tests/test_pipeline.py checks names, types, defaults, allowed
      values and bounds against the dataclasses. Budgets are environment steps of 0.04 s.
    type: object
    additionalProperties: false
    default: {}
    properties:
      steps:
        type: integer
        minimum: 1
        default: 200000
        description: >
          environment steps (25 Hz) (`--steps`)
      command_resample_s:
        type: number
        minimum: 0
        default: 0.0
        description: >
          [s] draw a new command from the task's ranges every this many seconds within a
          training episode; 0: one per episode (not from the paper) (`--command-resample-s`)
      yaw_rate_kernel:
        type: number
        exclusiveMaximum: 0
        default: -1.87
        description: >
          [s^2/rad^2] width c of the yaw velocity reward kernel in training episodes (Table V:
          -1.87; other values are not from the paper) (`--yaw-rate-kernel`)
      learning_starts:
        type: integer
        minimum: 0
        default: 5000
        description: >
          steps collected with the initial policy before the first update (`--learning-starts`)
      replay_capacity:
        type: integer
        minimum: 1
        default: 1000000
        description: >
          replay buffer size [transitions] (`--replay-capacity`)
      log_interval:
        type: integer
        minimum: 1
        default: 1000
        description: >
          steps between metrics.csv rows (`--log-interval`)
      eval_interval:
        type: integer
        minimum: 1
        default: 10000
        description: >
          steps between deterministic evaluations (`--eval-interval`)
      eval_episodes:
        type: integer
        minimum: 1
        default: 5
        description: >
          episodes per evaluation (`--eval-episodes`)
      eval_yaw_rate:
        type: number
        minimum: 0
        default: 0.0
        description: >
          yaw-rate command [rad/s] of the in-training turning evaluation: eval_episodes more
          episodes at +this and at -this each, and best_policy.pt chosen by walk rate plus
          tracked rate; 0: none (not from the paper) (`--eval-yaw-rate`)
      checkpoint_interval:
        type: integer
        minimum: 1
        default: 10000
        description: >
          steps between checkpoints (`--checkpoint-interval`)
      checkpoint_seconds:
        type: number
        exclusiveMinimum: 0
        default: 300.0
        description: >
          [s] also checkpoint once this much wall time has passed since the last checkpoint (a
          machine fact: may change on resume) (`--checkpoint-seconds`)
      cpg_init:
        type: string
        enum: [zero, trot, mirror-trot]
        default: zero
        description: >
          MLP-CPG initial coupling and phase bias: zero, a trot prior, or mirror-trot, the
          trot prior with the right hip rolls half a cycle on (the last two not from the
          paper) (`--cpg-init`)
      phase_features:
        type: string
        enum: [wrapped, sincos]
        default: wrapped
        description: >
          how the MLP-CPG networks see the phases: wrapped (theta mod 2 pi, the paper) or sincos
          (`--phase-features`)
      xi_bound:
        type: number
        exclusiveMinimum: 0
        default: 6.283185307179586
        description: >
          [rad/s] bound of the MLP-CPG phase feedback xi (`--xi-bound`)
      cpg_start:
        type: string
        enum: [paper, locked]
        default: paper
        description: >
          initial CPG state of an episode: paper (random phase per oscillator, section III-H) or
          locked (trot pattern with one random common phase; not from the paper) (`--cpg-start`)
      initial_amplitude:
        type: number
        exclusiveMinimum: 0.0
        exclusiveMaximum: 1.4
        default: 0.2
        description: >
          hip pitch and knee CPG amplitude of the untrained actor (not from the paper)
          (`--initial-amplitude`)
      learn_coupling:
        type: boolean
        default: true
        description: >
          train the MLP-CPG coupling and phase bias (the paper); --no-learn-coupling holds them
          at cpg_init (`--learn-coupling`)
      filters:
        type: boolean
        default: true
        description: >
          the Butterworth observation and action filters of Fig. 4; --no-filters trains and
          checks without them (not from the paper) (`--filters`)
      collector:
        type: string
        enum: [inline, process]
        default: inline
        description: >
          inline: collect and learn in turn; process: collect in a child process while the
          learner updates (uses a second core) (`--collector`)
      device:
        type: string
        enum: [cpu, cuda]
        default: cpu
        description: >
          torch device of the learner of a group of runs (mlpcpg train --seeds): cpu, or cuda
          (a GPU rounds otherwise than the CPU) (`--device`)
      algo:
        type: string
        enum: [sac, ppo]
        default: sac
        description: >
          trainer: sac (the paper's SAC, Table III) or ppo (rsl-rl-lib's PPO over vectorised
          envs; not from the paper) (`--algo`)
      discount:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.95
        description: >
          discount gamma (`--discount`)
      target_smoothing:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.999
        description: >
          Polyak coefficient of the target critics: target <- 0.999 target + 0.001 online
          (`--target-smoothing`)
      learning_rate:
        type: number
        exclusiveMinimum: 0
        default: 0.0003
        description: >
          Adam(W) learning rate of actor, critics and temperature (`--learning-rate`)
      cpg_learning_rate:
        type: number
        exclusiveMinimum: 0
        default: 0.0003
        description: >
          learning rate of the coupling and phase bias (open) (`--cpg-learning-rate`)
      weight_decay:
        type: number
        minimum: 0
        default: 1.0e-06
        description: >
          decoupled (AdamW) weight decay; the paper says only 'weight decay'
          (mlpcpg/rl/optim.py) (`--weight-decay`)
      batch_size:
        type: integer
        minimum: 1
        default: 128
        description: >
          minibatch size (`--batch-size`)
      updates_per_step:
        type: integer
        minimum: 1
        default: 4
        description: >
          gradient updates per environment step (the paper's 'gradient update steps 4')
          (`--updates-per-step`)
      temporal_weight:
        type: number
        minimum: 0
        default: 0.001
        description: >
          lambda_T of eq. 4 (`--temporal-weight`)
      spatial_weight:
        type: number
        minimum: 0
        default: 0.001
        description: >
          lambda_S of eq. 4 (`--spatial-weight`)
      spatial_noise_std:
        type: number
        minimum: 0
        default: 0.05
        description: >
          delta of eq. 4, std of the perturbation of the robot observation (open)
          (`--spatial-noise-std`)
      frequency_weight:
        type: number
        minimum: 0
        default: 0.01
        description: >
          lambda_f of eq. 5 (configurations with the frequency loss only) (`--frequency-weight`)
      initial_temperature:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: >
          initial entropy temperature alpha (open) (`--initial-temperature`)
      target_entropy:
        type: [number, 'null']
        default: null
        description: >
          target entropy (open; none: -action_dim) (`--target-entropy`)
      critic_hidden:
        type: integer
        minimum: 1
        default: 256
        description: >
          width of the critics' two hidden layers (`--critic-hidden`)
      next_cpg_state:
        type: string
        enum: [stored, recomputed, action]
        default: stored
        description: >
          next CPG state for the critics: stored (made by the acting policy, the paper),
          recomputed (by the current actor) or action (scored with the action)
          (`--next-cpg-state`)
      mirror_probability:
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
        description: >
          probability that a sampled transition is replaced by its left-right mirror image
          (not from the paper) (`--mirror-probability`)
      mirror_loss_weight:
        type: number
        minimum: 0
        default: 0.0
        description: >
          weight of the actor's mirror symmetry loss |mu(mirror s, mirror c) - mirror
          mu(s, c)|^2 (not from the paper) (`--mirror-loss-weight`)
      learner:
        type: string
        enum: [sac, crossq, droq]
        default: sac
        description: >
          the learner: sac (the paper), crossq (batch-renormalised critics without target
          critics) or droq (critics with dropout and layer normalisation); not from the paper
          but sac (`--learner`)
      adam_beta1:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.9
        description: >
          beta1 of Adam(W) for actor, critics and temperature (CrossQ: 0.5) (`--adam-beta1`)
      policy_delay:
        type: integer
        minimum: 1
        default: 1
        description: >
          actor and temperature updated at every k-th critic update (CrossQ: 3; DroQ:
          updates_per_step, one actor step per env step) (`--policy-delay`)
      renorm_warmup:
        type: integer
        minimum: 0
        default: 1000
        description: >
          crossq: critic batches normalised as plain batch normalization before batch
          renormalization starts (`--renorm-warmup`)
      critic_dropout:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.01
        description: >
          droq: dropout probability of the critics' hidden layers in training
          (`--critic-dropout`)
      ppo:
        description: >
          PPO settings (with algo ppo): every PPOConfig field (mlpcpg/rl/ppo_settings.py),
          as the `mlpcpg train --ppo-<field-name>` option.
        type: object
        additionalProperties: false
        default: {}
        properties:
          num_envs:
            type: integer
            minimum: 1
            default: 16
            description: >
              environments stepped together (`--ppo-num-envs`)
          workers:
            type: integer
            minimum: 0
            default: 2
            description: >
              processes stepping them (a machine fact: may change on resume) (`--ppo-workers`)
          num_steps_per_env:
            type: integer
            minimum: 2
            default: 24
            description: >
              rollout length per iteration [env steps] (`--ppo-num-steps-per-env`)
          num_learning_epochs:
            type: integer
            minimum: 1
            default: 5
            description: >
              passes over each rollout (`--ppo-num-learning-epochs`)
          num_mini_batches:
            type: integer
            minimum: 1
            default: 4
            description: >
              minibatches per pass (`--ppo-num-mini-batches`)
          clip_param:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.2
            description: >
              PPO clipping of the probability ratio (`--ppo-clip-param`)
          discount:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.99
            description: >
              discount gamma: a 4 s horizon at 25 Hz (SAC uses Table III's 0.95)
              (`--ppo-discount`)
          gae_lambda:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.95
            description: >
              GAE lambda (`--ppo-gae-lambda`)
          value_loss_coef:
            type: number
            minimum: 0
            default: 1.0
            description: >
              weight of the value loss (`--ppo-value-loss-coef`)
          entropy_coef:
            type: number
            minimum: 0
            default: 0.001
            description: >
              entropy bonus (rsl-rl: 0.01; small here, see code) (`--ppo-entropy-coef`)
          learning_rate:
            type: number
            exclusiveMinimum: 0
            default: 0.001
            description: >
              initial learning rate, adapted to desired_kl (`--ppo-learning-rate`)
          desired_kl:
            type: number
            exclusiveMinimum: 0
            default: 0.01
            description: >
              target KL of rsl-rl's adaptive learning rate (`--ppo-desired-kl`)
          max_grad_norm:
            type: number
            exclusiveMinimum: 0
            default: 1.0
            description: >
              gradient clipping norm (`--ppo-max-grad-norm`)
          critic_hidden:
            type: integer
            minimum: 1
            default: 256
            description: >
              width of the critic's two hidden layers (`--ppo-critic-hidden`)
          critic_activation:
            type: string
            enum: [elu, relu, tanh]
            default: elu
            description: >
              activation of the critic (`--ppo-critic-activation`)
          temporal_weight:
            type: number
            minimum: 0
            default: 0.001
            description: >
              lambda_T of eq. 4 (`--ppo-temporal-weight`)
          spatial_weight:
            type: number
            minimum: 0
            default: 0.001
            description: >
              lambda_S of eq. 4 (`--ppo-spatial-weight`)
          spatial_noise_std:
            type: number
            minimum: 0
            default: 0.05
            description: >
              delta of eq. 4 (`--ppo-spatial-noise-std`)
          frequency_weight:
            type: number
            minimum: 0
            default: 0.01
            description: >
              lambda_f of eq. 5 (`--ppo-frequency-weight`)
          mirror_augmentation:
            type: boolean
            default: false
            description: >
              append the left-right mirror image of every minibatch sample to it (not from the
              paper) (`--ppo-mirror-augmentation`)
          mirror_loss_weight:
            type: number
            minimum: 0
            default: 0.0
            description: >
              weight of the actor's mirror symmetry loss, summed over the joints as SAC's (not
              from the paper) (`--ppo-mirror-loss-weight`)
  evaluate:
    description: >
      Section IV evaluation protocol, one `mlpcpg evaluate --<key-with-dashes>` option per key
      (mlpcpg.evaluation.settings.EvalSettings; defaults are the documented protocol).
    type: object
    additionalProperties: false
    default: {}
    properties:
      seed: {type: integer, minimum: 0, default: 0, description: initial states, terrains, throws}
      speed_step: {type: number, exclusiveMinimum: 0, default: 0.5, description: "[m/s]"}
      max_speed: {type: number, exclusiveMinimum: 0, default: 4.0, description: "[m/s]"}
      sweep_seconds: {type: number, exclusiveMinimum: 0, default: 10.0}
      warmup_seconds: {type: number, exclusiveMinimum: 0, default: 3.0}
      frequency_window_seconds: {type: number, exclusiveMinimum: 0, default: 4.0}
      ramp_seconds: {type: number, exclusiveMinimum: 0, default: 20.0}
      ramp_hold_seconds: {type: number, exclusiveMinimum: 0, default: 5.0}
      sliding_window_seconds: {type: number, exclusiveMinimum: 0, default: 3.0}
      trajectory_seconds: {type: number, exclusiveMinimum: 0, default: 35.0}
      target_speed: {type: number, exclusiveMinimum: 0, default: 0.6, description: "[m/s]"}
      robustness_seconds: {type: number, exclusiveMinimum: 0, default: 10.0}
      robustness_speed: {type: number, exclusiveMinimum: 0, default: 1.0, description: "[m/s]"}
      trials:
        type: integer
        minimum: 1
        default: 20
        description: trials per scenario (success rates with Wilson 95 % intervals)
  snapshots:
    description: The policy photographed for Fig. 1 and 10, and how (`mlpcpg snapshots`).
    type: object
    additionalProperties: false
    default: {}
    properties:
      configuration:
        type: string
        enum: [fixed-1.5hz, fixed-3hz, fixed-2hz, adaptive-curve, adaptive-free,
             baseline-phase-mlp]
        default: adaptive-curve
        description: must be one of `configurations`
      run_seed:
        {type: integer, minimum: 0, default: 0, description: training seed, one of `seeds`}
      frames: {type: integer, minimum: 1, default: 6, description: frames per scene}
      width: {type: integer, minimum: 16, default: 320, description: "[px]"}
      height: {type: integer, minimum: 16, default: 240, description: "[px]"}
      speed: {type: number, exclusiveMinimum: 0, default: 1.0, description: "[m/s] forward"}
      seed: {type: integer, minimum: 0, default: 0, description: initial-state seed}
  videos:
    description: >
      Rollout videos of every trained policy, one per scene, one `mlpcpg video
      --<key-with-dashes>` option per key (mlpcpg.figures.video_settings.VideoSettings).
    type: object
    additionalProperties: false
    default: {}
    properties:
      seconds:
        {type: number, exclusiveMinimum: 0, default: 10.0, description: "[s] episode length"}
      fps:
        type: number
        exclusiveMinimum: 0
        maximum: 25.0
        default: 12.5
        description: "[Hz] frames per second: 25 Hz (the policy rate) divided by a whole number"
      width: {type: integer, minimum: 16, default: 320, description: "[px]"}
      height: {type: integer, minimum: 16, default: 240, description: "[px]"}
      speed: {type: number, minimum: 0, default: 1.0, description: "[m/s] forward command"}
      seed: {type: integer, minimum: 0, default: 0, description: initial-state seed}
  walk_check:
    description: >
      The walk checks of every trained policy (plain, heading hold, yaw rates +-0.5 rad/s;
      mlpcpg.evaluation.walk_checks), one `mlpcpg walk-check --<key>` option per key.
    type: object
    additionalProperties: false
    default: {}
    properties:
      episodes:
        type: integer
        minimum: 1
        default: 20
        description: episodes of 10 s per mode (rates with Wilson 95 % intervals)
      speed:
        {type: number, exclusiveMinimum: 0, default: 1.0, description: "[m/s] forward command"}
  figures:
    description: Settings of `mlpcpg figures`.
    type: object
    additionalProperties: false
    default: {}
    properties:
      seed:
        type: [integer, "null"]
        minimum: 0
        default: null
        description: training seed of the one-run panels (Fig. 6D, 8, 9); null = lowest
