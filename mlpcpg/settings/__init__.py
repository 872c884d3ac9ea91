"""Every setting of the project, each declared once (`options.option`: default, help, bounds),
without torch or the physics at import, so that the command line parses and the pipeline
validates its config at once.

* `options`: the `option` field, its validation, and the flags and schema made from it;
* `train_config`: `TrainConfig`, one training run, nesting `sac_config.SACConfig` (Table III)
  and `ppo_config.PPOConfig`, as the pipeline config's `train` block nests them;
* `configurations`: the paper's five configurations by name; `actor_spec`: `ActorSpec`, one
  actor as trained (mlpcpg.policies.build makes it); `actor_bounds`: the MLP-CPG actor's
  bounds and option vocabularies;
* `env_config`: `EnvConfig`, the environment; `terrain_specs`: the test terrains' geometry;
* `evaluation_settings`: `EvalSettings`, the section IV protocol; `robustness_scenes`: its
  robustness scenes and success rule;
* `video_settings`: `VideoSettings`, a rollout video.

The pipeline config's schema (workflows/schemas/config.schema.yaml) is generated from these
dataclasses by mlpcpg.pipeline_schema.
"""
