"""rsl-rl-lib's PPO for the MLP-CPG actor and the external-phase baseline.

* `cpg_env.CPGStateEnv`: the vectorised env (mlpcpg.envs.vec_env) with the actor's CPG state
  carried as an observation group, advanced by the actor (the stateless reformulation);
* `models`: the actor and critic as rsl-rl model classes, named in the runner configuration;
* `algorithm.CPGPPO`: rsl-rl's PPO plus the chi regularisers (eq. 4) and the frequency loss
  (eq. 5-6);
* `runner_config`: the runner and its configuration, built from PPOConfig
  (mlpcpg.settings.ppo_config).

The training loop trains it as one of its algorithms (mlpcpg.training.ppo_algorithm).

What is measured and what is not (docs/campaign.md, "SAC against PPO"): on the walking recipe
(adaptive-curve, steer task, one core each) PPO collects 5x SAC's environment steps per second
(287 against 56) and learns to stand, but in none of the recorded runs does it walk: 250k
steps plain, 500k with the recipe's symmetry, 300k with desired_kl 0.1, and 1.8M steps in the
same wall time as SAC's 250k (0/10 walk checks; results/reference/walking/ppo-*), where SAC
walks by 110k-180k steps. Not measured: whether PPO walks with more samples or other settings
than rsl-rl's defaults and those three; it is an option, not the paper's algorithm.
"""
