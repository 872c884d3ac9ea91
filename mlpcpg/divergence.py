"""Stopping a run that diverged: a loss, parameter or observation that became NaN or inf."""

from __future__ import annotations

import math

import torch


class DivergenceError(RuntimeError):
    """A loss, parameter or observation became NaN or inf."""


def check_finite(step: int, **values: float) -> None:
    for name, value in values.items():
        if not math.isfinite(value):
            raise DivergenceError(
                f"{name} became {value} at step {step}; the run stopped, the last good "
                f"checkpoint is kept"
            )


def check_finite_parameters(state: dict[str, torch.Tensor], step: int) -> None:
    """Refuse to checkpoint an agent state dict with a NaN or inf in it."""
    for name, value in state.items():
        if value.is_floating_point() and not torch.isfinite(value).all():
            raise DivergenceError(
                f"parameter {name} is not finite at step {step}; the run stopped, "
                "the last good checkpoint is kept"
            )
