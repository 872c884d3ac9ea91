"""The rsl-rl runner built from the PPO settings (mlpcpg.settings.ppo_config), and its
configuration.

rsl-rl names its model and algorithm classes inside the runner configuration; here they are
the classes themselves (rsl-rl's `resolve_callable` accepts a callable), not strings, so a
typo fails at import time. Everything else a run needs (configuration, seed, budget, task,
intervals, actor spec, filters) is the shared `mlpcpg.settings.train_config.TrainConfig`.
"""

from __future__ import annotations

from rsl_rl.runners import OnPolicyRunner

from mlpcpg.rl.ppo.algorithm import CPGPPO
from mlpcpg.rl.ppo.cpg_env import CPGStateEnv
from mlpcpg.rl.ppo.mirror import symmetry_config
from mlpcpg.rl.ppo.models import INPUT_GROUPS, CPGActorModel, CPGCriticModel
from mlpcpg.settings.actor_spec import ActorSpec
from mlpcpg.settings.ppo_config import PPOConfig


def runner_config(actor_spec: ActorSpec, ppo: PPOConfig) -> dict:
    """The configuration dict of rsl_rl.runners.OnPolicyRunner for this run."""
    model = {"actor_spec": actor_spec.to_dict()}
    return {
        "num_steps_per_env": ppo.num_steps_per_env,
        "save_interval": 1,  # rsl-rl saves only with a log_dir; this package checkpoints itself
        "obs_groups": {"actor": list(INPUT_GROUPS), "critic": list(INPUT_GROUPS)},
        "actor": {"class_name": CPGActorModel, **model},
        "critic": {"class_name": CPGCriticModel, **model,
                   "hidden_dims": [ppo.critic_hidden] * 2,
                   "activation": ppo.critic_activation},
        "algorithm": {
            "class_name": CPGPPO,
            "num_learning_epochs": ppo.num_learning_epochs,
            "num_mini_batches": ppo.num_mini_batches,
            "clip_param": ppo.clip_param, "gamma": ppo.discount, "lam": ppo.gae_lambda,
            "value_loss_coef": ppo.value_loss_coef, "entropy_coef": ppo.entropy_coef,
            "learning_rate": ppo.learning_rate, "schedule": "adaptive",
            "desired_kl": ppo.desired_kl, "max_grad_norm": ppo.max_grad_norm,
            "temporal_weight": ppo.temporal_weight, "spatial_weight": ppo.spatial_weight,
            "spatial_noise_std": ppo.spatial_noise_std,
            "frequency_weight": ppo.frequency_weight if actor_spec.frequency_loss else 0.0,
            "rnd_cfg": None, "symmetry_cfg": symmetry_config(ppo),
        },
    }


def make_runner(env: CPGStateEnv, cfg: dict) -> OnPolicyRunner:
    """rsl-rl's OnPolicyRunner on `env` (no rsl-rl log folder), with the env bound to the
    actor the runner built, so that it advances the CPG state with the trained weights."""
    runner = OnPolicyRunner(env, cfg, log_dir=None, device="cpu")
    env.bind(runner.alg.get_policy().actor)
    return runner
