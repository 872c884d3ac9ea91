"""Batch renormalization (Ioffe, NeurIPS 2017), as CrossQ uses it in its critics.

torch has no batch renormalization layer. For a batch of activations x_i (i = 1..m) of one
feature, with batch mean mu_B and standard deviation sigma_B = sqrt(var_B + eps), and running
estimates mu and sigma (Ioffe 2017, Algorithm 1):

    r = clip(sigma_B / sigma, 1 / r_max, r_max)     d = clip((mu_B - mu) / sigma, -d_max, d_max)
    x_hat = (x - mu_B) / sigma_B * r + d            y = gamma x_hat + beta

with r and d held constant in the backward pass (stop-gradient); then the running estimates
move toward the batch's: mu += momentum (mu_B - mu), sigma += momentum (sigma_B - sigma).
In evaluation mode y = gamma (x - mu) / sigma + beta. With r = 1 and d = 0 the training-mode
output is plain batch normalization, which is what the first `warmup` batches use (CrossQ's
"BRN warm-up"). var_B is the biased batch variance; CrossQ's (flax) layer uses the same.

The layer normalises over the batch axis (-2) of inputs shaped (..., B, features): the leading
axes are independent groups (the two critics of `TwinQ`), each with statistics of its own.
"""

from __future__ import annotations

import torch
from torch import nn

#: Ioffe 2017's r_max and d_max as CrossQ sets them (fixed after the warm-up).
R_MAX, D_MAX = 3.0, 5.0
#: Running-estimate step: CrossQ's exponential decay 0.99, i.e. 0.01 toward each batch.
MOMENTUM = 0.01
EPS = 1e-3  # CrossQ's


class BatchRenorm(nn.Module):
    """Batch renormalization of `features` features in each of `groups` independent groups.

    Inputs (groups, B, features); parameters gamma (init 1)
    and beta (init 0), running mean (init 0) and standard deviation (init 1) are shaped
    (groups, 1, features). `warmup`: the number of training batches normalised with the batch
    statistics alone (r = 1, d = 0); the running estimates are updated from the first batch.
    """

    def __init__(self, features: int, groups: int = 1, warmup: int = 1000):
        super().__init__()
        shape = (groups, 1, features)
        self.warmup = warmup
        self.weight = nn.Parameter(torch.ones(shape))
        self.bias = nn.Parameter(torch.zeros(shape))
        self.register_buffer("running_mean", torch.zeros(shape))
        self.register_buffer("running_std", torch.ones(shape))
        self.register_buffer("batches_seen", torch.zeros((), dtype=torch.long))

    def forward(self, x: torch.Tensor, detach_params: bool = False) -> torch.Tensor:
        """Normalise `x` (training mode: by the batch, renormalised toward the running
        estimates, which it updates; evaluation mode: by the running estimates). With
        `detach_params`, no gradient reaches gamma and beta."""
        weight, bias = (self.weight.detach(), self.bias.detach()) if detach_params else \
            (self.weight, self.bias)
        if not self.training:
            return weight * (x - self.running_mean) / self.running_std + bias
        mean = x.mean(-2, keepdim=True)
        std = (x.var(-2, unbiased=False, keepdim=True) + EPS).sqrt()
        normalised = (x - mean) / std
        if self.batches_seen >= self.warmup:
            with torch.no_grad():
                r = (std / self.running_std).clamp(1.0 / R_MAX, R_MAX)
                d = ((mean - self.running_mean) / self.running_std).clamp(-D_MAX, D_MAX)
            normalised = normalised * r + d
        with torch.no_grad():
            self.running_mean.lerp_(mean.detach(), MOMENTUM)
            self.running_std.lerp_(std.detach(), MOMENTUM)
            self.batches_seen += 1
        return weight * normalised + bias
