"""PPO settings (rsl-rl-lib's PPO and the vectorised env it collects from), declared once.

Kept apart from mlpcpg.rl.ppo, which imports rsl-rl, so that `TrainConfig` (and with it the
command line and the pipeline's parse-time checks) can hold a `PPOConfig` without importing it.
Each field is an `mlpcpg train --ppo-<field-name>` option and a key of the pipeline config's
`train.ppo` block (mlpcpg.settings.options).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from mlpcpg.settings.options import option, validate
from mlpcpg.settings.sac_config import SACConfig

_SAC = SACConfig()
CRITIC_ACTIVATIONS = ("elu", "relu", "tanh")


@dataclass(frozen=True)
class PPOConfig:
    """rsl-rl PPO (its defaults unless noted) and the vectorised env it collects from."""

    num_envs: int = option(16, "environments stepped together", ge=1)
    workers: int = option(2, "processes stepping them (a machine fact: may change on resume)",
                          ge=0)
    num_steps_per_env: int = option(24, "rollout length per iteration [env steps]", ge=2)
    num_learning_epochs: int = option(5, "passes over each rollout", ge=1)
    num_mini_batches: int = option(4, "minibatches per pass", ge=1)
    clip_param: float = option(0.2, "PPO clipping of the probability ratio", gt=0, le=1)
    discount: float = option(0.99, "discount gamma: a 4 s horizon at 25 Hz (SAC uses Table "
                             "III's 0.95)", gt=0, le=1)
    gae_lambda: float = option(0.95, "GAE lambda", gt=0, le=1)
    value_loss_coef: float = option(1.0, "weight of the value loss", ge=0)
    # small (rsl-rl: 0.01): the actor's sigma is bounded to [0.05, 0.5] and white noise of
    # 0.2 alone topples this robot (policies/base.py), so the bonus should not push it up
    entropy_coef: float = option(0.001, "entropy bonus (rsl-rl: 0.01; small here, see code)",
                                 ge=0)
    learning_rate: float = option(1e-3, "initial learning rate, adapted to desired_kl", gt=0)
    desired_kl: float = option(0.01, "target KL of rsl-rl's adaptive learning rate", gt=0)
    max_grad_norm: float = option(1.0, "gradient clipping norm", gt=0)
    critic_hidden: int = option(256, "width of the critic's two hidden layers", ge=1)
    critic_activation: str = option("elu", "activation of the critic", choices=CRITIC_ACTIVATIONS)
    # eq. 4-6, the same weights as SAC's (the frequency loss only where the configuration
    # uses it, see mlpcpg.settings.configurations)
    temporal_weight: float = option(_SAC.temporal_weight, "lambda_T of eq. 4", ge=0)
    spatial_weight: float = option(_SAC.spatial_weight, "lambda_S of eq. 4", ge=0)
    spatial_noise_std: float = option(_SAC.spatial_noise_std, "delta of eq. 4", ge=0)
    frequency_weight: float = option(_SAC.frequency_weight, "lambda_f of eq. 5", ge=0)
    # not from the paper: left-right symmetry through rsl-rl's symmetry extension (Mittal et
    # al. 2024) with the mirror maps of mlpcpg.symmetry (mlpcpg.rl.ppo.mirror)
    mirror_augmentation: bool = option(False, "append the left-right mirror image of every "
                                       "minibatch sample to it (not from the paper)")
    mirror_loss_weight: float = option(0.0, "weight of the actor's mirror symmetry loss, "
                                       "summed over the joints as SAC's (not from the paper)",
                                       ge=0)

    def __post_init__(self) -> None:
        validate(self, "ppo")
        if self.workers > self.num_envs:
            raise ValueError(f"ppo.workers must be <= ppo.num_envs ({self.num_envs}), got "
                             f"{self.workers}")
        if self.num_envs * self.num_steps_per_env < self.num_mini_batches:
            raise ValueError("ppo.num_mini_batches exceeds the samples of one rollout")

    @property
    def uses_mirror(self) -> bool:
        """Whether PPO's update needs the left-right mirror maps (augmentation or loss)."""
        return self.mirror_augmentation or self.mirror_loss_weight > 0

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
        return cls(**data)
