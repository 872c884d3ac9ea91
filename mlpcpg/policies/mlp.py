"""A plain tanh-Gaussian MLP actor with no recurrent state, for generic gymnasium tasks.

It follows the same actor contract as the locomotion policies (an empty state), so the SAC
implementation can be checked on a known task such as Pendulum-v1.
"""

from __future__ import annotations

import torch
from torch import nn

from mlpcpg.policies.base import ActorOutput, bounded, mlp

LOG_STD_BOUNDS = (-5.0, 1.0)


class GaussianMLPActor(nn.Module):
    state_dim = 0

    def __init__(self, obs_dim: int, action_dim: int, hidden: int = 256):
        super().__init__()
        self.action_dim = action_dim
        self.net = mlp(obs_dim, 2 * action_dim, hidden)
        self.register_buffer("obs_scale", torch.ones(obs_dim))

    def cpg_parameters(self) -> list[nn.Parameter]:
        return []

    def state_features(self, state: torch.Tensor) -> torch.Tensor:
        return state

    def initial_state(self, batch: int, generator: torch.Generator | None = None) -> torch.Tensor:
        return torch.zeros(batch, 0)

    def forward(self, obs: torch.Tensor, state: torch.Tensor) -> ActorOutput:
        mean, log_std = self.net(obs * self.obs_scale).split(self.action_dim, dim=-1)
        return ActorOutput(
            mean=mean, log_std=bounded(log_std, *LOG_STD_BOUNDS), next_state=state,
            frequency=torch.zeros_like(mean[..., :1]), setpoint=mean,
        )
