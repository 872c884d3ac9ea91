"""PPO settings and the rsl-rl runner configuration built from them.

rsl-rl names its model and algorithm classes inside the runner configuration; here they are
the classes themselves (rsl-rl's `resolve_callable` accepts a callable), not strings, so a
typo fails at import time. Everything else a run needs (configuration, seed, budget, task,
intervals, actor options, filters) is the shared `mlpcpg.train.TrainConfig`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from mlpcpg.configurations import get_configuration
from mlpcpg.rl.ppo.algorithm import CPGPPO
from mlpcpg.rl.ppo.models import INPUT_GROUPS, CPGActorModel, CPGCriticModel
from mlpcpg.rl.sac import SACConfig

_SAC = SACConfig()


@dataclass(frozen=True)
class PPOConfig:
    """rsl-rl PPO (its defaults unless noted) and the vectorised env it collects from."""

    num_envs: int = 16  # environments stepped together
    workers: int = 2  # processes stepping them (a machine fact: may change on resume)
    num_steps_per_env: int = 24  # rollout length per iteration [env steps]
    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    clip_param: float = 0.2
    discount: float = 0.99  # gamma: a 4 s horizon at 25 Hz (SAC uses Table III's 0.95)
    gae_lambda: float = 0.95
    value_loss_coef: float = 1.0
    # small (rsl-rl: 0.01): the actor's sigma is bounded to [0.05, 0.5] and white noise of
    # 0.2 alone topples this robot (policies/base.py), so the bonus should not push it up
    entropy_coef: float = 0.001
    learning_rate: float = 1e-3  # initial; adapted to desired_kl (rsl-rl's "adaptive")
    desired_kl: float = 0.01
    max_grad_norm: float = 1.0
    critic_hidden: tuple[int, ...] = (256, 256)
    critic_activation: str = "elu"
    # eq. 4-6, the same weights as SAC's (the frequency loss only where the configuration
    # uses it, see mlpcpg.configurations)
    temporal_weight: float = _SAC.temporal_weight
    spatial_weight: float = _SAC.spatial_weight
    spatial_noise_std: float = _SAC.spatial_noise_std
    frequency_weight: float = _SAC.frequency_weight

    def __post_init__(self) -> None:
        for name in ("num_envs", "num_steps_per_env", "num_learning_epochs",
                     "num_mini_batches"):
            value = getattr(self, name)
            if isinstance(value, bool) or not (isinstance(value, int) and value >= 1):
                raise ValueError(f"ppo.{name} must be an int >= 1, got {value!r}")
        if self.num_steps_per_env < 2:
            raise ValueError("ppo.num_steps_per_env must be >= 2 (L_T pairs consecutive steps)")
        if isinstance(self.workers, bool) or not (isinstance(self.workers, int)
                                                  and 0 <= self.workers <= self.num_envs):
            raise ValueError(f"ppo.workers must be an int in [0, num_envs], got "
                             f"{self.workers!r}")
        if self.num_envs * self.num_steps_per_env < self.num_mini_batches:
            raise ValueError("ppo.num_mini_batches exceeds the samples of one rollout")
        for name in ("discount", "gae_lambda", "clip_param"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError(f"ppo.{name} must be in (0, 1], got {getattr(self, name)!r}")
        for name in ("learning_rate", "desired_kl", "max_grad_norm"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"ppo.{name} must be a finite number > 0, got {value!r}")
        for name in ("value_loss_coef", "entropy_coef", "temporal_weight", "spatial_weight",
                     "spatial_noise_std", "frequency_weight"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"ppo.{name} must be a finite number >= 0, got {value!r}")

    @property
    def steps_per_iteration(self) -> int:
        """Environment steps collected per PPO iteration."""
        return self.num_envs * self.num_steps_per_env

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> PPOConfig:
        """Build from plain data (a YAML/JSON config); unknown keys fail with their name."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"unknown ppo config key(s) {unknown}; allowed: "
                             f"{', '.join(sorted(names))}")
        data = dict(data)
        if "critic_hidden" in data:
            data["critic_hidden"] = tuple(data["critic_hidden"])
        return cls(**data)


def runner_config(configuration: str, actor_options: dict, ppo: PPOConfig) -> dict:
    """The configuration dict of rsl_rl.runners.OnPolicyRunner for this run."""
    uses_frequency_loss = get_configuration(configuration).frequency_loss
    model = {"configuration": configuration, "actor_options": dict(actor_options)}
    return {
        "num_steps_per_env": ppo.num_steps_per_env,
        "save_interval": 1,  # rsl-rl saves only with a log_dir; this package checkpoints itself
        "obs_groups": {"actor": list(INPUT_GROUPS), "critic": list(INPUT_GROUPS)},
        "actor": {"class_name": CPGActorModel, **model},
        "critic": {"class_name": CPGCriticModel, **model,
                   "hidden_dims": list(ppo.critic_hidden),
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
            "frequency_weight": ppo.frequency_weight if uses_frequency_loss else 0.0,
            "rnd_cfg": None, "symmetry_cfg": None,
        },
    }
