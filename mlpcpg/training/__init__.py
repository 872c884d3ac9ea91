"""Training: one loop for every algorithm, its run folders, checkpoints and progress.

* `dispatch`: which algorithm trains a configuration; `train` and `train_group`;
* `loop`: the training loop (`TrainingLoop`) and what it asks of an algorithm (`Algorithm`);
* `run_state`: one run's bookkeeping (`RunState`), as its checkpoint holds it;
* `sac_algorithm`, `group_sac_algorithm`, `ppo_algorithm`: the algorithms: one SAC run, a
  group of SAC runs in one learner, rsl-rl's PPO;
* `rows`, `progress`, `run_folder`: a metrics row and the in-training evaluation, progress
  reports, and the files of a run folder.
"""
