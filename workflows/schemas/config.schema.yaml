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
  task:
    description: >
      Initial-state and goal distribution of training: `paper` (section III-H), `forward`
      (1 m/s straight ahead, the reduced task for short budgets) or `steer` (commands drawn
      per episode from v_x in [0, 2] m/s, v_y in [-0.5, 0.5] m/s, yaw rate in [-1, 1] rad/s).
    type: string
    enum: [forward, steer, paper]
    default: forward
  train:
    description: SAC training budget and bookkeeping, in environment steps of 0.04 s.
    type: object
    additionalProperties: false
    default: {}
    properties:
      steps: {type: integer, minimum: 1, default: 200000, description: environment steps per run}
      learning_starts:
        {type: integer, minimum: 0, default: 5000, description: steps before the first update}
      eval_interval: {type: integer, minimum: 1, default: 10000}
      eval_episodes: {type: integer, minimum: 1, default: 5}
      log_interval: {type: integer, minimum: 1, default: 1000}
      checkpoint_interval: {type: integer, minimum: 1, default: 10000}
      replay_capacity: {type: integer, minimum: 1, default: 1000000}
      cpg_init:
        type: string
        enum: [zero, trot]
        default: zero
        description: initial coupling and phase bias of the MLP-CPG actors (`mlpcpg train --cpg-init`)
      phase_features:
        type: string
        enum: [wrapped, sincos]
        default: wrapped
        description: >
          how the MLP-CPG actor and critics see the phases: wrapped (theta mod 2 pi, the
          paper) or sincos (`mlpcpg train --phase-features`)
      xi_bound:
        type: number
        exclusiveMinimum: 0
        default: 6.283185307179586
        description: "[rad/s] bound of the MLP-CPG phase feedback xi (`mlpcpg train --xi-bound`)"
      collector:
        type: string
        enum: [inline, process]
        default: inline
        description: >
          `inline` collects and learns in turn on one core; `process` collects in a child
          process beside the learner, one environment step behind it (`mlpcpg train
          --collector`, mlpcpg/rl/collector.py), and the train job takes one more core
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
      trials: {type: integer, minimum: 1, default: 10, description: trials per scenario}
  snapshots:
    description: The policy photographed for Fig. 1 and 11, and how (`mlpcpg snapshots`).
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
        description: training seed of the one-run panels (Fig. 7D, 9, 10); null = lowest
