"""AdamW with PyTorch's fused CPU kernel and a short Python path per step.

Weight decay is decoupled (AdamW, Loshchilov & Hutter): each step multiplies every parameter by
(1 - lr * weight_decay) and then applies the Adam step of the loss gradient alone. The paper
says only "weight decay 1e-6". L2 decay added to the gradient (plain Adam) is the wrong reading
here: Adam normalises the decay term into full-size steps wherever the loss gradient is 0, so
the first-layer weights of an input that is constant 0 in training (the v_y and yaw-rate goals
of the `forward` task) are driven to exactly 0 within about 12k updates, and the policy can
no longer be steered.

`torch.optim.AdamW(fused=True).step()` spends most of its time, at these network sizes, in
Python bookkeeping (state checks, grouping tensors by device and dtype) around a single fused
kernel. `FusedAdamW` is that optimiser with the bookkeeping cut to what AdamW on one CPU
device needs: the same state layout (checkpoints interchange with `torch.optim.AdamW` and
`torch.optim.Adam`), the same kernel with the same arguments, so bit-identical parameters and
moments.
"""

from __future__ import annotations

from collections.abc import Iterable

import torch


class FusedAdamW(torch.optim.AdamW):
    """`torch.optim.AdamW(..., fused=True)` (no amsgrad, no maximize)."""

    def __init__(self, params: Iterable, lr: float, weight_decay: float = 0.0,
                 betas: tuple[float, float] = (0.9, 0.999)):
        super().__init__(params, lr=lr, weight_decay=weight_decay, betas=betas, fused=True)

    @torch.no_grad()
    def step(self, closure: None = None) -> None:
        if closure is not None:
            raise ValueError("FusedAdamW.step takes no closure")
        groups = [(group, [p for p in group["params"] if p.grad is not None])
                  for group in self.param_groups]
        first_step = any(not self.state.get(p) for _, params in groups for p in params)
        if first_step or not all(isinstance(group["lr"], float) for group, _ in groups):
            super().step()  # AdamW creates the moments; a tensor learning rate takes its path
            return
        for group, params in groups:
            if not params:
                continue
            states = [self.state[p] for p in params]
            steps = [s["step"] for s in states]
            torch._foreach_add_(steps, 1)
            beta1, beta2 = group["betas"]
            torch._fused_adamw_(
                params, [p.grad for p in params], [s["exp_avg"] for s in states],
                [s["exp_avg_sq"] for s in states], [], steps,
                amsgrad=False, lr=group["lr"], beta1=beta1, beta2=beta2,
                weight_decay=group["weight_decay"], eps=group["eps"], maximize=False,
                grad_scale=None, found_inf=None,
            )
