# The pipeline config's schema, less what the settings dataclasses say: python -m
# mlpcpg.pipeline_schema --write expands it into config.schema.yaml (x-properties-from:
# the object's properties from the dataclasses named; x-enum-from: the known list).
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
      x-enum-from: configurations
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
      one learner (`mlpcpg train --seeds`, mlpcpg/training/group_sac_algorithm.py), each run into its own
      folder as `per-run` writes it (SAC with learner sac only: PPO, CrossQ and DroQ runs
      train one per job). A run of a group is the run trained alone up to the rounding of the
      batched kernels, so this is a machine fact: profiles set it (the workstation profile
      groups, the SLURM profile keeps one run per job).
    type: string
    enum: [per-run, per-configuration]
    default: per-run
  task:
    description: >
      Initial-state and goal distribution of training: `paper` (section III-H), `forward`
      (1 m/s straight ahead, the reduced task for short budgets) or `steer` (commands drawn
      per episode from v_x in [0, 2] m/s, v_y in [-0.5, 0.5] m/s, yaw rate in [-1, 1] rad/s).
    type: string
    enum: [forward, steer, paper]
    default: forward
  train:
    description: >
      One training run's settings, nested as TrainConfig nests them (mlpcpg/settings/train_config.py):
      every TrainConfig field but the configuration and seed (the wildcards), the task (above)
      and the machine facts (torch threads and env workers, from the job's threads), with the
      SAC settings under `sac` and the PPO settings under `ppo`. Each key is the `mlpcpg train`
      option of the same name (flat: `train.sac.learning_rate` is `--learning-rate`); the
      properties are generated from the dataclasses (mlpcpg/pipeline_schema.py). Budgets are
      environment steps of 0.04 s. A flat block of older configs (SAC settings beside the
      run's) is refused when the workflow is parsed, naming the keys to move under `sac`.
    type: object
    additionalProperties: false
    default: {}
    x-properties-from: train
    properties:
      sac:
        description: >
          SAC settings (Table III and the choices the paper leaves open): every SACConfig
          field (mlpcpg/settings/sac_config.py), as the `mlpcpg train --<field-name>` option.
        type: object
        additionalProperties: false
        default: {}
        x-properties-from: train.sac
      ppo:
        description: >
          PPO settings (with algo ppo): every PPOConfig field (mlpcpg/settings/ppo_config.py),
          as the `mlpcpg train --ppo-<field-name>` option.
        type: object
        additionalProperties: false
        default: {}
        x-properties-from: train.ppo
  train_by_configuration:
    description: >
      Train settings of single configurations, merged over `train` for that configuration's
      runs only, nested as there (`adaptive-free: {min_frequency: 1.0, sac:
      {pre_squash_weight: 0.001}}`). The keys the workflow reads for every configuration
      (steps, algo, collector, ppo, sac.learner, sac.updates_per_step) stay in `train`, and a
      configuration that is not trained may have an entry (an overlay may name configurations
      a run leaves out).
    type: object
    default: {}
    propertyNames:
      x-enum-from: configurations
    additionalProperties:
      type: object
      additionalProperties: false
      x-without-defaults: true
      x-properties-from: train
      properties:
        sac:
          type: object
          additionalProperties: false
          x-properties-from: train.sac
  policy:
    description: >
      Which actor of each run the evaluations, walk checks, snapshots and videos use: `final`,
      the actor when training ends (policy.pt), or `best`, the actor of the run's best
      in-training evaluation (best_policy.pt: the highest walk rate plus, with
      train.eval_yaw_rate, turning tracked rate, then distance; its episodes are drawn from
      the selection seeds, disjoint from every check's, mlpcpg/seeds.py). `best` needs an
      in-training evaluation (train.eval_interval at most train.steps).
    type: string
    enum: [final, best]
    default: final
  evaluate:
    description: >
      Section IV evaluation protocol, one `mlpcpg evaluate --<key-with-dashes>` option per key
      (mlpcpg.settings.evaluation_settings.EvalSettings; defaults are the documented protocol).
    type: object
    additionalProperties: false
    default: {}
    x-properties-from: evaluate
  snapshots:
    description: The policy photographed for Fig. 1 and 10, and how (`mlpcpg snapshots`).
    type: object
    additionalProperties: false
    default: {}
    properties:
      configuration:
        type: string
        x-enum-from: configurations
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
      --<key-with-dashes>` option per key (mlpcpg.settings.video_settings.VideoSettings).
    type: object
    additionalProperties: false
    default: {}
    x-properties-from: videos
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
