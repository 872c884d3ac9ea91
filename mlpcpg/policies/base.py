"""Pieces shared by the policies: the actor contract, observation scaling, tanh-Gaussian.

Actor contract (kept plain torch so rsl-rl or any other trainer can wrap it): an actor maps
(observation, recurrent state) to an `ActorOutput`; the recurrent state (CPG amplitude and
phase, or a phase clock) is an explicit input and output, carried by the caller step to step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

from mlpcpg.contract import OBS_DIM, observes_action_filter

# sigma in [0.05, 0.5] (pre-tanh units; 0.16 at initialisation). The first author's earlier
# configurations bound it to [0.2, 0.5], but on this robot white noise of 0.2 alone topples it
# within a few seconds, which starves learning of long episodes.
LOG_STD_MIN, LOG_STD_MAX = math.log(0.05), math.log(0.5)

# Fixed input scaling (no running statistics, so a checkpoint is self-contained):
# base velocity [m/s], angular velocity [rad/s], gravity, q [rad], qdot [rad/s], goal.
OBS_SCALE = torch.tensor(
    [0.5] * 3 + [0.25] * 3 + [1.0] * 3 + [1.0] * 12 + [0.05] * 12 + [0.5, 1.0, 0.5]
)
assert OBS_SCALE.numel() == OBS_DIM
#: The filtered target [rad] and its rate [rad/s], scaled as the joint angles and velocities.
FILTER_READOUT_SCALE = torch.tensor([1.0] * 12 + [0.05] * 12)


def observation_scale(obs_dim: int) -> torch.Tensor:
    """The input scaling of an observation of `obs_dim` values (mlpcpg.contract): OBS_SCALE,
    then the action filter's readout where the environment observes it."""
    if observes_action_filter(obs_dim):
        return torch.cat([OBS_SCALE, FILTER_READOUT_SCALE])
    return OBS_SCALE.clone()


@dataclass
class ActorOutput:
    """What an actor returns for a batch.

    mean: pre-tanh action mean, (B, 12). log_std: (B, 12). next_state: recurrent state after
    this step, (B, state_dim). frequency: step frequency f [Hz], (B, 1). setpoint: the output
    the smoothness regularisers act on (chi for MLP-CPG), (B, 12). pre_squash: the network's
    raw outputs before the tanh that bounds them (B, outputs), a tanh of +-1 being a bound, or
    None for an actor without bounded feedback terms.
    """

    mean: torch.Tensor
    log_std: torch.Tensor
    next_state: torch.Tensor
    frequency: torch.Tensor
    setpoint: torch.Tensor
    pre_squash: torch.Tensor | None = None


def mlp(in_dim: int, out_dim: int, hidden: int = 256, layers: int = 2) -> nn.Sequential:
    """`layers` hidden layers of `hidden` units with tanh (section III-D)."""
    modules: list[nn.Module] = []
    dim = in_dim
    for _ in range(layers):
        modules += [nn.Linear(dim, hidden), nn.Tanh()]
        dim = hidden
    modules.append(nn.Linear(dim, out_dim))
    return nn.Sequential(*modules)


def bounded(raw: torch.Tensor, low: float, high: float) -> torch.Tensor:
    """Map an unbounded output into (low, high) with tanh."""
    return low + 0.5 * (torch.tanh(raw) + 1.0) * (high - low)


def sample_squashed(mean: torch.Tensor, log_std: torch.Tensor, noise: torch.Tensor | None = None
                    ) -> tuple[torch.Tensor, torch.Tensor]:
    """Reparameterised tanh-Gaussian sample in (-1, 1) and its log-probability, shape (...,).

    `noise`: the standard normal draw, shaped like `mean` (default: from torch's global
    generator)."""
    if noise is None:
        noise = torch.randn_like(mean)
    pre = torch.addcmul(mean, log_std.exp(), noise)
    # log N(pre; mean, std) = -noise^2 / 2 - log std - log(2 pi) / 2, and
    # log |d tanh(u)/du| = 2 (log 2 - u - softplus(-2u)) (numerically stable)
    per_dim = 0.5 * noise.square() + log_std + 2.0 * (
        math.log(2.0) - pre - nn.functional.softplus(-2.0 * pre))
    log_prob = -per_dim.sum(-1) - mean.shape[-1] * 0.5 * math.log(2 * math.pi)
    return torch.tanh(pre), log_prob
