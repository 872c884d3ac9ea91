"""Every setting of the project, each declared once (`options.option`: default, help, bounds),
without torch or the physics at import, so that the command line parses and the pipeline
validates its config at once.

* `options`: the `option` field, its validation, and the flags and schema made from it;
* `train`: `TrainConfig`, one training run, nesting `sac.SACConfig` (Table III) and
  `ppo.PPOConfig`, as the pipeline config's `train` block nests them;
* `actor`: the MLP-CPG actor's bounds and option vocabularies;
* `evaluation`: `EvalSettings`, the section IV protocol;
* `video`: `VideoSettings`, a rollout video.

The pipeline config's schema (workflows/schemas/config.schema.yaml) is generated from these
dataclasses by mlpcpg.pipeline_schema.
"""
