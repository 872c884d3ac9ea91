"""Twin Q critics evaluated as one batched network (one bmm per layer for both critics)."""

from __future__ import annotations

import itertools
import math

import torch
from torch import nn
from torch.nn import functional as F

from mlpcpg.rl.batch_renorm import BatchRenorm

#: How a critic's layers are normalised: not at all (SAC, the paper), layer normalisation after
#: each hidden linear layer (DroQ), batch renormalization of the input and after each hidden
#: linear layer (CrossQ).
CRITIC_NORMS = ("none", "layer", "batch-renorm")


class TwinQ(nn.Module):
    """Two independent MLP critics Q_k(x), k = 0, 1, with 2 x `hidden` ReLU layers.

    Weights are stacked along a leading critic axis so both critics cost one batched matmul
    per layer. Initialisation matches `torch.nn.Linear` (uniform +-1/sqrt(fan_in)). Each hidden
    layer is linear -> `norm` -> dropout (with probability `dropout`, in training mode only) ->
    ReLU, the order of DroQ (Hiraoka et al. 2022) and CrossQ (Bhatt et al. 2024); `norm`
    "batch-renorm" also normalises the input (CrossQ), with a warm-up of `renorm_warmup`
    batches of plain batch normalization.
    """

    def __init__(self, in_dim: int, hidden: int = 256, n_critics: int = 2, norm: str = "none",
                 dropout: float = 0.0, renorm_warmup: int = 1000):
        super().__init__()
        if norm not in CRITIC_NORMS:
            raise ValueError(f"critic norm must be one of {CRITIC_NORMS}, got {norm!r}")
        dims = [in_dim, hidden, hidden, 1]
        self.dropout = dropout
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for d_in, d_out in itertools.pairwise(dims):
            bound = 1.0 / math.sqrt(d_in)
            weight = torch.empty(n_critics, d_in, d_out).uniform_(-bound, bound)
            bias = torch.empty(n_critics, 1, d_out).uniform_(-bound, bound)
            self.weights.append(nn.Parameter(weight))
            self.biases.append(nn.Parameter(bias))
        self.input_norm = (BatchRenorm(in_dim, n_critics, renorm_warmup)
                           if norm == "batch-renorm" else None)
        if norm == "batch-renorm":
            self.norms = nn.ModuleList(BatchRenorm(hidden, n_critics, renorm_warmup)
                                       for _ in range(2))
        elif norm == "layer":
            self.norms = nn.ModuleList(_StackedLayerNorm(hidden, n_critics) for _ in range(2))
        else:
            self.norms = None

    def forward(self, x: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        """Q-values of both critics, shape (n_critics, B). With `detach_params` no gradient
        reaches the critic weights (used in the actor loss), only the input."""
        h = x.unsqueeze(0).expand(self.weights[0].shape[0], *x.shape)
        if self.input_norm is not None:
            h = self.input_norm(h, detach_params)
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            if detach_params:
                w, b = w.detach(), b.detach()
            h = torch.baddbmm(b, h, w)
            if i < last:
                if self.norms is not None:
                    h = self.norms[i](h, detach_params)
                if self.dropout > 0:
                    h = F.dropout(h, self.dropout, self.training)
                h = torch.relu(h)
        return h.squeeze(-1)


class _StackedLayerNorm(nn.Module):
    """Layer normalisation over the feature axis, with a gain and offset per critic
    ((n_critics, 1, features)), eps 1e-5 as torch.nn.LayerNorm."""

    def __init__(self, features: int, n_critics: int):
        super().__init__()
        self.weight = nn.Parameter(torch.ones(n_critics, 1, features))
        self.bias = nn.Parameter(torch.zeros(n_critics, 1, features))

    def forward(self, x: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        weight, bias = (self.weight.detach(), self.bias.detach()) if detach_params else \
            (self.weight, self.bias)
        return F.layer_norm(x, x.shape[-1:]) * weight + bias
