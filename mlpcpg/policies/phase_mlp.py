"""External-phase MLP baseline: a plain MLP policy given sin/cos of a phase clock.

The clock advances at a fixed `clock_frequency` (2.0 Hz by default, between the two fixed CPG
configurations), as in the phase-input policies the paper cites (Yang et al. 2020, Lee et al.
2020). The MLP outputs the pre-tanh joint targets around the same offsets o as the CPG, and the
policy's log sigma. Same sizes, trainer and reward as MLP-CPG.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from mlpcpg.contract import N_JOINTS, POLICY_DT
from mlpcpg.policies.base import (
    LOG_STD_MAX,
    LOG_STD_MIN,
    ActorOutput,
    bounded,
    mlp,
    observation_scale,
)
from mlpcpg.robot import CPG_OFFSET_PER_LEG


class PhaseMLPActor(nn.Module):
    """Recurrent state = [phase (1)] in rad, advanced by 2 pi f_clock dt each step."""

    state_dim = 1

    def __init__(self, obs_dim: int, clock_frequency: float = 2.0, dt: float = POLICY_DT,
                 hidden: int = 256):
        super().__init__()
        self.clock_frequency, self.dt = clock_frequency, dt
        self.net = mlp(obs_dim + 2, 2 * N_JOINTS, hidden)
        nn.init.uniform_(self.net[-1].weight, -1e-3, 1e-3)
        nn.init.zeros_(self.net[-1].bias)
        self.register_buffer("offset", torch.tensor(CPG_OFFSET_PER_LEG * 4))
        self.register_buffer("obs_scale", observation_scale(obs_dim))

    def cpg_parameters(self) -> list[nn.Parameter]:
        return []

    def state_features(self, state: torch.Tensor) -> torch.Tensor:
        return torch.cat([torch.sin(state), torch.cos(state)], dim=-1)

    def initial_state(self, batch: int, generator: torch.Generator | None = None) -> torch.Tensor:
        return torch.rand(batch, 1, generator=generator) * 2 * math.pi

    def mirror_state(self, state: torch.Tensor) -> torch.Tensor:
        """Left-right mirror image of clock states (mlpcpg.symmetry; not from the paper): the
        clock half a cycle on. A single clock has no legs to exchange; of its mirror choices
        (any constant shift commutes with the clock) half a cycle is the one of a trot, whose
        mirror image is itself half a cycle later, as MLP-CPG's `mirror-trot` prior is."""
        return torch.remainder(state + math.pi, 2 * math.pi)

    def forward(self, obs: torch.Tensor, state: torch.Tensor) -> ActorOutput:
        x = torch.cat([obs * self.obs_scale, self.state_features(state)], dim=-1)
        out, log_std = self.net(x).split(N_JOINTS, dim=-1)
        next_state = torch.remainder(state + 2 * math.pi * self.clock_frequency * self.dt,
                                     2 * math.pi)
        return ActorOutput(
            mean=out + self.offset, log_std=bounded(log_std, LOG_STD_MIN, LOG_STD_MAX),
            next_state=next_state, frequency=torch.full_like(state, self.clock_frequency),
            setpoint=out,
        )
