"""The MLP-CPG actor and the external-phase baseline as rsl-rl models (rsl-rl-lib 5.5).

rsl-rl builds its actor and critic from the runner configuration as
`class(obs, obs_groups, obs_set, output_dim, **cfg)` and then uses the model contract of
`rsl_rl.models.MLPModel`: `forward(obs, masks, hidden_state, stochastic_output)`, the output
distribution's mean, std, entropy, parameters, log-probability and KL, `reset`,
`get_hidden_state`, `update_normalization` and `is_recurrent`. These two classes implement that
contract around our own networks, so PPO trains the very modules SAC trains and `policy.pt`
holds the same actor state dict.

* `CPGActorModel` wraps the actor of a configuration (MLPCPGActor or PhaseMLPActor). Its inputs
  are the observation groups "policy" (the env observation) and "cpg_state" (the recurrent state
  the step starts from, carried by mlpcpg.rl.ppo.cpg_env.CPGStateEnv). The action distribution
  is rsl-rl's HeteroscedasticGaussianDistribution over the pre-tanh action, with the actor's
  state-dependent log sigma (already bounded to [ln 0.05, ln 0.5]). The model is not recurrent
  for rsl-rl: the state is an input of every stored sample, and no hidden state is kept.
* `CPGCriticModel` is the value function V(s, c): rsl-rl's MLP over the scaled observation and
  the actor's view of the state (`state_features`, e.g. r and theta mod 2 pi), as SAC's critics
  see them.
"""

from __future__ import annotations

import math

import torch
from rsl_rl.modules import MLP
from rsl_rl.modules.distribution import HeteroscedasticGaussianDistribution
from tensordict import TensorDict
from torch import nn

from mlpcpg.envs.vec_env import OBS_GROUP, STATE_GROUP
from mlpcpg.policies.base import LOG_STD_MAX, LOG_STD_MIN, ActorOutput, observation_scale
from mlpcpg.policies.build import build_actor
from mlpcpg.settings.actor_spec import ActorSpec

INPUT_GROUPS = [OBS_GROUP, STATE_GROUP]


def _check_groups(obs: TensorDict, obs_groups: dict[str, list[str]], obs_set: str) -> None:
    if obs_groups[obs_set] != INPUT_GROUPS:
        raise ValueError(f"obs_groups[{obs_set!r}] must be {INPUT_GROUPS} (the env observation "
                         f"and the CPG state), got {obs_groups[obs_set]}")
    for group in INPUT_GROUPS:
        if obs[group].dim() != 2:
            raise ValueError(f"observation group {group!r} must be (N, dim), got "
                             f"{tuple(obs[group].shape)}")


def _build_for(obs: TensorDict, actor_spec: dict) -> nn.Module:
    """The actor of `actor_spec`, checked against the env's observation size."""
    spec = ActorSpec.from_dict(actor_spec)
    if obs[OBS_GROUP].shape[-1] != spec.obs_dim:
        raise ValueError(f"the env observes {obs[OBS_GROUP].shape[-1]} values, the actor "
                         f"expects obs_dim {spec.obs_dim}")
    return build_actor(spec)


class _NonRecurrent:
    """The recurrent part of rsl-rl's model contract, for models without a hidden state."""

    is_recurrent = False

    def reset(self, dones: torch.Tensor | None = None, hidden_state=None) -> None:
        pass

    def get_hidden_state(self) -> None:
        return None

    def detach_hidden_state(self, dones: torch.Tensor | None = None) -> None:
        pass

    def update_normalization(self, obs: TensorDict) -> None:
        pass  # fixed input scaling (policies.base.observation_scale), no running statistics


class CPGActorModel(_NonRecurrent, nn.Module):
    """rsl-rl actor model around the actor of `actor_spec` (module docstring).

    Args (after rsl-rl's obs, obs_groups, obs_set, output_dim):
        actor_spec: the actor, as `mlpcpg.settings.actor_spec.ActorSpec.to_dict()` (plain data, as
            rsl-rl's runner configuration holds it).
    """

    def __init__(self, obs: TensorDict, obs_groups: dict[str, list[str]], obs_set: str,
                 output_dim: int, actor_spec: dict):
        super().__init__()
        _check_groups(obs, obs_groups, obs_set)
        self.obs_groups = obs_groups[obs_set]
        self.actor = _build_for(obs, actor_spec)
        if obs[STATE_GROUP].shape[-1] != self.actor.state_dim:
            raise ValueError(f"cpg_state has {obs[STATE_GROUP].shape[-1]} values, the "
                             f"{actor_spec['actor_type']!r} actor's state has "
                             f"{self.actor.state_dim}")
        self.distribution = HeteroscedasticGaussianDistribution(
            output_dim, std_type="log", std_range=(math.exp(LOG_STD_MIN), math.exp(LOG_STD_MAX)))
        self.last_output: ActorOutput | None = None  # of the last forward pass

    def forward(self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state=None,
                stochastic_output: bool = False) -> torch.Tensor:
        """The pre-tanh action: a sample (`stochastic_output`) or the mean, (B, 12)."""
        out = self.actor(obs[OBS_GROUP], obs[STATE_GROUP])
        self.last_output = out
        if stochastic_output:
            self.distribution.update(torch.stack([out.mean, out.log_std], dim=-2))
            return self.distribution.sample()
        return out.mean

    @property
    def output_mean(self) -> torch.Tensor:
        return self.distribution.mean

    @property
    def output_std(self) -> torch.Tensor:
        return self.distribution.std

    @property
    def output_entropy(self) -> torch.Tensor:
        return self.distribution.entropy

    @property
    def output_distribution_params(self) -> tuple[torch.Tensor, ...]:
        return self.distribution.params

    def get_output_log_prob(self, outputs: torch.Tensor) -> torch.Tensor:
        return self.distribution.log_prob(outputs)

    def get_kl_divergence(self, old_params: tuple[torch.Tensor, ...],
                          new_params: tuple[torch.Tensor, ...]) -> torch.Tensor:
        return self.distribution.kl_divergence(old_params, new_params)

    def as_jit(self) -> nn.Module:
        raise NotImplementedError("export the actor as policy.pt (mlpcpg.checkpoint)")

    as_onnx = as_jit


class CPGCriticModel(_NonRecurrent, nn.Module):
    """rsl-rl critic model V(s, c) (module docstring).

    Args (after rsl-rl's obs, obs_groups, obs_set, output_dim):
        actor_spec: as for CPGActorModel (it fixes how c is seen).
        hidden_dims, activation: of rsl-rl's MLP.
    """

    def __init__(self, obs: TensorDict, obs_groups: dict[str, list[str]], obs_set: str,
                 output_dim: int, actor_spec: dict,
                 hidden_dims: tuple[int, ...] | list[int] = (256, 256),
                 activation: str = "elu"):
        super().__init__()
        _check_groups(obs, obs_groups, obs_set)
        self.obs_groups = obs_groups[obs_set]
        template = _build_for(obs, actor_spec)
        # The actor's view of its state uses no parameter: keep the bound method only, so the
        # template's networks do not become part of the critic.
        self.state_features = template.state_features
        self.register_buffer("obs_scale", observation_scale(obs[OBS_GROUP].shape[-1]))
        feature_dim = self.state_features(obs[STATE_GROUP][:1]).shape[-1]
        self.mlp = MLP(obs[OBS_GROUP].shape[-1] + feature_dim, output_dim, hidden_dims,
                       activation)

    def forward(self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state=None,
                stochastic_output: bool = False) -> torch.Tensor:
        """V(s, c), (B, 1)."""
        features = torch.cat([obs[OBS_GROUP] * self.obs_scale,
                              self.state_features(obs[STATE_GROUP])], dim=-1)
        return self.mlp(features)
