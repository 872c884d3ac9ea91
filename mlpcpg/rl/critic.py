"""Twin Q critics evaluated as one batched network (one bmm per layer for both critics)."""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn


class TwinQ(nn.Module):
    """Two independent MLP critics Q_k(x), k = 0, 1, with 2 x `hidden` ReLU layers.

    Weights are stacked along a leading critic axis so both critics cost one batched matmul
    per layer. Initialisation matches `torch.nn.Linear` (uniform +-1/sqrt(fan_in)).
    """

    def __init__(self, in_dim: int, hidden: int = 256, n_critics: int = 2):
        super().__init__()
        dims = [in_dim, hidden, hidden, 1]
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for d_in, d_out in itertools.pairwise(dims):
            bound = 1.0 / math.sqrt(d_in)
            weight = torch.empty(n_critics, d_in, d_out).uniform_(-bound, bound)
            bias = torch.empty(n_critics, 1, d_out).uniform_(-bound, bound)
            self.weights.append(nn.Parameter(weight))
            self.biases.append(nn.Parameter(bias))

    def forward(self, x: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        """Q-values of both critics, shape (n_critics, B). With `detach_params` no gradient
        reaches the critic weights (used in the actor loss), only the input."""
        h = x.unsqueeze(0).expand(self.weights[0].shape[0], *x.shape)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            if detach_params:
                w, b = w.detach(), b.detach()
            h = torch.baddbmm(b, h, w)
            if i < last:
                h = torch.relu(h)
        return h.squeeze(-1)
