"""rsl-rl-lib's PPO for the MLP-CPG actor and the external-phase baseline.

* `cpg_env.CPGStateEnv`: the vectorised env (mlpcpg.envs.vec_env) with the actor's CPG state
  carried as an observation group, advanced by the actor (the stateless reformulation);
* `models`: the actor and critic as rsl-rl model classes, named in the runner configuration;
* `algorithm.CPGPPO`: rsl-rl's PPO plus the chi regularisers (eq. 4) and the frequency loss
  (eq. 5-6);
* `config`: the runner and its configuration, built from PPOConfig (mlpcpg.settings.ppo).

The training loop trains it as one of its algorithms (mlpcpg.training.ppo).
"""
